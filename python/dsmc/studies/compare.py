"""The paper's controller against the controllers a user would otherwise pick, on the paper's
pendulum (``python -m dsmc compare``), and the drift of its chi^ under noise with the remedies.

Three scenarios, each a change of one thing from the one before it:

- ``disturbance``: the paper's setting, its disturbance, continuous time (RK4 at dt);
- ``sampled``: the controllers sampled at 1/dt, the plant integrated by RK4 with u held;
- ``noise``: sampled as above, with seeded white noise on what the controllers measure.

Every controller starts from x(0) = [0.5, -1] and tracks x1d = 0.5 sin(t); the metrics are those
of ``dsmc.metrics`` on the true tracking error x1 - x1d (not the noisy one the controller saw).
The paper's controller is the paper's law exactly (``Controller.paper(T)``) unless ``--gains``
or ``--set`` say otherwise.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, Union

import numpy as np

from dsmc._dsmc import (
    Controller,
    Gains,
    InvertedPendulum,
    MeasurementNoise,
    Metrics,
    Pid,
    Simulation,
    Sine,
    Smc,
    SuperTwisting,
    metrics,
    simulate,
)
from dsmc._files import write_atomically
from dsmc.studies.common import add_controller_options, gains_with, write_json
from dsmc.studies.paper import PAPER_X0

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "CONTROLLERS",
    "DESCRIPTION",
    "DRIFT_VARIANTS",
    "HELP",
    "METRIC_COLUMNS",
    "NAME",
    "SCENARIOS",
    "AnyController",
    "CompareSettings",
    "Comparison",
    "ControllerSpec",
    "DriftVariant",
    "Scenario",
    "add_arguments",
    "chi_hat_figure",
    "compare",
    "control_figure",
    "describe",
    "drift",
    "drift_figure",
    "error_figure",
    "main",
    "markdown_table",
    "paper_controller",
    "to_json",
    "tracking_error",
]

NAME = "compare"
HELP = "the paper's controller against SMC, super-twisting and PID; chi^ drift and its remedies"

#: Any controller ``simulate`` runs.
AnyController = Union[Controller, Smc, SuperTwisting, Pid]


@dataclass(frozen=True)
class CompareSettings:
    """The settings of ``python -m dsmc compare``; all recorded in comparison.json."""

    #: Simulated time of the comparison, s (the paper's figures show 10 s).
    horizon: float = 10.0
    #: RK4 step in continuous time, and the sampling period of the sampled scenarios, s.
    dt: float = 1e-3
    #: Terminal time T of the paper's controller, s (as ``python -m dsmc paper``).
    terminal_time: float = 1.0
    #: The x2' the paper's controller uses: "measured" (an accelerometer, as ``python -m dsmc
    #: paper``) or "nominal" (f + b u). The baselines do not use it.
    acceleration: Literal["measured", "nominal"] = "measured"
    #: Seed of the measurement noise.
    seed: int = 0
    #: Standard deviation of the noise on x1, rad (an encoder of ~0.1 degree).
    noise_x1: float = 1e-3
    #: Standard deviation of the noise on x2, rad/s.
    noise_x2: float = 1e-2
    #: Standard deviation of the noise on the measured acceleration, rad/s^2.
    noise_acceleration: float = 0.1
    #: RMS and max |e| count t >= after, s: T + 1, once every controller has converged.
    after: float = 2.0
    #: Settling band on |e|, rad.
    band: float = 0.01
    #: Cutoff of the high-pass that isolates chattering in u, Hz.
    cutoff_hz: float = 5.0
    #: Simulated time of the chi^ drift study, s.
    drift_horizon: float = 100.0
    #: Gains of the paper's controller in place of the paper's (``--gains``), in the comparison
    #: and in every variant of the drift study.
    gains: Mapping[str, float] = field(default_factory=dict)
    #: Other keywords of the paper's controller in the comparison (``--set``); the drift study
    #: keeps each variant's own law.
    controller: Mapping[str, Any] = field(default_factory=dict)

    def noise(self) -> MeasurementNoise:
        """The measurement noise of the ``noise`` scenario and the drift study."""
        return MeasurementNoise(
            x1=self.noise_x1, x2=self.noise_x2, acceleration=self.noise_acceleration, seed=self.seed
        )

    def as_dict(self) -> dict[str, Any]:
        """The settings as a JSON-ready dict (``gains`` and ``controller`` only when given)."""
        out = dataclasses.asdict(self)
        for name in ("gains", "controller"):
            if not out[name]:
                del out[name]
            else:
                out[name] = dict(out[name])
        return out


def paper_controller(settings: CompareSettings, **keywords: Any) -> Controller:
    """The paper's controller (``Controller.paper(T)``) with ``settings.gains`` and
    ``keywords`` (e.g. a drift remedy) applied."""
    return Controller(
        gains_with(Gains.paper(), settings.gains),
        **{"adaptation": "paper", "terminal_time": settings.terminal_time, **keywords},
    )


@dataclass(frozen=True)
class ControllerSpec:
    """One of the compared controllers."""

    #: Key in tables and JSON.
    key: str
    #: Label in figures.
    label: str
    #: Short label, under a box of a box plot.
    short: str
    #: A fresh controller for the settings.
    make: Callable[[CompareSettings], AnyController]


#: The paper's controller and the four baselines, with their default (paper-like) tunings; the
#: boundary layer of the SMC is the paper's Phi = 0.05 (here in rad/s, on s = c e + e').
CONTROLLERS: tuple[ControllerSpec, ...] = (
    ControllerSpec(
        "paper", "paper (adaptive PID DSMC)", "paper", lambda s: paper_controller(s, **s.controller)
    ),
    ControllerSpec("smc_sign", "SMC, sgn", "SMC sgn", lambda s: Smc(switching="sign")),
    ControllerSpec(
        "smc_boundary_layer", "SMC, boundary layer", "SMC layer", lambda s: Smc(switching="saturation", phi=0.05)
    ),
    ControllerSpec("super_twisting", "super-twisting", "super-tw.", lambda s: SuperTwisting()),
    ControllerSpec("pid", "PID", "PID", lambda s: Pid()),
)


@dataclass(frozen=True)
class Scenario:
    """The conditions of one column of the comparison."""

    #: Key in tables and JSON.
    key: str
    #: Title in figures and tables; ``{rate}`` is the sampling rate 1/dt.
    template: str
    #: "continuous" or "sampled".
    mode: Literal["continuous", "sampled"]
    #: Whether the controllers measure with noise.
    noisy: bool

    def title(self, settings: CompareSettings) -> str:
        """The title, with the sampling rate of ``settings``."""
        return self.template.format(rate=f"{1.0 / settings.dt:g} Hz")


#: (a) the paper's disturbance in continuous time, (b) plus measurement noise (which needs
#: sampling), (c) sampled without noise.
SCENARIOS: tuple[Scenario, ...] = (
    Scenario("disturbance", "(a) paper's disturbance, continuous", "continuous", False),
    Scenario("noise", "(b) + measurement noise, sampled at {rate}", "sampled", True),
    Scenario("sampled", "(c) sampled at {rate}, no noise", "sampled", False),
)


@dataclass(frozen=True)
class DriftVariant:
    """The paper's controller with one remedy for the drift of chi^ (or none)."""

    #: Key in JSON.
    key: str
    #: Label in figures.
    label: str
    #: The keywords of ``Controller`` (on top of ``adaptation="paper"``) that switch it on.
    keywords: dict[str, Any]


