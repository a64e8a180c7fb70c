"""Tuning study (``python -m dsmc tune``): the paper's controller and super-twisting tuned by
``dsmc.tune`` on the robustness study's pendulums under ``compare`` (b)'s measurement noise,
sampled at 1 kHz, then judged on a held-out set of pendulums and noise drawn with another seed.

Both controllers are tuned with the same cost: J = max(E, tolerance) / tolerance + w TV / TV_paper,
E the 95 % quantile of max |e| after 2 s over the tuning set, TV the median total variation of u,
TV_paper the paper's gains' TV on the same set. An error below the tolerance earns nothing more,
so the search spends what is left on a smoother u; the quantile above the 90 % that the target
asks of the held-out set leaves a margin for pendulums the search never saw. The held-out set's
pendulums come from another PCG64 seed and its noise from other seeds of the core's generator
(``NOISE_STRIDE``): it shares nothing with the tuning set.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from dsmc._dsmc import InvertedPendulum, MeasurementNoise, Sine, SuperTwisting
from dsmc.errors import DsmcError
from dsmc.studies.common import write_json
from dsmc.studies.compare import COLOURS, CompareSettings, paper_controller
from dsmc.studies.paper import PAPER_X0
from dsmc.studies.robustness import RobustnessSettings, box_panel, plants, sample, share_panel
from dsmc.sweep import Sweep, sweep
from dsmc.tune import tune
from dsmc.tuning import RobustCost, TuneProgress, TuneResult, space

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "CONTROLLERS",
    "DESCRIPTION",
    "HELP",
    "NAME",
    "TuneSettings",
    "TuneStudy",
    "add_arguments",
    "distributions_figure",
    "main",
    "pareto_figure",
    "run",
    "summary",
    "to_json",
]

NAME = "tune"
HELP = "the paper's controller and super-twisting tuned by CMA-ES over noisy Monte Carlo pendulums"


#: A sweep draws plant j's noise from its noise seed + j: a set drawn with seed S takes noise seed
#: S * NOISE_STRIDE, so that the tuning and held-out sets never share a noise sequence.
NOISE_STRIDE = 1_000_000


@dataclass(frozen=True)
class TuneSettings:
    """The settings of ``python -m dsmc tune``; all recorded in tune.json."""

    #: Candidates evaluated per tuned controller (the start included).
    budget: int = 300
    #: Seed of the tuning set's pendulums and noise, and of CMA-ES.
    seed: int = 0
    #: Pendulums of the tuning set.
    runs: int = 60
    #: Pendulums of the held-out set.
    holdout_runs: int = 200
    #: Seed of the held-out set's pendulums and noise (None: seed + 1).
    holdout_seed: int | None = None
    #: The target: max |e| after ``after`` at most this in 90 % of the held-out runs, rad.
    tolerance: float = 5e-3
    #: The quantile of max |e| the cost holds to the tolerance on the tuning set.
    quantile: float = 0.95
    #: Weight w of the median TV(u), relative to the paper's gains' TV.
    chattering_weight: float = 0.5
    #: Start of the window of max |e|, s.
    after: float = 2.0
    #: Simulated time of each run, s.
    horizon: float = 10.0
    #: Sampling period, s (1 kHz).
    dt: float = 1e-3
    #: Candidates per CMA-ES generation (None: 4 + 3 ln n).
    popsize: int | None = None

    def __post_init__(self) -> None:
        for name, low, high in (("budget", 2, None), ("runs", 1, NOISE_STRIDE), ("holdout_runs", 1, NOISE_STRIDE)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < low or (high and value > high):
                bounds = f">= {low}" + (f" and <= {high}" if high else "")
                raise DsmcError(f"{name} must be an integer {bounds}, not {value!r}")
        for name in ("seed", "holdout_seed"):
            value = getattr(self, name)
            if value is not None and (isinstance(value, bool) or not isinstance(value, int) or value < 0):
                raise DsmcError(f"{name} must be an integer >= 0, not {value!r}")
        if self.holdout_seed is not None and self.holdout_seed == self.seed:
            raise DsmcError(f"holdout_seed must differ from seed ({self.seed}): the held-out set must be new")

    @property
    def held_out_seed(self) -> int:
        """The held-out set's seed."""
        return self.seed + 1 if self.holdout_seed is None else self.holdout_seed

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {**dataclasses.asdict(self), "holdout_seed": self.held_out_seed}


#: The controllers judged on the held-out set: key -> label.
CONTROLLERS = {
    "tuned": "paper's controller, tuned",
    "paper": "paper's gains and law (22)",
    "super_twisting": "super-twisting, tuned",
    "super_twisting_default": "super-twisting, default",
}

