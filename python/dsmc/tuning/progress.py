"""A progress bar for ``dsmc.tune(progress=True)``: evaluations done and the best cost so far."""

from __future__ import annotations

import sys
import time
from typing import TextIO

__all__ = ["TuneProgress"]


class TuneProgress:
    """``progress(done, budget, best_cost)`` on a text stream (default stderr): redrawn in place
    on a terminal, a line per tenth of the budget otherwise (logs, CI), so it never floods a file."""

    def __init__(self, label: str = "tune", stream: TextIO | None = None, width: int = 30) -> None:
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.width = width
        self.start = time.monotonic()
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty()) if callable(isatty) else False
        self.printed_tenths = -1

    def __call__(self, done: int, budget: int, best_cost: float) -> None:
        """Shows ``done`` of ``budget`` evaluations and the best cost."""
        fraction = done / budget if budget else 1.0
        elapsed = time.monotonic() - self.start
        text = f"{done}/{budget} evaluations, best cost {best_cost:.4g}, {elapsed:.0f} s"
        if not self.tty:
            tenths = int(10 * fraction)
            if tenths > self.printed_tenths:
                self.printed_tenths = tenths
                self.stream.write(f"{self.label}: {text}\n")
                self.stream.flush()
            return
        filled = int(round(self.width * fraction))
        bar = "#" * filled + "." * (self.width - filled)
        end = "\n" if done >= budget else ""
        self.stream.write(f"\r{self.label}: [{bar}] {text}{end}")
        self.stream.flush()