#: The paper's law (22), one remedy each: a dead zone |sigma| <= 0.2, leakage 0.5 /s
#: (sigma-modification), a bound chi^ <= 3 (above the 2.1 the noise-free run reaches in 10 s),
#: and the library's default, the recommended bounded adaptation (chi^ <= 2 Lambda_max = 19.68,
#: leakage 0.048 /s).
DRIFT_VARIANTS: tuple[DriftVariant, ...] = (
    DriftVariant("paper", "paper's law (22)", {}),
    DriftVariant("dead_zone", "dead zone |$\\sigma$| $\\leq$ 0.2", {"dead_zone": 0.2}),
    DriftVariant("leakage", "leakage 0.5 /s", {"leakage": 0.5}),
    DriftVariant("bound", "bound $\\hat\\chi \\leq$ 3", {"chi_hat_max": 3.0}),
    DriftVariant(
        "recommended", "recommended: $\\hat\\chi \\leq 2\\Lambda_{max}$, leakage", {"adaptation": "recommended"}
    ),
)

#: The metrics in the table: (field of Metrics, column heading with units).
METRIC_COLUMNS: tuple[tuple[str, str], ...] = (
    ("rms_after", "RMS e, t >= after (rad)"),
    ("max_after", "max abs e, t >= after (rad)"),
    ("iae", "IAE (rad s)"),
    ("itae", "ITAE (rad s^2)"),
    ("settling_time", "settling time (s)"),
    ("control_energy", "int u^2 (N^2 s)"),
    ("max_abs_u", "max abs u (N)"),
    ("total_variation_u", "TV(u) (N)"),
    ("high_frequency_energy_u", "int u_hp^2 above cutoff (N^2 s)"),
)


