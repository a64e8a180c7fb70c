"""``python -m dsmc sensors``: position-only control on the paper's pendulum, four sensor sets.

The controller (``Controller()``, the paper's gains with the recommended adaptation) runs at 1 kHz
on: the true state and acceleration; the true state with the nominal acceleration f + b u; and an
encoder's angle alone (noise of 1e-3 rad, then 4096 counts a turn), with x2 and x2' from the
model-assisted observer, from Levant's plain differentiator, or from backward differences low-passed
as a careful engineer would (the cutoff that tracks best, from a scan).
"""

from __future__ import annotations

import argparse
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

import dsmc
from dsmc.plotting import save
from dsmc.studies.common import bounded, write_json

NAME = "sensors"
HELP = "position-only control: the paper's pendulum on an encoder, with dsmc's estimators and a filtered difference"
DESCRIPTION = """\
The paper's pendulum, disturbance and reference, sampled at 1 kHz for --horizon s, under the
recommended controller, with four sensor sets:
  state_and_acceleration       the true x2 and x2', no noise;
  state                        the true x2 and the nominal x2' = f + b u;
  encoder_differentiator       x1 with noise of --noise rad, then an encoder of --counts counts;
                               x2 and x2' from dsmc's best estimator here, the model-assisted
                               observer (order 3, L = 10, filtering 2);
  encoder_backward_difference  the same samples, backward differences each low-passed by a
                               2nd-order Butterworth at the cutoff (from a scan) that tracks best.
A fifth row, encoder_levant_differentiator, uses Levant's differentiator without the model.

Writes sensors.json (per row max_abs_error_after_2s, rms_error_after_2s and total_variation_u of
the true error and the applied u, for --seed; for the encoder rows the same over seeds 0 to
--seeds - 1; the cutoff scan) and sensors_error, sensors_control and sensors_estimates figures."""

__all__ = ["DESCRIPTION", "HELP", "NAME", "ROWS", "SensorSettings", "add_arguments", "main", "run"]

#: The rows, in order.
ROWS = (
    "state_and_acceleration",
    "state",
    "encoder_differentiator",
    "encoder_levant_differentiator",
    "encoder_backward_difference",
)


@dataclass(frozen=True)
class SensorSettings:
    """The settings of the study; all recorded in sensors.json."""

    horizon: float = 10.0
    dt: float = 1e-3
    #: Standard deviation of the noise on x1 before the encoder, rad (compare's scenario (b)).
    noise: float = 1e-3
    counts: int = 4096
    seed: int = 0
    #: Seeds 0 .. seeds - 1 for the spread of the encoder rows.
    seeds: int = 10
    #: How long the estimators run alone before the controller starts, s.
    warmup: float = 0.05
    #: The metrics count t >= after, s (T + 1).
    after: float = 2.0
    #: The cutoffs scanned for the filtered difference, Hz.
    cutoffs: tuple[float, ...] = (5.0, 8.0, 10.0, 15.0, 20.0, 30.0, 40.0)


def observer() -> dsmc.Estimator:
    """dsmc's best estimator on this plant: the observer of order 3 (x2, d, d'), L = 10 >= |d''|
    along the run, with Levant's filtering of order 2 against the encoder's noise."""
    return dsmc.Observer(3, 10.0, filtering=2)


def levant() -> dsmc.Estimator:
    """Levant's differentiator of order 2 without the model, L = 300 >= |x1'''| along the run."""
    return dsmc.Differentiator(2, 300.0)


def _run(settings: SensorSettings, row: str, seed: int, cutoff: float | None = None) -> dsmc.Simulation:
    encoder = row.startswith("encoder")
    estimator = {
        "encoder_differentiator": observer,
        "encoder_levant_differentiator": levant,
        "encoder_backward_difference": lambda: dsmc.FilteredDifference(cutoff or 20.0, settings.dt),
    }.get(row)
    return dsmc.simulate(
        dsmc.Controller(),
        dsmc.InvertedPendulum.paper(),
        dsmc.Sine.paper(),
        (0.5, -1.0),
        horizon=settings.horizon,
        dt=settings.dt,
        mode="sampled",
        acceleration="nominal" if row == "state" else None,
        noise=dsmc.MeasurementNoise(x1=settings.noise, counts=settings.counts, seed=seed) if encoder else None,
        estimator=estimator() if estimator else None,
        warmup=settings.warmup if estimator else None,
    )


