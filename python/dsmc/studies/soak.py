"""``python -m dsmc soak``: the recommended controller left running for a day on the paper's pendulum.

Sampled at 1 kHz, the controller measures the angle through a 4096-count encoder after the
measurement noise of ``compare``'s scenario (b) (1e-3 rad on x1, 1e-2 rad/s on x2, 0.1 rad/s^2 on
the measured acceleration). Nothing is recorded sample by sample: the run keeps the metrics of
each hour (on the true error x1 - x1d, over every sample) and one sample a second for the figure.
The paper's own adaptation (22) runs on the same sensors, to show when it diverges.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

import dsmc
from dsmc.plotting import save
from dsmc.studies.common import bounded, write_json

NAME = "soak"
HELP = "the recommended controller on the paper's pendulum for a day, with an encoder and noise"
DESCRIPTION = """\
Runs the recommended bounded adaptation (Controller(): chi^ projected onto 2 Lambda_max = 19.7
and leaking back with rho = 1 / (5 x 4.2 s)) on the paper's pendulum and disturbance for --hours
simulated hours, sampled at 1 kHz, the angle read through an encoder of --counts counts per turn after the
measurement noise of compare's scenario (b). Without recording every sample, it keeps the
metrics of each hour of the true error x1 - x1d and one sample a second, and runs the paper's
own adaptation (22) on the same sensors to find when it diverges.

Writes soak.json (hours, diverged, max_chi_hat, max_abs_error_first_hour (from T + 1 s on),
max_abs_error_last_hour, paper_law_diverged_at_s, the metrics of every hour, the settings and
the run time) and soak.<format> (chi^ and |e| over the run, both controllers)."""

__all__ = ["DESCRIPTION", "HELP", "NAME", "SoakSettings", "add_arguments", "main", "run"]


@dataclass(frozen=True)
class SoakSettings:
    """The settings of the soak; all recorded in soak.json."""

    #: Simulated time, h.
    hours: float = 24.0
    #: Sampling period, s.
    dt: float = 1e-3
    #: Encoder counts per turn (the angle is quantized to 2 pi / counts after its noise).
    counts: int = 4096
    #: Standard deviations of the noise on x1 (rad), x2 (rad/s), the measured x2' (rad/s^2).
    noise: tuple[float, float, float] = (1e-3, 1e-2, 0.1)
    #: Seed of the noise.
    seed: int = 0
    #: Terminal time T of the controller, s.
    terminal_time: float = 1.0
    #: The metrics' window, s (an hour).
    window: float = 3600.0
    #: One sample kept every this many, for the figure (1 s at 1 kHz).
    record_every: int = 1000

    def noise_model(self) -> dsmc.MeasurementNoise:
        """The sensors: noise, then the encoder's quantization."""
        x1, x2, acceleration = self.noise
        return dsmc.MeasurementNoise(x1=x1, x2=x2, acceleration=acceleration, counts=self.counts, seed=self.seed)


def _simulate(controller: Any, settings: SoakSettings, horizon: float) -> dsmc.Simulation:
    """One run of `controller` on the paper's loop with the soak's sensors, windows and sparse record."""
    return dsmc.simulate(
        controller,
        dsmc.InvertedPendulum.paper(),
        dsmc.Sine.paper(),
        (0.5, -1.0),
        horizon=horizon,
        dt=settings.dt,
        mode="sampled",
        noise=settings.noise_model(),
        record=["x", "reference", "chi_hat", "u"],
        record_every=settings.record_every,
        windows=settings.window,
        after=settings.terminal_time + 1.0,
    )


@dataclass
class Soak:
    """The two runs of a soak and what was measured."""

    settings: SoakSettings
    recommended: dsmc.Simulation
    #: The paper's law up to shortly before it diverged (or over the whole horizon).
    paper: dsmc.Simulation
    #: When the paper's law diverged, s, or None.
    paper_diverged_at: float | None
    #: Wall-clock seconds of the recommended run and of the paper's.
    seconds: tuple[float, float]


def run(settings: SoakSettings) -> Soak:
    """Runs both controllers; raises DsmcError if the recommended one fails."""
    horizon = settings.hours * 3600.0
    start = time.perf_counter()
    recommended = _simulate(dsmc.Controller(terminal_time=settings.terminal_time), settings, horizon)
    middle = time.perf_counter()
    paper = dsmc.Controller.paper(settings.terminal_time)
    try:
        paper_run, diverged_at = _simulate(paper, settings, horizon), None
    except dsmc.DsmcError as error:
        # The loop diverging ends the run at the state bound, or earlier where the pendulum falls
        # to horizontal, where b = cos(x1) / ... is 0 and the law cannot divide by it: both are
        # the paper's law failing on sensors the recommended controller runs on.
        fell = str(getattr(error, "reason", "")).startswith("input gain b(x, t) is singular")
        if not (getattr(error, "diverged", False) or fell):
            raise
        diverged_at = float(error.t)
        # Again up to a little before it diverged, for the figure of its chi^.
        paper_run = _simulate(paper, settings, max(settings.window, diverged_at - 10.0))
    return Soak(settings, recommended, paper_run, diverged_at, (middle - start, time.perf_counter() - middle))