def tracking_error(sim: Simulation) -> np.ndarray:
    """The true tracking error x1 - x1d of a run (``sim.e`` is what the controller measured)."""
    return sim.x[:, 0] - sim.reference[:, 0]


def _metrics(sim: Simulation, settings: CompareSettings) -> Metrics:
    return metrics(
        sim.t, tracking_error(sim), sim.u, after=settings.after, band=settings.band, cutoff_hz=settings.cutoff_hz
    )


def _run(controller: AnyController, scenario: Scenario, settings: CompareSettings, horizon: float) -> Simulation:
    """One controller in one scenario on the paper's pendulum."""
    return simulate(
        controller,
        InvertedPendulum.paper(),
        Sine.paper(),
        PAPER_X0,
        horizon=horizon,
        dt=settings.dt,
        mode=scenario.mode,
        acceleration=settings.acceleration,
        noise=settings.noise() if scenario.noisy else None,
    )


@dataclass
class Comparison:
    """Every run of the comparison and its metrics, by scenario then controller key."""

    settings: CompareSettings
    runs: dict[str, dict[str, Simulation]]
    metrics: dict[str, dict[str, Metrics]]


def compare(settings: CompareSettings = CompareSettings()) -> Comparison:
    """Runs every controller of ``CONTROLLERS`` in every scenario of ``SCENARIOS``.

    Raises ``DsmcError`` for settings the core rejects (e.g. dt <= 0).
    """
    runs: dict[str, dict[str, Simulation]] = {}
    table: dict[str, dict[str, Metrics]] = {}
    for scenario in SCENARIOS:
        runs[scenario.key] = {c.key: _run(c.make(settings), scenario, settings, settings.horizon) for c in CONTROLLERS}
        table[scenario.key] = {key: _metrics(sim, settings) for key, sim in runs[scenario.key].items()}
    return Comparison(settings, runs, table)


def drift(settings: CompareSettings = CompareSettings()) -> dict[str, Simulation]:
    """The paper's controller with each of ``DRIFT_VARIANTS`` over ``drift_horizon`` seconds in
    the ``noise`` scenario (sampled, noisy), by variant key."""
    noisy = next(s for s in SCENARIOS if s.key == "noise")
    return {
        v.key: _run(paper_controller(settings, **v.keywords), noisy, settings, settings.drift_horizon)
        for v in DRIFT_VARIANTS
    }


