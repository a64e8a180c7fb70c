"""The robust cost ``dsmc.tune`` minimises by default, and the summary it keeps of every candidate.

A cost is any callable ``cost(runs) -> float`` on the metrics of one candidate: ``runs`` maps each
metric of ``dsmc.METRICS`` (and "completed") to a 1-D array with one entry per run (every plant,
reference and initial state). Lower is better; it must not be NaN.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from dsmc.errors import DsmcError

__all__ = ["FAILED", "RobustCost", "error_quantile", "summarize"]

#: The cost of a candidate whose error quantile is infinite (too many runs stopped), plus the
#: share of runs that stopped: worse than any finite cost, and fewer stops still rank better.
FAILED = 1e9


def error_quantile(runs: Mapping[str, np.ndarray], quantile: float) -> float:
    """The ``quantile`` of max |e| after the settle time over the runs, a run that stopped counting
    as an infinite error (the sample's own value, no interpolation: "inverted_cdf")."""
    errors = np.where(runs["completed"], runs["max_after"], np.inf)
    return float(np.quantile(errors, quantile, method="inverted_cdf"))


def _median_tv(runs: Mapping[str, np.ndarray]) -> float:
    tv = runs["total_variation_u"][runs["completed"]]
    return float(np.median(tv)) if tv.size else math.inf


def summarize(runs: Mapping[str, np.ndarray], quantile: float) -> dict[str, float]:
    """What the history keeps of a candidate: the error quantile, the median and the 90th
    percentile of TV(u) over the completed runs, and the share completed."""
    tv = runs["total_variation_u"][runs["completed"]]
    return {
        "error": error_quantile(runs, quantile),
        "total_variation_u": _median_tv(runs),
        "total_variation_u_p90": float(np.quantile(tv, 0.9)) if tv.size else math.inf,
        "completed": float(np.mean(runs["completed"])),
    }


def _check(name: str, value: float, *, low: float, high: float = math.inf, open_low: bool = True) -> None:
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (value > low if open_low else value >= low) and value < high
    if not ok:
        bounds = f"{'>' if open_low else '>='} {low:g}" + (f" and < {high:g}" if math.isfinite(high) else "")
        raise DsmcError(f"{name} must be a finite number {bounds}, not {value!r}")


@dataclass(frozen=True)
class RobustCost:
    """J = max(E, tolerance) / error_scale + chattering_weight * TV / tv_scale.

    E is the ``quantile`` (default 90 %) of max |e| after the settle time (``after`` of the sweep)
    over the runs, a stopped run counting as infinite; TV is the median total variation of u over
    the completed runs: the chattering. Both are divided by a scale, so that J has no units: by
    default those of the start of the search (its E and TV; the ``tolerance`` for E when > 0), so
    J = 1 + chattering_weight at the start when the tolerance is 0 (the bounds in the next
    sentences are for that case; with a tolerance, the error's scale is the tolerance, the start's
    J is E0 / tolerance + w with E0 = max(E, tolerance) at the start, and a candidate can beat it
    only with less than (E0 / tolerance - 1 + w) / w times the start's TV). A candidate that halves E by chattering pays
    chattering_weight for every extra start's worth of TV: with the default weight 0.5, doubling
    TV must buy at least half of the start's error back, and no candidate with more than
    (1 + w) / w = 3 times the start's TV can beat the start, however small its error. With a ``tolerance`` > 0, errors below it earn nothing more, and the search spends
    what is left on less TV. If E is infinite, J = FAILED + the share of runs that stopped.
    """

    quantile: float = 0.9
    chattering_weight: float = 0.5
    #: Errors below it count as it (0: every reduction of E counts).
    tolerance: float = 0.0
    #: Scale of E (0: the tolerance if > 0, else the start's E).
    error_scale: float = 0.0
    #: Scale of TV (0: the start's TV).
    tv_scale: float = 0.0

    def __post_init__(self) -> None:
        _check("quantile", self.quantile, low=0.0, high=1.0)
        _check("chattering_weight", self.chattering_weight, low=0.0, open_low=False)
        for name in ("tolerance", "error_scale", "tv_scale"):
            _check(name, getattr(self, name), low=0.0, open_low=False)

    @property
    def calibrated(self) -> bool:
        """Whether both scales are known."""
        return self._error_scale > 0.0 and self.tv_scale > 0.0

    @property
    def _error_scale(self) -> float:
        return self.error_scale if self.error_scale > 0.0 else self.tolerance

    def calibrate(self, candidates: list[Mapping[str, np.ndarray]]) -> RobustCost:
        """The cost with its missing scales taken from the first candidate (the start); where the
        start's E or TV is not finite and > 0, the median of the candidates' finite ones > 0.
        Raises DsmcError when no candidate has one."""
        scales = {"error_scale": self._error_scale, "tv_scale": self.tv_scale}
        measured = {
            "error_scale": [error_quantile(c, self.quantile) for c in candidates],
            "tv_scale": [_median_tv(c) for c in candidates],
        }
        for name, values in measured.items():
            if scales[name] > 0.0:
                continue
            usable = [v for v in values if math.isfinite(v) and v > 0.0]
            if not usable:
                raise DsmcError(
                    f"cannot calibrate the cost's {name}: no candidate completed enough runs; give {name}"
                )
            scales[name] = values[0] if values[0] in usable else float(np.median(usable))
        return dataclasses.replace(self, **scales)

    def __call__(self, runs: Mapping[str, np.ndarray]) -> float:
        """J of one candidate's runs (raises DsmcError before ``calibrate`` if a scale is missing)."""
        if not self.calibrated:
            raise DsmcError("RobustCost needs error_scale and tv_scale (or calibrate) before it can score")
        error = error_quantile(runs, self.quantile)
        if not math.isfinite(error):
            return FAILED + float(1.0 - np.mean(runs["completed"]))
        error = max(error, self.tolerance)
        return float(error / self._error_scale + self.chattering_weight * _median_tv(runs) / self.tv_scale)

    def describe(self) -> str:
        """The formula with its numbers."""
        def scale(value: float) -> str:
            return f"{value:.4g}" if value > 0.0 else "(the start's)"

        e = f"max(E, {self.tolerance:g})" if self.tolerance > 0.0 else "E"
        return (
            f"J = {e} / {scale(self._error_scale)} + {self.chattering_weight:g} * TV / {scale(self.tv_scale)}; "
            f"E = {self.quantile:.0%} quantile of max |e| after the settle time, TV = median total variation of u"
        )