_COLOURS = {"tuned": "C5", "paper": COLOURS["paper"], "super_twisting": "C6",
            "super_twisting_default": COLOURS["super_twisting"]}


@dataclass
class TuneStudy:
    """A finished study."""

    settings: TuneSettings
    #: The paper's gains' median TV(u) on the tuning set: the cost's TV scale.
    tv_scale: float
    #: The searches, by controller key ("tuned", "super_twisting").
    searches: dict[str, TuneResult]
    #: The held-out sweep, rows in ``CONTROLLERS`` order.
    held_out: Sweep
    #: Wall time of the whole study, s.
    seconds: float


def _conditions(seed: int, runs: int) -> tuple[list[InvertedPendulum], MeasurementNoise]:
    """The robustness study's pendulums drawn with ``seed``, and compare (b)'s noise drawn from
    seed * NOISE_STRIDE + j for pendulum j."""
    return plants(sample(RobustnessSettings(runs=runs, seed=seed))), CompareSettings(seed=seed * NOISE_STRIDE).noise()


def _options(settings: TuneSettings, noise: MeasurementNoise, threads: int | None) -> dict[str, Any]:
    return dict(horizon=settings.horizon, dt=settings.dt, model=InvertedPendulum.paper(), mode="sampled",
                acceleration="measured", noise=noise, after=settings.after, threads=threads)


def run(
    settings: TuneSettings = TuneSettings(),
    *,
    threads: int | None = None,
    progress: Callable[[str], Callable[[int, int, float], object]] | None = None,
) -> TuneStudy:
    """Tunes the paper's controller and super-twisting on the tuning set, then runs both tuned,
    the paper's gains and the default super-twisting on the held-out set. ``progress(label)``
    gives the progress callable of each search (None: silent)."""
    started = time.perf_counter()
    pendulums, noise = _conditions(settings.seed, settings.runs)
    options = _options(settings, noise, threads)
    paper = paper_controller(CompareSettings())
    reference = sweep([paper], pendulums, Sine.paper(), PAPER_X0, **options)
    tv = reference.total_variation_u[0][reference.completed[0]]
    tv_scale = float(np.median(tv)) if tv.size else 1.0
    cost = RobustCost(quantile=settings.quantile, chattering_weight=settings.chattering_weight,
                      tolerance=settings.tolerance, tv_scale=tv_scale)
    searches = {
        key: tune(space(kind), pendulums, Sine.paper(), PAPER_X0, budget=settings.budget, seed=settings.seed,
                  cost=cost, popsize=settings.popsize, progress=None if progress is None else progress(key), **options)
        for key, kind in (("tuned", "paper"), ("super_twisting", "super_twisting"))
    }
    held_pendulums, held_noise = _conditions(settings.held_out_seed, settings.holdout_runs)
    controllers = [searches["tuned"].controller(), paper, searches["super_twisting"].controller(), SuperTwisting()]
    held_out = sweep(controllers, held_pendulums, Sine.paper(), PAPER_X0, **_options(settings, held_noise, threads))
    return TuneStudy(settings, tv_scale, searches, held_out, time.perf_counter() - started)


def summary(study: TuneStudy) -> dict[str, dict[str, float]]:
    """Per controller on the held-out set: the share of runs within the tolerance, the median and
    90th percentile of TV(u), the 90 % and 95 % quantiles of max |e| (a stopped run infinite) and
    the share completed."""
    out = {}
    for i, key in enumerate(CONTROLLERS):
        completed = study.held_out.completed[i]
        errors = np.where(completed, study.held_out.max_after[i], np.inf)
        tv = study.held_out.total_variation_u[i][completed]
        out[key] = {
            "share_within_tolerance": float(np.mean(errors <= study.settings.tolerance)),
            "median_total_variation_u": float(np.median(tv)) if tv.size else float("inf"),
            "total_variation_u_p90": float(np.percentile(tv, 90)) if tv.size else float("inf"),
            "max_error_p90": float(np.quantile(errors, 0.9, method="inverted_cdf")),
            "max_error_p95": float(np.quantile(errors, 0.95, method="inverted_cdf")),
            "completed": float(np.mean(completed)),
        }
    return out


def target(study: TuneStudy) -> dict[str, Any]:
    """Whether the tuned paper's controller meets the target on the held-out set: within the
    tolerance in >= 90 % of the runs, with a median TV(u) at most twice the paper's gains'."""
    s = summary(study)
    limit = 2.0 * s["paper"]["median_total_variation_u"]
    share_ok = s["tuned"]["share_within_tolerance"] >= 0.9
    tv_ok = s["tuned"]["median_total_variation_u"] <= limit
    return {"share_at_least": 0.9, "median_total_variation_u_at_most": limit, "share_met": share_ok,
            "total_variation_met": tv_ok, "met": share_ok and tv_ok}