def describe(controller: AnyController) -> dict[str, Any]:
    """The type and parameters of a controller, JSON-ready."""
    names = {
        Controller: ("gains", "terminal_time", "switching", "phi", "adaptive", "psi", "chi_hat0", "chi", "dead_zone",
                     "leakage", "chi_hat_max", "output_limit"),
        Smc: ("c", "k", "switching", "phi", "output_limit"),
        SuperTwisting: ("c", "lambda_", "alpha", "output_limit"),
        Pid: ("kp", "ki", "kd", "output_limit"),
    }[type(controller)]
    out: dict[str, Any] = {"type": type(controller).__name__}
    for name in names:
        value = getattr(controller, name)
        out[name] = value.as_dict() if isinstance(value, Gains) else value
    return out


def _chi_hat_at(sim: Simulation, times: tuple[float, ...]) -> dict[str, float]:
    """chi^ at the samples nearest to ``times``."""
    return {f"{t:g}": float(sim.chi_hat[int(np.argmin(np.abs(sim.t - t)))]) for t in times if t <= sim.t[-1]}


def to_json(comparison: Comparison, drift_runs: dict[str, Simulation] | None = None) -> dict[str, Any]:
    """The comparison (and the drift study) as a JSON-ready dict: settings, controllers with their
    parameters, scenarios, and the metrics of every run."""
    settings = comparison.settings
    out: dict[str, Any] = {
        "settings": settings.as_dict(),
        "plant": "the paper's inverted pendulum (eq. 29) with d = 0.3 cos(x1) + 0.2 cos(pi t) + 0.1 sin(1.5 t) u",
        "x0": list(PAPER_X0),
        "reference": "x1d = 0.5 sin(t)",
        "error": "metrics of the true tracking error x1 - x1d",
        "controllers": {c.key: {"label": c.label, **describe(c.make(settings))} for c in CONTROLLERS},
        "scenarios": {
            s.key: {
                "title": s.title(settings),
                "mode": s.mode,
                "noise": (
                    {"x1": settings.noise_x1, "x2": settings.noise_x2, "acceleration": settings.noise_acceleration,
                     "seed": settings.seed}
                    if s.noisy
                    else None
                ),
            }
            for s in SCENARIOS
        },
        "metrics": {
            scenario: {key: {**m.as_dict(), "final_chi_hat": float(comparison.runs[scenario][key].chi_hat[-1])}
                       for key, m in row.items()}
            for scenario, row in comparison.metrics.items()
        },
    }
    if drift_runs is not None:
        times = tuple(settings.drift_horizon * f for f in (0.1, 0.25, 0.5, 1.0))  # 10, 25, 50, 100 s
        out["drift"] = {
            "scenario": "noise",
            "horizon": settings.drift_horizon,
            "variants": {
                v.key: {
                    "label": v.label,
                    "keywords": v.keywords,
                    "chi_hat_at": _chi_hat_at(drift_runs[v.key], times),
                    **_metrics(drift_runs[v.key], settings).as_dict(),
                }
                for v in DRIFT_VARIANTS
            },
        }
    return out


def _cell(value: float | None) -> str:
    return "never" if value is None else f"{value:.3g}"