def scores(sim: dsmc.Simulation, settings: SensorSettings) -> dict[str, float]:
    """max and RMS of the true error after `after`, and the total variation of u."""
    m = dsmc.metrics(sim.t, sim.x[:, 0] - sim.reference[:, 0], sim.u, after=settings.after)
    return {"max_abs_error_after_2s": m.max_after, "rms_error_after_2s": m.rms_after, "total_variation_u": m.total_variation_u}


def _safe(settings: SensorSettings, row: str, seed: int, cutoff: float | None = None) -> dict[str, float] | None:
    """The scores of a run, or None if the run failed (a cutoff too low can lose the pendulum).
    A setting refused before the run (no ``step`` on the error: counts=0, say) is raised."""
    try:
        return scores(_run(settings, row, seed, cutoff), settings)
    except dsmc.DsmcError as error:
        if not hasattr(error, "step"):
            raise
        return None


@dataclass
class Sensors:
    """The study's runs and scores."""

    settings: SensorSettings
    runs: dict[str, dsmc.Simulation]
    scores: dict[str, dict[str, float]]
    cutoff: float
    scan: dict[float, dict[str, float] | None]
    spread: dict[str, dict[str, float]]


def run(settings: SensorSettings) -> Sensors:
    """Scans the filtered difference's cutoff, then runs every row at `seed` and the encoder rows
    over the seeds."""
    scan = {c: _safe(settings, "encoder_backward_difference", settings.seed, c) for c in settings.cutoffs}
    valid = {c: s for c, s in scan.items() if s is not None}
    if not valid:
        raise dsmc.DsmcError("no cutoff of the scan kept the pendulum up")
    cutoff = min(valid, key=lambda c: valid[c]["max_abs_error_after_2s"])
    runs = {row: _run(settings, row, settings.seed, cutoff) for row in ROWS}
    spread: dict[str, dict[str, float]] = {}
    for row in ROWS[2:]:
        results = [_safe(settings, row, seed, cutoff) for seed in range(settings.seeds)]
        ok = [r for r in results if r is not None]
        worst = [r["max_abs_error_after_2s"] for r in ok]
        spread[row] = {
            "seeds": settings.seeds,
            "failed": len(results) - len(ok),
            "max_abs_error_after_2s_worst": float(max(worst)) if worst else float("nan"),
            "max_abs_error_after_2s_median": float(np.median(worst)) if worst else float("nan"),
            "total_variation_u_median": float(np.median([r["total_variation_u"] for r in ok])) if ok else float("nan"),
        }
    return Sensors(settings, runs, {row: scores(runs[row], settings) for row in ROWS}, cutoff, scan, spread)


def summary(study: Sensors) -> dict[str, Any]:
    """The contents of sensors.json."""
    reference_tv = study.scores["state_and_acceleration"]["total_variation_u"]
    best = study.scores["encoder_differentiator"]
    baseline = study.scores["encoder_backward_difference"]
    return {
        **{row: {**study.scores[row], **({"over_seeds": study.spread[row]} if row in study.spread else {})} for row in ROWS},
        "targets": {
            "encoder_differentiator_max_error_within_5e-3": best["max_abs_error_after_2s"] <= 5e-3,
            "encoder_differentiator_tv_within_2x_state_and_acceleration": best["total_variation_u"] <= 2.0 * reference_tv,
            "encoder_differentiator_below_backward_difference": (
                best["max_abs_error_after_2s"] < baseline["max_abs_error_after_2s"]
                and best["total_variation_u"] < baseline["total_variation_u"]
            ),
        },
        "estimators": {row: study.runs[row].settings["estimator"] for row in ROWS},
        "backward_difference_cutoff_hz": study.cutoff,
        "cutoff_scan": {f"{c:g}": s for c, s in study.scan.items()},
        "settings": asdict(study.settings),
        "controller": study.runs["state"].settings["controller"],
    }


def _true_acceleration(sim: dsmc.Simulation) -> np.ndarray:
    """The plant's true x2' at each sample, with the control held since the last one."""
    plant = dsmc.InvertedPendulum.paper()
    held = np.concatenate([[0.0], sim.u[:-1]])
    return np.array([plant.acceleration(t, x, u) for t, x, u in zip(sim.t, sim.x, held)])