def _finite(values: np.ndarray) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in values]


def to_json(study: TuneStudy) -> dict[str, Any]:
    """The study as a JSON-ready dict."""
    s = summary(study)
    out: dict[str, Any] = {
        "settings": study.settings.as_dict(),
        "tolerance": study.settings.tolerance,
        "conditions": ("robustness study's pendulums (masses, length x U(0.7, 1.3), disturbance x U(0, 3)), "
                       "the paper's pendulum as the model, compare (b)'s measurement noise, sampled at "
                       f"{1.0 / study.settings.dt:g} Hz, x(0) = [0.5, -1], x1d = 0.5 sin(t)"),
        "cost": study.searches["tuned"].as_dict()["cost"],
        "tv_scale": study.tv_scale,
        "target": target(study),
        "evaluations": study.searches["tuned"].evaluations,
        "seconds": study.seconds,
    }
    for key in CONTROLLERS:
        out[key] = {"label": CONTROLLERS[key], **s[key]}
        if key in study.searches:
            search = study.searches[key]
            out[key].update(keywords=search.keywords, evaluations=search.evaluations, seconds=search.seconds,
                            tuning_error=search.best_evaluation.error,
                            tuning_total_variation_u=search.best_evaluation.total_variation_u)
    out["pareto_front"] = [
        {"error": e.error, "total_variation_u": e.total_variation_u, "values": e.values}
        for e in study.searches["tuned"].pareto()
    ]
    out["super_twisting"]["pareto_front"] = [
        {"error": e.error, "total_variation_u": e.total_variation_u, "values": e.values}
        for e in study.searches["super_twisting"].pareto()
    ]
    out["held_out_runs"] = {
        key: {"max_after": _finite(study.held_out.max_after[i]),
              "total_variation_u": _finite(study.held_out.total_variation_u[i])}
        for i, key in enumerate(CONTROLLERS)
    }
    out["searches"] = {key: search.as_dict() for key, search in study.searches.items()}
    return out


def _new(width: float, height: float) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def pareto_figure(study: TuneStudy) -> Figure:
    """Every candidate of both searches on the tuning set: the error quantile of the cost against
    the median TV(u), log-log, each search's Pareto front drawn, its best point circled; the
    tolerance and twice the paper's gains' TV dotted."""
    fig = _new(7.2, 5.0)
    ax = fig.add_subplot()
    for key, search in study.searches.items():
        points = np.array([(e.total_variation_u, e.error) for e in search.history])
        keep = np.all(np.isfinite(points), axis=1)
        ax.loglog(points[keep, 0], points[keep, 1], ".", color=_COLOURS[key], alpha=0.35, markersize=4)
        front = np.array([(e.total_variation_u, e.error) for e in search.pareto()])
        ax.loglog(front[:, 0], front[:, 1], "-", drawstyle="steps-pre", color=_COLOURS[key], linewidth=1.4,
                  label=f"{CONTROLLERS[key]}: Pareto front")
        best = search.best_evaluation
        ax.loglog([best.total_variation_u], [best.error], "o", markersize=9, markerfacecolor="none",
                  color=_COLOURS[key], label=f"{CONTROLLERS[key]}: best cost")
        start = search.start
        ax.loglog([start.total_variation_u], [start.error], "x", markersize=8, color=_COLOURS[key])
    ax.axhline(study.settings.tolerance, color="0.4", linestyle=":", linewidth=1.0)
    ax.axvline(2.0 * study.tv_scale, color="0.4", linestyle=":", linewidth=1.0)
    ax.set_xlabel("median total variation of $u$ over the tuning set (N)")
    ax.set_ylabel(f"{study.settings.quantile:.0%} quantile of max $|e|$, $t \\geq$ {study.settings.after:g} s (rad)")
    s = study.settings
    ax.set_title(f"Tuning set: {s.runs} noisy pendulums (seed {s.seed}), {s.budget} candidates per search\n"
                 "x: start; dotted: the tolerance and twice the paper's gains' TV", fontsize=9)
    ax.grid(True, which="both", color="0.92")
    ax.legend(loc="upper right", fontsize=7)
    return fig