def markdown_table(comparison: Comparison) -> str:
    """One markdown table per scenario: a row per controller, a column per metric."""
    s = comparison.settings
    lines = [
        "# dsmc compare: the paper's controller against the baselines",
        "",
        f"Paper's pendulum and disturbance, x(0) = [0.5, -1], x1d = 0.5 sin(t), {s.horizon:g} s, "
        f"dt = {s.dt:g} s; e = x1 - x1d (true), after = {s.after:g} s, "
        f"settling band {s.band:g} rad, chattering cutoff {s.cutoff_hz:g} Hz.",
    ]
    labels = {c.key: c.label for c in CONTROLLERS}
    for scenario in SCENARIOS:
        lines += ["", f"## {scenario.title(s)}", ""]
        lines.append("| controller | " + " | ".join(heading for _, heading in METRIC_COLUMNS) + " |")
        lines.append("| --- |" + " ---: |" * len(METRIC_COLUMNS))
        for key, m in comparison.metrics[scenario.key].items():
            cells = [_cell(getattr(m, name)) for name, _ in METRIC_COLUMNS]
            lines.append(f"| {labels[key]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


# --- figures ----------------------------------------------------------------------------------

#: One colour per controller, the same in every figure.
COLOURS = {c.key: f"C{k}" for k, c in enumerate(CONTROLLERS)}
LABELS = {c.key: c.label for c in CONTROLLERS}
SHORT = {c.key: c.short for c in CONTROLLERS}


def _new(width: float, height: float) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def control_figure(runs: dict[str, Simulation], title: str, window: tuple[float, float] = (5.0, 5.1)) -> Figure:
    """u over time for each controller (a row each): the whole run on the left, the short
    ``window`` on the right, where chattering shows as switching from sample to sample."""
    from dsmc.plotting import axis_label, units_of

    fig = _new(9.0, 1.7 * len(runs) + 0.6)
    axes = fig.subplots(len(runs), 2, sharex="col", squeeze=False)
    for row, (key, sim) in zip(axes, runs.items()):
        whole, zoom = row
        whole.plot(sim.t, sim.u, color=COLOURS[key], linewidth=0.8)
        inside = (sim.t >= window[0]) & (sim.t <= window[1])
        zoom.plot(sim.t[inside], sim.u[inside], color=COLOURS[key], linewidth=0.9, drawstyle="steps-post")
        whole.axvspan(*window, color="0.85", zorder=0)
        whole.set_ylabel(axis_label("u", units=units_of(sim)))
        whole.set_title(LABELS[key], fontsize=9, loc="left")
        zoom.set_title(f"{LABELS[key]}, t in [{window[0]:g}, {window[1]:g}] s", fontsize=9, loc="left")
        for ax in row:
            ax.grid(True, color="0.92")
    axes[-1][0].set_xlabel("time $t$ (s)")
    axes[-1][1].set_xlabel("time $t$ (s)")
    first = runs[next(iter(runs))]
    axes[0][0].set_xlim(first.t[0], first.t[-1])
    fig.suptitle(f"Control input u, {title}", fontsize=11)
    return fig


def error_figure(comparison: Comparison) -> Figure:
    """|x1 - x1d| over time, log scale, every controller, one panel per scenario."""
    from dsmc.plotting import axis_label, units_of

    fig = _new(12.0, 3.8)
    axes = fig.subplots(1, len(SCENARIOS), sharey=True)
    for ax, scenario in zip(axes, SCENARIOS):
        for key, sim in comparison.runs[scenario.key].items():
            ax.semilogy(sim.t, np.maximum(np.abs(tracking_error(sim)), 1e-8), color=COLOURS[key],
                        linewidth=0.8, label=LABELS[key])
        ax.set_title(scenario.title(comparison.settings), fontsize=9)
        ax.set_xlabel("time $t$ (s)")
        ax.grid(True, color="0.92")
    some_run = comparison.runs[SCENARIOS[0].key][CONTROLLERS[0].key]
    axes[0].set_ylabel(axis_label("error", units=units_of(some_run), labels={"error": "$|x_1 - x_{1d}|$"}))
    axes[0].set_ylim(1e-8, 1.0)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8)
    fig.suptitle("Tracking error", fontsize=11)
    return fig


def chi_hat_figure(comparison: Comparison) -> Figure:
    """The paper's chi^ in each scenario (the baselines' gains are fixed)."""
    from dsmc.plotting import axis_label, units_of

    fig = _new(6.4, 3.6)
    ax = fig.add_subplot()
    # (a) and (c) nearly coincide: (a) drawn wide and pale, (c) dashed over it.
    styles = ({"linewidth": 3.5, "alpha": 0.45}, {"linewidth": 1.4}, {"linewidth": 1.4, "linestyle": "--"})
    for k, (scenario, style) in enumerate(zip(SCENARIOS, styles)):
        sim = comparison.runs[scenario.key]["paper"]
        ax.plot(sim.t, sim.chi_hat, color=f"C{k}", label=scenario.title(comparison.settings), **style)
    ax.set_xlabel("time $t$ (s)")
    ax.set_ylabel(axis_label("chi_hat", units=units_of(sim)))
    ax.set_title("Adaptive gain $\\hat\\chi$ of the paper's controller", fontsize=11)
    ax.grid(True, color="0.92")
    ax.legend(loc="upper left", fontsize=8)
    return fig


