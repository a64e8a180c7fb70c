"""Monte Carlo robustness study (``python -m dsmc robustness``): the paper's controller and the
baselines on many pendulums whose masses, length and disturbance differ from the model that the
controllers use, which stays the paper's.

Each run draws the cart mass, pole mass and pole half-length uniformly within +-``spread`` of the
paper's values and a factor in ``disturbance_scale`` for the three amplitudes of the paper's
disturbance, from NumPy's PCG64 generator seeded with ``seed``. The runs go in parallel in Rust
(``dsmc.sweep``), each a function of its own inputs, so the result depends on the settings only,
not on the number of threads.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from dsmc._dsmc import Disturbance, InvertedPendulum, Sine
from dsmc.studies.common import ProgressBar, add_controller_options, bounded, write_json
from dsmc.studies.compare import CONTROLLERS, COLOURS, LABELS, SHORT, CompareSettings
from dsmc.studies.paper import PAPER_X0
from dsmc.sweep import Sweep, sweep

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "DESCRIPTION",
    "HELP",
    "METRICS",
    "NAME",
    "ProgressBar",
    "Robustness",
    "RobustnessSettings",
    "add_arguments",
    "box_panel",
    "figure",
    "main",
    "plants",
    "run",
    "sample",
    "share_panel",
    "summary",
    "to_json",
]

NAME = "robustness"
HELP = "Monte Carlo over masses, length and disturbance with the model fixed"

#: The metrics of each run kept in the JSON (fields of ``dsmc.Sweep``).
METRICS = (
    "iae",
    "ise",
    "itae",
    "rms_after",
    "max_after",
    "settling_time",
    "control_energy",
    "max_abs_u",
    "total_variation_u",
    "high_frequency_energy_u",
    "final_chi_hat",
)


@dataclass(frozen=True)
class RobustnessSettings:
    """The settings of ``python -m dsmc robustness``; all recorded in robustness.json."""

    #: Number of pendulums drawn.
    runs: int = 200
    #: Seed of the draws (and of the measurement noise, when on).
    seed: int = 0
    #: Relative spread of the cart mass, pole mass and half-length: each x U(1 - spread, 1 + spread).
    spread: float = 0.3
    #: Range of the factor on the paper's disturbance amplitudes (0.3, 0.2, 0.1): U(low, high).
    disturbance_scale: tuple[float, float] = (0.0, 3.0)
    #: Simulated time, s.
    horizon: float = 10.0
    #: Sampling period, s.
    dt: float = 1e-3
    #: "sampled" (as firmware runs, the default) or "continuous".
    mode: Literal["continuous", "sampled"] = "sampled"
    #: The x2' the paper's controller uses (as in ``compare``).
    acceleration: Literal["measured", "nominal"] = "measured"
    #: Whether the controllers measure with the noise of ``compare``'s noise scenario.
    noise: bool = False
    #: A run stays within the tolerance if max |x1 - x1d| over t >= after is at most this, rad.
    tolerance: float = 0.02
    #: Start of the window of the tolerance, s (T + 1 as in ``compare``).
    after: float = 2.0
    #: Settling band, rad.
    band: float = 0.01
    #: Cutoff of the chattering metric, Hz.
    cutoff_hz: float = 5.0
    #: Gains of the paper's controller in place of the paper's (``--gains``).
    gains: Mapping[str, float] = field(default_factory=dict)
    #: Other keywords of the paper's controller (``--set``).
    controller: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Rejects settings that cannot describe a study (the core checks the rest)."""
        if self.runs < 1:
            raise ValueError(f"runs must be >= 1, not {self.runs}")
        if not 0.0 <= self.spread < 1.0:
            raise ValueError(f"spread must lie in [0, 1), not {self.spread}")
        low, high = self.disturbance_scale
        if not 0.0 <= low <= high:
            raise ValueError(f"disturbance_scale must satisfy 0 <= low <= high, not {self.disturbance_scale}")
        if self.noise and self.mode != "sampled":
            raise ValueError("noise needs mode sampled")

    def as_dict(self) -> dict[str, Any]:
        """The settings as a JSON-ready dict (``gains`` and ``controller`` only when given)."""
        out = dataclasses.asdict(self)
        for name in ("gains", "controller"):
            if not out[name]:
                del out[name]
            else:
                out[name] = dict(out[name])
        return out

    def compare_settings(self) -> CompareSettings:
        """The settings of ``compare`` the controllers and the noise are made from."""
        return CompareSettings(seed=self.seed, acceleration=self.acceleration, gains=self.gains,
                               controller=self.controller)