def distributions_figure(study: TuneStudy) -> Figure:
    """On the held-out set: max |e| after the settle time and TV(u) per controller (boxes,
    whiskers at the 5th and 95th percentiles, log scale), and the share of runs within a
    tolerance as it varies, the target's marked."""
    fig = _new(12.0, 4.0)
    error_ax, tv_ax, share_ax = fig.subplots(1, 3)
    keys = list(CONTROLLERS)
    short = {"tuned": "tuned", "paper": "paper", "super_twisting": "ST tuned", "super_twisting_default": "ST"}
    colours = [_COLOURS[k] for k in keys]
    for ax, name, title in (
        (error_ax, "max_after", f"max $|x_1 - x_{{1d}}|$, $t \\geq$ {study.settings.after:g} s (rad)"),
        (tv_ax, "total_variation_u", "total variation of $u$ (N)"),
    ):
        box_panel(ax, list(getattr(study.held_out, name)), colours, [short[k] for k in keys], title)
    error_ax.axhline(study.settings.tolerance, color="0.4", linestyle=":", linewidth=1.0)
    share_panel(share_ax, study.held_out, list(range(len(keys))), colours, list(CONTROLLERS.values()),
                np.logspace(-4, -1, 200))
    share_ax.axvline(study.settings.tolerance, color="0.4", linestyle=":", linewidth=1.0)
    share_ax.axhline(0.9, color="0.4", linestyle=":", linewidth=1.0)
    share_ax.set_title("share of held-out runs with max $|e| \\leq$ tolerance", fontsize=9)
    share_ax.set_xlabel("tolerance (rad); dotted: the target")
    s = study.settings
    fig.suptitle(f"Held-out set: {s.holdout_runs} pendulums and noise drawn with seed {s.held_out_seed}", fontsize=10)
    return fig


# --- command line ------------------------------------------------------------------------------

_DEFAULTS = TuneSettings()

DESCRIPTION = f"""\
Tunes the paper's controller (gains kp, ki, g1, gamma, kappa, the terminal time T, psi, the
boundary layer phi, the bound chi_hat_max and the leakage of the adaptation) and super-twisting
(c, lambda, alpha) by CMA-ES (dsmc.tune, the tune extra), each with --budget candidates, on --runs
pendulums of the robustness study (masses and length within +-30 %, disturbance scaled by 0..3)
under compare (b)'s measurement noise, sampled at 1 kHz, all drawn with --seed. The cost: the
{_DEFAULTS.quantile:.0%} quantile of max |e| after {_DEFAULTS.after:g} s, counted as the tolerance
when below it, plus {_DEFAULTS.chattering_weight:g} x the median TV(u) relative to the paper's
gains'. Then runs both tuned controllers, the paper's gains and the default super-twisting on
--holdout-runs new pendulums and noise (seed --seed + 1).

Writes tune.json (per controller the share of held-out runs within {_DEFAULTS.tolerance:g} rad and
the median TV(u), whether the target is met, the tuned keywords, the Pareto front, every
candidate) and, in the --format chosen, tune_pareto (error quantile against TV(u) of every
candidate) and tune_held_out (the held-out distributions)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The study's settings, --threads and --no-progress."""
    parser.add_argument("--budget", type=int, default=_DEFAULTS.budget, help="candidates per tuned controller")
    parser.add_argument("--seed", type=int, default=_DEFAULTS.seed, help="seed of the tuning set and of CMA-ES")
    parser.add_argument("--runs", type=int, default=_DEFAULTS.runs, help="pendulums of the tuning set")
    parser.add_argument("--holdout-runs", type=int, default=_DEFAULTS.holdout_runs, help="pendulums of the held-out set")
    parser.add_argument("--threads", type=int, default=None, help="worker threads (default: one per core)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def main(args: argparse.Namespace) -> list[Path]:
    """Runs the study; writes tune.json and its figures into ``args.out``; prints the held-out
    figures and whether the target is met; returns the files written."""
    from dsmc.plotting import save

    if importlib.util.find_spec("cma") is None:  # before the first sweep, not after it
        raise DsmcError("the tune study needs the optional package cma: pip install 'dsmc[tune]'")
    settings = TuneSettings(budget=args.budget, seed=args.seed, runs=args.runs, holdout_runs=args.holdout_runs)
    progress = None if args.no_progress else (lambda key: TuneProgress(f"tune {key}"))
    study = run(settings, threads=args.threads, progress=progress)
    out = Path(args.out)
    paths = [
        save(pareto_figure(study), out, "tune_pareto", args),
        save(distributions_figure(study), out, "tune_held_out", args),
        write_json(out / "tune.json", to_json(study)),
    ]
    s, goal = summary(study), target(study)
    print(f"held out ({settings.holdout_runs} runs): share with max |e| <= {settings.tolerance:g} rad after "
          f"{settings.after:g} s / median TV(u): "
          + ", ".join(f"{k} {v['share_within_tolerance']:.0%} / {v['median_total_variation_u']:.4g} N"
                      for k, v in s.items()))
    print(f"target (>= 90 %, TV <= {goal['median_total_variation_u_at_most']:.4g} N): "
          f"{'met' if goal['met'] else 'not met'}; {study.seconds:.0f} s")
    return paths