def _windows(sim: Simulation, values: np.ndarray, window: float) -> tuple[np.ndarray, np.ndarray]:
    """``values`` cut into consecutive windows of ``window`` seconds: (centres, shape (count, per))."""
    per = max(1, int(round(window / (sim.t[1] - sim.t[0]))))
    count = len(values) // per
    centres = sim.t[0] + (np.arange(count) + 0.5) * per * (sim.t[1] - sim.t[0])
    return centres, values[: count * per].reshape(count, per)


def drift_figure(runs: dict[str, Simulation], settings: CompareSettings) -> Figure:
    """chi^ over the drift study's horizon for the paper's law and each remedy (top), what the
    growing gain does to u (its total variation over 1 s windows: chattering, middle), and the
    tracking it buys (the RMS of the true error over 1 s windows, bottom)."""
    from dsmc.plotting import axis_label, units_of

    fig = _new(8.0, 8.0)
    top, middle, bottom = fig.subplots(3, 1, sharex=True)
    for k, variant in enumerate(DRIFT_VARIANTS):
        sim = runs[variant.key]
        top.plot(sim.t, sim.chi_hat, color=f"C{k}", linewidth=1.4, label=variant.label)
        centres, du = _windows(sim, np.abs(np.diff(sim.u, append=sim.u[-1])), 1.0)
        middle.semilogy(centres, du.sum(axis=1), color=f"C{k}", linewidth=1.0)
        centres, e = _windows(sim, tracking_error(sim), 1.0)
        bottom.semilogy(centres, np.sqrt(np.mean(e**2, axis=1)), color=f"C{k}", linewidth=1.0)
    units = units_of(runs[DRIFT_VARIANTS[0].key])
    u_unit = f" ({units['u']})" if units.get("u") else ""
    x1_unit = f" ({units['x1']})" if units.get("x1") else ""
    top.set_ylabel(axis_label("chi_hat", units=units))
    top.set_title(
        f"Drift of $\\hat\\chi$: sampled at {1 / settings.dt:g} Hz, noise {settings.noise_x1:g} rad on $x_1$, "
        f"{settings.noise_x2:g} rad/s on $x_2$, {settings.noise_acceleration:g} rad/s$^2$ on $\\dot x_2$",
        fontsize=9,
    )
    top.legend(loc="upper left", fontsize=8)
    middle.set_ylabel(f"total variation of $u$\nover 1 s{u_unit}")
    bottom.set_ylabel(f"RMS of $x_1 - x_{{1d}}$\nover 1 s{x1_unit}")
    bottom.set_xlabel("time $t$ (s)")
    for ax in (top, middle, bottom):
        ax.grid(True, color="0.92")
    bottom.set_xlim(0.0, runs[DRIFT_VARIANTS[0].key].t[-1])
    return fig


# --- command line ------------------------------------------------------------------------------

_DEFAULTS = CompareSettings()