def sample(settings: RobustnessSettings) -> dict[str, np.ndarray]:
    """The drawn plant parameters, one entry per run: cart_mass, pole_mass, half_length (kg, kg,
    m) and disturbance_scale."""
    rng = np.random.Generator(np.random.PCG64(settings.seed))
    paper = InvertedPendulum.paper()
    low, high = 1.0 - settings.spread, 1.0 + settings.spread
    n = settings.runs
    return {
        "cart_mass": paper.cart_mass * rng.uniform(low, high, n),
        "pole_mass": paper.pole_mass * rng.uniform(low, high, n),
        "half_length": paper.half_length * rng.uniform(low, high, n),
        "disturbance_scale": rng.uniform(*settings.disturbance_scale, n),
    }


def plants(parameters: dict[str, np.ndarray]) -> list[InvertedPendulum]:
    """The true pendulums of the drawn parameters, each with the paper's disturbance scaled."""
    paper = Disturbance.paper()
    return [
        InvertedPendulum(
            cart_mass=float(mc),
            pole_mass=float(mp),
            half_length=float(lp),
            disturbance=Disturbance(
                state_amp=k * paper.state_amp,
                time_amp=k * paper.time_amp,
                time_freq=paper.time_freq,
                input_amp=k * paper.input_amp,
                input_freq=paper.input_freq,
            ),
        )
        for mc, mp, lp, k in zip(
            parameters["cart_mass"], parameters["pole_mass"], parameters["half_length"],
            parameters["disturbance_scale"],
        )
    ]


@dataclass
class Robustness:
    """A finished study: its settings, the drawn parameters and the metrics of every run."""

    settings: RobustnessSettings
    #: Keys of the controllers, the rows of ``sweep``.
    controllers: list[str]
    parameters: dict[str, np.ndarray]
    sweep: Sweep