def _finite(values: np.ndarray) -> list[float | None]:
    """A JSON-ready list, None for NaN."""
    return [None if not np.isfinite(v) else float(v) for v in values]


def summary(soak: Soak) -> dict[str, Any]:
    """The contents of soak.json."""
    w = soak.recommended.windows
    paper_w = soak.paper.windows
    return {
        "hours": soak.settings.hours,
        "diverged": False,
        "max_chi_hat": float(np.max(w["max_chi_hat"])),
        "max_abs_error_first_hour": float(w["max_after"][0]),
        "max_abs_error_last_hour": float(w["max_after"][-1]),
        "paper_law_diverged_at_s": soak.paper_diverged_at,
        "paper_law_max_chi_hat": float(np.max(paper_w["max_chi_hat"])),
        "per_hour": {
            "t_start_s": _finite(w["t_start"]),
            "max_abs_error": _finite(w["max_after"]),
            "rms_error": _finite(w["rms_after"]),
            "max_chi_hat": _finite(w["max_chi_hat"]),
            "total_variation_u": _finite(w["total_variation_u"]),
            "max_abs_u": _finite(w["max_abs_u"]),
        },
        "run_seconds": {"recommended": soak.seconds[0], "paper_law": soak.seconds[1]},
        "settings": asdict(soak.settings),
        "controller": soak.recommended.settings["controller"],
        "noise": soak.recommended.settings["noise"],
    }


def figure(soak: Soak) -> Any:
    """chi^ and |e| over the run, both controllers (hours on the x axis)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 5.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    for sim, label, colour in ((soak.recommended, "recommended (bounded)", "C0"), (soak.paper, "paper's law (22)", "C3")):
        hours = sim.t / 3600.0
        top.plot(hours, sim.chi_hat, color=colour, linewidth=1.2, label=label)
        e = np.abs(sim.x[:, 0] - sim.reference[:, 0])
        bottom.plot(hours, e, color=colour, linewidth=0.6, alpha=0.5)
        w = sim.windows
        end = np.minimum(w["t_end"], sim.t[-1]) / 3600.0
        bottom.hlines(w["max_after"], w["t_start"] / 3600.0, end, color=colour, linewidth=1.8, label=f"{label}: max over each hour")
    if soak.paper_diverged_at is not None:
        for ax in (top, bottom):
            ax.axvline(soak.paper_diverged_at / 3600.0, color="C3", linestyle=":", linewidth=1.0)
        top.annotate(f"paper's law diverges\nat t = {soak.paper_diverged_at:,.0f} s", (soak.paper_diverged_at / 3600.0, 0.5),
                     xycoords=("data", "axes fraction"), xytext=(6, 0), textcoords="offset points", fontsize=8, color="C3")
    top.set_yscale("log")
    top.set_ylabel(r"$\hat\chi$")
    top.set_title(f"{soak.settings.hours:g} h at {1 / soak.settings.dt:g} Hz, {soak.settings.counts}-count encoder and noise", fontsize=10)
    bottom.set_yscale("log")
    bottom.set_ylabel(r"$|x_1 - x_{1d}|$ (rad)")
    bottom.set_xlabel("time (h)")
    for ax in (top, bottom):
        ax.grid(True, color="0.92")
        ax.legend(fontsize=8, loc="best")
    return fig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The soak's own options."""
    d = SoakSettings()
    parser.add_argument("--hours", type=bounded(float, 0.0, 1000.0, above=True), default=d.hours, help="simulated time, h")
    parser.add_argument("--dt", type=bounded(float, 0.0, 1.0, above=True), default=d.dt, help="sampling period, s")
    parser.add_argument("--counts", type=bounded(int, 1, 2**31 - 1), default=d.counts, help="encoder counts per turn")
    parser.add_argument("--seed", type=bounded(int, 0, 2**64 - 1), default=d.seed, help="seed of the measurement noise")


def main(args: argparse.Namespace) -> list[Path]:
    """Runs the soak and writes soak.json and the figure into args.out."""
    settings = SoakSettings(hours=args.hours, dt=args.dt, counts=args.counts, seed=args.seed)
    soak = run(settings)
    out = Path(args.out)
    data = summary(soak)
    paths = [write_json(out / "soak.json", data), save(figure(soak), out, "soak", args)]
    diverged = data["paper_law_diverged_at_s"]
    print(
        f"{settings.hours:g} h: max chi^ {data['max_chi_hat']:.3g}, max |e| first hour {data['max_abs_error_first_hour']:.3g} rad, "
        f"last hour {data['max_abs_error_last_hour']:.3g} rad; the paper's law "
        + (f"diverged at t = {diverged:,.1f} s" if diverged is not None else "did not diverge")
        + f" ({data['run_seconds']['recommended']:.1f} s + {data['run_seconds']['paper_law']:.1f} s of computing)"
    )
    return paths