DESCRIPTION = """\
Runs the paper's adaptive PID dynamic sliding mode controller (the paper's law exactly, as
python -m dsmc paper) and four baselines, each with a paper-like default tuning (conventional
SMC with sgn, the same with a boundary layer, super-twisting, PID), on the paper's pendulum and
disturbance from x(0) = [0.5, -1] tracking x1d = 0.5 sin(t), in three scenarios: (a) the
paper's disturbance in continuous time, (b) plus seeded measurement noise, sampled at 1/dt,
(c) sampled at 1/dt without noise.

Writes comparison.md and comparison.json (IAE, ISE, ITAE, RMS and max |e| for t >= --after,
settling time into --band, control energy, max |u|, total variation of u, energy of u above
--cutoff-hz), and in the --format chosen control_{disturbance,noise,sampled} (u of every
controller, whole run and a 0.1 s window where chattering shows), error, chi_hat, and drift:
chi^ of the paper's law over --drift-horizon seconds under the noise, against a dead zone,
leakage, a bound and the recommended bounded adaptation. --gains changes the paper's controller
everywhere; --set only in the comparison (the drift study keeps each variant's law)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The comparison's settings, and --gains/--set for the paper's controller."""
    parser.add_argument("--seed", type=int, default=_DEFAULTS.seed, help="seed of the measurement noise")
    parser.add_argument("--horizon", type=float, default=_DEFAULTS.horizon, help="simulated time, s")
    parser.add_argument(
        "--dt", type=float, default=_DEFAULTS.dt, help="RK4 step of (a) and sampling period of (b), (c), s"
    )
    parser.add_argument(
        "--terminal-time", "-T", type=float, default=_DEFAULTS.terminal_time, metavar="T",
        help="terminal time T of the paper's controller, s (eq. 7)",
    )
    parser.add_argument(
        "--drift-horizon", type=float, default=_DEFAULTS.drift_horizon, help="simulated time of the chi^ drift study, s"
    )
    parser.add_argument(
        "--acceleration", choices=("measured", "nominal"), default=_DEFAULTS.acceleration,
        help="the x2' the paper's controller uses (the baselines use none)",
    )
    parser.add_argument(
        "--after", type=float, default=_DEFAULTS.after,
        help="start of the window of the RMS and max |e| metrics, s: T + 1, once every controller has converged",
    )
    parser.add_argument("--band", type=float, default=_DEFAULTS.band, help="settling band on |e|, rad")
    parser.add_argument(
        "--cutoff-hz", type=float, default=_DEFAULTS.cutoff_hz,
        help="cutoff of the high-pass that isolates chattering in u, Hz (below the Nyquist frequency 1 / (2 dt))",
    )
    add_controller_options(parser, dedicated={"terminal_time": "--terminal-time"})


def main(args: argparse.Namespace) -> list[Path]:
    """Runs the comparison and the drift study; writes the tables and figures into
    ``args.out``; prints each scenario's RMS error and TV(u); returns the files written."""
    from dsmc.plotting import save

    settings = CompareSettings(
        horizon=args.horizon, dt=args.dt, terminal_time=args.terminal_time, acceleration=args.acceleration,
        seed=args.seed, after=args.after, band=args.band, cutoff_hz=args.cutoff_hz, drift_horizon=args.drift_horizon,
        gains=dict(args.gains), controller=dict(args.settings),
    )
    comparison = compare(settings)
    drift_runs = drift(settings)
    out = Path(args.out)
    paths = []
    start = min(5.0, 0.5 * settings.horizon)
    window = (start, min(start + 0.1, settings.horizon))
    for scenario in SCENARIOS:
        fig = control_figure(comparison.runs[scenario.key], scenario.title(settings), window)
        paths.append(save(fig, out, f"control_{scenario.key}", args))
    paths.append(save(error_figure(comparison), out, "error", args))
    paths.append(save(chi_hat_figure(comparison), out, "chi_hat", args))
    paths.append(save(drift_figure(drift_runs, settings), out, "drift", args))
    markdown = markdown_table(comparison)
    table = to_json(comparison, drift_runs)
    paths += [write_atomically(out / "comparison.md", lambda p: p.write_text(markdown)),
              write_json(out / "comparison.json", table)]
    for scenario in SCENARIOS:
        row = comparison.metrics[scenario.key]
        cells = ", ".join(
            f"{c.key} {row[c.key].rms_after:.2g} rad / TV {row[c.key].total_variation_u:.3g} N" for c in CONTROLLERS
        )
        print(f"{scenario.title(settings)}: RMS e / TV(u): {cells}")
    end = f"{settings.drift_horizon:g}"
    print(
        "chi^ at the end of the drift study: "
        + ", ".join(f"{k} {v['chi_hat_at'].get(end, float('nan')):.3g}" for k, v in table["drift"]["variants"].items())
    )
    return paths
