"""The paper's controller against the controllers a user would otherwise pick, on the paper's
pendulum (``python -m dsmc compare``), and the drift of its chi^ under noise with the remedies.

Three scenarios, each a change of one thing from the one before it:

- ``disturbance``: the paper's setting, its disturbance, continuous time (RK4 at dt);
- ``sampled``: the controllers sampled at 1/dt (1 kHz), the plant integrated by RK4 with u held;
- ``noise``: sampled as above, with seeded white noise on what the controllers measure.

Every controller starts from x(0) = [0.5, -1] and tracks x1d = 0.5 sin(t); the metrics are those
of ``dsmc.metrics`` on the true tracking error x1 - x1d (not the noisy one the controller saw).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal, Union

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
from dsmc.paper import PAPER_X0

__all__ = [
    "CONTROLLERS",
    "DRIFT_VARIANTS",
    "METRIC_COLUMNS",
    "SCENARIOS",
    "AnyController",
    "Comparison",
    "CompareSettings",
    "ControllerSpec",
    "DriftVariant",
    "Scenario",
    "compare",
    "describe",
    "drift",
    "markdown_table",
    "to_json",
    "tracking_error",
]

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

    def noise(self) -> MeasurementNoise:
        """The measurement noise of the ``noise`` scenario and the drift study."""
        return MeasurementNoise(
            x1=self.noise_x1, x2=self.noise_x2, acceleration=self.noise_acceleration, seed=self.seed
        )

    def as_dict(self) -> dict[str, Any]:
        """The settings as a JSON-ready dict."""
        return dataclasses.asdict(self)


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
        "paper", "paper (adaptive PID DSMC)", "paper",
        lambda s: Controller(Gains.paper(), terminal_time=s.terminal_time),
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
    #: Title in figures and tables.
    title: str
    #: "continuous" or "sampled".
    mode: Literal["continuous", "sampled"]
    #: Whether the controllers measure with noise.
    noisy: bool


#: (a) the paper's disturbance in continuous time, (b) plus measurement noise (which needs
#: sampling), (c) sampled at 1 kHz without noise.
SCENARIOS: tuple[Scenario, ...] = (
    Scenario("disturbance", "(a) paper's disturbance, continuous", "continuous", False),
    Scenario("noise", "(b) + measurement noise, sampled at 1 kHz", "sampled", True),
    Scenario("sampled", "(c) sampled at 1 kHz, no noise", "sampled", False),
)


@dataclass(frozen=True)
class DriftVariant:
    """The paper's controller with one remedy for the drift of chi^ (or none)."""

    #: Key in JSON.
    key: str
    #: Label in figures.
    label: str
    #: The keywords of ``Controller`` that switch the remedy on.
    keywords: dict[str, float]


#: The paper's law (22) and one remedy each: a dead zone |sigma| <= 0.2, leakage 0.5 /s
#: (sigma-modification), a bound chi^ <= 3 (above the 2.1 the noise-free run reaches in 10 s).
DRIFT_VARIANTS: tuple[DriftVariant, ...] = (
    DriftVariant("paper", "paper's law (22)", {}),
    DriftVariant("dead_zone", "dead zone |$\\sigma$| $\\leq$ 0.2", {"dead_zone": 0.2}),
    DriftVariant("leakage", "leakage 0.5 /s", {"leakage": 0.5}),
    DriftVariant("bound", "bound $\\hat\\chi \\leq$ 3", {"chi_hat_max": 3.0}),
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
    out = {}
    for variant in DRIFT_VARIANTS:
        controller = Controller(Gains.paper(), terminal_time=settings.terminal_time, **variant.keywords)
        out[variant.key] = _run(controller, noisy, settings, settings.drift_horizon)
    return out


def describe(controller: AnyController) -> dict[str, Any]:
    """The type and parameters of a controller, JSON-ready."""
    names = {
        Controller: ("gains", "terminal_time", "switching", "phi", "psi", "chi_hat0", "dead_zone", "leakage",
                     "chi_hat_max", "output_limit"),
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
                "title": s.title,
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
    lines = [
        "# dsmc compare: the paper's controller against the baselines",
        "",
        f"Paper's pendulum and disturbance, x(0) = [0.5, -1], x1d = 0.5 sin(t), {comparison.settings.horizon:g} s, "
        f"dt = {comparison.settings.dt:g} s; e = x1 - x1d (true), after = {comparison.settings.after:g} s, "
        f"settling band {comparison.settings.band:g} rad, chattering cutoff {comparison.settings.cutoff_hz:g} Hz.",
    ]
    labels = {c.key: c.label for c in CONTROLLERS}
    for scenario in SCENARIOS:
        lines += ["", f"## {scenario.title}", ""]
        lines.append("| controller | " + " | ".join(heading for _, heading in METRIC_COLUMNS) + " |")
        lines.append("| --- |" + " ---: |" * len(METRIC_COLUMNS))
        for key, m in comparison.metrics[scenario.key].items():
            cells = [_cell(getattr(m, name)) for name, _ in METRIC_COLUMNS]
            lines.append(f"| {labels[key]} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"