def figures(study: Sensors) -> dict[str, Any]:
    """The error and the control of every row, and the estimates of the encoder rows against the truth."""
    from matplotlib.figure import Figure

    colours = {row: f"C{k}" for k, row in enumerate(ROWS)}
    out: dict[str, Any] = {}
    fig = Figure(figsize=(7.5, 4.2), layout="constrained")
    ax = fig.add_subplot()
    for row, sim in study.runs.items():
        ax.plot(sim.t, sim.x[:, 0] - sim.reference[:, 0], color=colours[row], linewidth=0.9, label=row)
    ax.set_ylim(-0.04, 0.04)
    ax.axvspan(0, study.settings.after, color="0.95", zorder=0)
    ax.set(xlabel="time (s)", ylabel="$x_1 - x_{1d}$ (rad)", title="tracking error (true), sensor sets")
    ax.grid(True, color="0.92")
    ax.legend(fontsize=8, ncols=2)
    out["sensors_error"] = fig
    fig = Figure(figsize=(7.5, 4.2), layout="constrained")
    top, zoom = fig.subplots(2, 1)
    for row, sim in study.runs.items():
        top.plot(sim.t, sim.u, color=colours[row], linewidth=0.9, label=row)
        window = (sim.t >= 5.0) & (sim.t <= 5.2)
        zoom.plot(sim.t[window], sim.u[window], color=colours[row], linewidth=1.0)
    top.set(ylabel="force $u$ (N)", title="control: the whole run, and 0.2 s where chattering shows")
    zoom.set(xlabel="time (s)", ylabel="$u$ (N)")
    for a in (top, zoom):
        a.grid(True, color="0.92")
    top.legend(fontsize=8, ncols=2)
    out["sensors_control"] = fig
    fig = Figure(figsize=(7.5, 5.6), layout="constrained")
    velocity, acceleration = fig.subplots(2, 1, sharex=True)
    truth = study.runs["encoder_differentiator"]
    velocity.plot(truth.t, truth.x[:, 1], color="k", linewidth=1.6, label="true $x_2$ (of the observer's run)")
    acceleration.plot(truth.t, _true_acceleration(truth), color="k", linewidth=1.6, label="true $\\dot x_2$")
    for row in ROWS[2:]:
        sim = study.runs[row]
        velocity.plot(sim.t, sim.e_dot + sim.reference[:, 1], color=colours[row], linewidth=0.8, label=row)
        acceleration.plot(sim.t, sim.acceleration, color=colours[row], linewidth=0.8, label=row)
    velocity.set(ylabel="$x_2$ (rad/s)", title="the estimates from the encoder against the truth", ylim=(-3, 3))
    acceleration.set(xlabel="time (s)", ylabel="$\\dot x_2$ (rad/s$^2$)", ylim=(-15, 15))
    for a in (velocity, acceleration):
        a.grid(True, color="0.92")
        a.legend(fontsize=8)
    out["sensors_estimates"] = fig
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The study's own options."""
    d = SensorSettings()
    parser.add_argument(
        "--horizon", type=bounded(float, d.after, 1e6, above=True), default=d.horizon,
        help=f"simulated time, s, more than the {d.after:g} s after which the errors count",
    )
    parser.add_argument(
        "--noise", type=bounded(float, 0.0, 1.0), default=d.noise,
        help="standard deviation of the noise on x1 before the encoder, rad",
    )
    parser.add_argument("--counts", type=bounded(int, 1, 2**31 - 1), default=d.counts, help="encoder counts per turn")
    parser.add_argument("--seed", type=bounded(int, 0, 2**64 - 1), default=d.seed, help="seed of the noise of the reported runs")
    parser.add_argument(
        "--seeds", type=bounded(int, 1, 10_000), default=d.seeds, help="seeds 0 .. N-1 for the spread of the encoder rows"
    )


def main(args: argparse.Namespace) -> list[Path]:
    """Runs the study and writes sensors.json and the figures into args.out."""
    settings = SensorSettings(horizon=args.horizon, noise=args.noise, counts=args.counts, seed=args.seed, seeds=args.seeds)
    study = run(settings)
    out = Path(args.out)
    data = summary(study)
    paths = [write_json(out / "sensors.json", data)]
    paths += [save(fig, out, stem, args) for stem, fig in figures(study).items()]
    for row in ROWS:
        s = data[row]
        print(f"{row:30} max |e| {s['max_abs_error_after_2s']:.2e} rad, RMS {s['rms_error_after_2s']:.2e} rad, TV(u) {s['total_variation_u']:.0f} N")
    return paths