def run(
    settings: RobustnessSettings = RobustnessSettings(),
    *,
    threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Robustness:
    """Draws the pendulums and runs every controller of ``compare.CONTROLLERS`` on each, in
    parallel (``threads``: None for one per core, 1 for serial); ``progress(done, total)`` is
    called as runs complete. Raises ``DsmcError`` for settings the core rejects."""
    parameters = sample(settings)
    make = settings.compare_settings()
    controllers = [c.make(make) for c in CONTROLLERS]
    result = sweep(
        controllers,
        plants(parameters),
        Sine.paper(),
        PAPER_X0,
        horizon=settings.horizon,
        dt=settings.dt,
        model=InvertedPendulum.paper(),
        mode=settings.mode,
        acceleration=settings.acceleration,
        noise=make.noise() if settings.noise else None,
        after=settings.after,
        band=settings.band,
        cutoff_hz=settings.cutoff_hz,
        threads=threads,
        progress=progress,
    )
    return Robustness(settings, [c.key for c in CONTROLLERS], parameters, result)


def _finite(values: np.ndarray) -> list[float | None]:
    return [float(v) if np.isfinite(v) else None for v in values]


def summary(study: Robustness) -> dict[str, Any]:
    """Per controller: the share of runs that completed and that stayed within the tolerance, and
    the 5th, 50th and 95th percentiles of each metric over the completed runs."""
    out: dict[str, Any] = {}
    tolerance = study.settings.tolerance
    for i, key in enumerate(study.controllers):
        completed = study.sweep.completed[i]
        within = completed & (study.sweep.max_after[i] <= tolerance)
        percentiles = {}
        for name in METRICS:
            values = getattr(study.sweep, name)[i][completed]
            values = values[np.isfinite(values)]
            percentiles[name] = (
                dict(zip(("p5", "p50", "p95"), (float(v) for v in np.percentile(values, [5, 50, 95]))))
                if values.size
                else None
            )
        out[key] = {
            "completed": float(np.mean(completed)),
            "within_tolerance": float(np.mean(within)),
            "percentiles": percentiles,
        }
    return out


def to_json(study: Robustness) -> dict[str, Any]:
    """The study as a JSON-ready dict: settings, summary, the drawn parameters and every run's
    metrics (None where a run stopped or never settled) and errors."""
    return {
        "settings": study.settings.as_dict(),
        "model": "the paper's pendulum (cart 1 kg, pole 0.1 kg, half-length 0.5 m), fixed",
        "x0": list(PAPER_X0),
        "reference": "x1d = 0.5 sin(t)",
        "error": "metrics of the true tracking error x1 - x1d",
        "summary": summary(study),
        "parameters": {name: [float(v) for v in values] for name, values in study.parameters.items()},
        "runs": {
            key: {
                "label": LABELS[key],
                **{name: _finite(getattr(study.sweep, name)[i]) for name in METRICS},
                "completed": [bool(v) for v in study.sweep.completed[i]],
                "errors": study.sweep.errors[i],
            }
            for i, key in enumerate(study.controllers)
        },
    }


def box_panel(ax: Axes, values: list[np.ndarray], colours: list[str], labels: list[str], title: str) -> None:
    """One panel of distributions: a box per array of ``values`` (its finite entries, log scale,
    whiskers at the 5th and 95th percentiles), coloured and labelled in order."""
    data = [np.maximum(v[np.isfinite(v)], 1e-9) for v in values]
    parts = ax.boxplot(data, whis=(5, 95), showfliers=False, patch_artist=True, widths=0.6)
    for patch, colour in zip(parts["boxes"], colours):
        patch.set_facecolor(colour)
        patch.set_alpha(0.55)
    ax.set_yscale("log")
    ax.set_xticks(range(1, len(data) + 1), labels, fontsize=8)
    ax.set_title(title, fontsize=9)
    ax.grid(True, axis="y", color="0.92")


def share_panel(
    ax: Axes, result: Sweep, rows: list[int], colours: list[str], labels: list[str], tolerances: np.ndarray
) -> None:
    """The share of each row's runs whose max |e| after the settle time is within a tolerance,
    as it varies over ``tolerances`` (a stopped run is never within), with a legend."""
    for i, colour, label in zip(rows, colours, labels):
        worst = np.where(result.completed[i], result.max_after[i], np.inf)
        ax.semilogx(tolerances, [np.mean(worst <= tol) for tol in tolerances], color=colour, linewidth=1.4,
                    label=label)
    ax.set_ylim(0.0, 1.02)
    ax.grid(True, color="0.92")
    ax.legend(loc="upper left", fontsize=7)


def figure(study: Robustness) -> Figure:
    """The distributions of five metrics over the Monte Carlo runs, a box per controller (log
    scale; whiskers at the 5th and 95th percentiles), and the share of runs within the tracking
    tolerance as the tolerance varies, the chosen one marked. Units: the pendulum's (rad, N)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12.0, 6.6), layout="constrained")
    grid = fig.subplots(2, 3)
    panels = (
        ("max_after", f"max $|x_1 - x_{{1d}}|$, $t \\geq$ {study.settings.after:g} s (rad)"),
        ("rms_after", f"RMS $x_1 - x_{{1d}}$, $t \\geq$ {study.settings.after:g} s (rad)"),
        ("max_abs_u", "max $|u|$ (N)"),
        ("total_variation_u", "total variation of $u$ (N)"),
        ("high_frequency_energy_u", f"$\\int u_{{hp}}^2$ above {study.settings.cutoff_hz:g} Hz (N$^2$ s)"),
    )
    keys = [c.key for c in CONTROLLERS if c.key in study.controllers]
    rows = [study.controllers.index(key) for key in keys]
    for ax, (name, title) in zip(grid.flat, panels):
        box_panel(ax, [getattr(study.sweep, name)[i] for i in rows], [COLOURS[k] for k in keys],
                  [SHORT[k] for k in keys], title)
    share = grid.flat[5]
    share_panel(share, study.sweep, rows, [COLOURS[k] for k in keys], [LABELS[k] for k in keys],
                np.logspace(-5, 0, 200))
    share.axvline(study.settings.tolerance, color="0.4", linestyle=":", linewidth=1.0)
    share.set_title("share of runs with max $|e| \\leq$ tolerance", fontsize=9)
    share.set_xlabel("tolerance (rad); dotted: the chosen one")
    s = study.settings
    fig.suptitle(
        f"Robustness: {s.runs} pendulums, masses and length x U({1 - s.spread:g}, {1 + s.spread:g}), "
        f"disturbance x U({s.disturbance_scale[0]:g}, {s.disturbance_scale[1]:g}); "
        f"the controllers' model is the paper's pendulum (seed {s.seed})",
        fontsize=10,
    )
    return fig


# --- command line ------------------------------------------------------------------------------

_DEFAULTS = RobustnessSettings()

DESCRIPTION = """\
Monte Carlo over the plant: each of --runs pendulums has its cart mass, pole mass and pole
half-length drawn within +-30 % of the paper's and the paper's disturbance amplitudes scaled
by a factor drawn in [0, 3], while every controller (the paper's, the law exactly, and the
baselines of compare) keeps the paper's pendulum as its model. The runs go in parallel in Rust;
the result depends on the settings, not on --threads.

Writes robustness.json (settings, drawn parameters, every run's metrics, and per controller
the share of runs within --tolerance and percentiles of the metrics) and robustness in the
--format chosen (distributions per controller, and the share of runs within a tolerance as it
varies)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The study's settings, --threads, --no-progress, and --gains/--set for the paper's controller."""
    parser.add_argument("--runs", type=bounded(int, 1, 1_000_000), default=_DEFAULTS.runs, help="number of pendulums drawn")
    parser.add_argument("--seed", type=bounded(int, 0, 2**64 - 1), default=_DEFAULTS.seed, help="seed of the draws (and of the noise)")
    parser.add_argument("--horizon", type=bounded(float, 0.0, 1e6, above=True), default=_DEFAULTS.horizon, help="simulated time, s")
    parser.add_argument("--dt", type=bounded(float, 0.0, 1.0, above=True), default=_DEFAULTS.dt, help="sampling period (RK4 step), s")
    parser.add_argument(
        "--mode", choices=("continuous", "sampled"), default=_DEFAULTS.mode,
        help="sampled: controllers step every dt; continuous: integrated with the plant by RK4",
    )
    parser.add_argument(
        "--acceleration", choices=("measured", "nominal"), default=_DEFAULTS.acceleration,
        help="the x2' the paper's controller uses (the baselines use none)",
    )
    parser.add_argument(
        "--tolerance", type=bounded(float, 0.0, None, above=True), default=_DEFAULTS.tolerance,
        help=f"a run is within tolerance if max |x1 - x1d| for t >= {_DEFAULTS.after:g} s is at most this, rad",
    )
    parser.add_argument("--noise", action="store_true", help="add compare's measurement noise (sampled mode only)")
    parser.add_argument(
        "--threads", type=bounded(int, 1, 256), default=None, help="worker threads, at most 256 (default: one per core)"
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_controller_options(parser)


def main(args: argparse.Namespace) -> list[Path]:
    """Runs the Monte Carlo study; writes robustness.json and its figure into ``args.out``;
    prints the share of runs within the tolerance; returns the files written."""
    from dsmc.plotting import save

    settings = RobustnessSettings(
        runs=args.runs, seed=args.seed, horizon=args.horizon, dt=args.dt, mode=args.mode,
        acceleration=args.acceleration, noise=args.noise, tolerance=args.tolerance, gains=dict(args.gains),
        controller=dict(args.settings),
    )
    progress = None if args.no_progress else ProgressBar("robustness")
    study = run(settings, threads=args.threads, progress=progress)
    out = Path(args.out)
    paths = [save(figure(study), out, "robustness", args), write_json(out / "robustness.json", to_json(study))]
    shares = summary(study)
    print(
        f"share of runs with max |e| <= {settings.tolerance:g} rad for t >= {settings.after:g} s: "
        + ", ".join(f"{key} {s['within_tolerance']:.0%}" for key, s in shares.items())
    )
    return paths
