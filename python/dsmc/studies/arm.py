"""The two-link arm (``python -m dsmc arm``): the paper's controller on N = 2 coupled channels,
its setup, the choices it leaves open, one run, a summary, and its figures.

The planar two-link arm of dsmc-core (``TwoLinkArm.standard()``: two uniform 1 kg, 1 m rods in a
vertical plane, with the disturbance torque ``ArmDisturbance.standard()``) tracks the shoulder
angle q1d = 0.5 sin(t) and the elbow angle q2d = 0.4 + 0.3 sin(1.5 t) from q(0) = (0.2, 0.6) rad,
at rest: 0.2 rad off on both joints. Both joints use the paper's gains, boundary layer and
adaptation law (22), unbounded as in the paper (the study gives ``leakage=0`` and a bound of 1e9
that chi^ never nears, the figures of the study as first published). The adaptation rate is
psi = 50, not the pendulum's 4.5: the disturbance reaches the joints through M^-1 and the arm's
Lambda (eq. 14) is about ten times the pendulum's, so psi = 4.5 would take most of the run to
adapt. ``ArmSettings`` holds the choices, with the defaults of ``python -m dsmc arm``.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from dsmc._dsmc import Controller, Gains, Simulation, Sine, TwoLinkArm, simulate
from dsmc.studies.common import MULTI_CONTROLLER_KEYWORDS, add_controller_options, gains_with, write_json

__all__ = [
    "ARM_FIGURES",
    "ARM_JOINTS",
    "ARM_REFERENCE",
    "ARM_X0",
    "DESCRIPTION",
    "HELP",
    "NAME",
    "PAPER_LAW",
    "ArmSettings",
    "add_arguments",
    "arm_reference",
    "controller",
    "figures",
    "initial_torque",
    "main",
    "run",
    "summarize",
]

NAME = "arm"
HELP = "the controller on a two-link robot arm (N = 2 channels): figures and summary.json"

#: The channels, in order.
ARM_JOINTS = ("shoulder", "elbow")

#: q(0) = (0.2, 0.6) rad and q'(0) = 0: 0.2 rad off the reference on both joints, at rest.
ARM_X0 = ((0.2, 0.6), (0.0, 0.0))

#: The joint references, as text.
ARM_REFERENCE = ("q1d = 0.5 sin(t)", "q2d = 0.4 + 0.3 sin(1.5 t)")

#: The keywords that make Controller's per-channel default (the recommended adaptation)
#: the paper's law (22): no leakage, and a bound chi^ <= 1e9 (the largest the core accepts) that
#: no run of the study comes near.
PAPER_LAW = {"leakage": 0.0, "chi_hat_max": 1e9}


def arm_reference() -> list[Sine]:
    """The joint references: shoulder 0.5 sin(t), elbow 0.4 + 0.3 sin(1.5 t), rad."""
    return [Sine(0.5), Sine(0.3, omega=1.5, offset=0.4)]


@dataclass(frozen=True)
class ArmSettings:
    """The choices of the arm study, with the defaults of ``python -m dsmc arm``."""

    #: Terminal time T of each l_i(t) (eq. 7), s.
    terminal_time: float = 1.0
    #: Simulated time, s.
    horizon: float = 15.0
    #: Integration step (the sampling period in sampled mode), s.
    dt: float = 1e-3
    #: "continuous" (controller and arm integrated together by RK4) or "sampled" (the
    #: controller steps every dt, the arm by RK4 with the torques held).
    mode: Literal["continuous", "sampled"] = "continuous"
    #: The q'' the law uses: "measured" (the true joint accelerations) or "nominal" (f + B u).
    acceleration: Literal["measured", "nominal"] = "measured"
    #: RK4 steps of the arm per control sample (sampled mode only).
    plant_substeps: int = 1
    #: Adaptation rate psi of chi^' = psi |sigma| (eq. 22), both joints.
    psi: float = 50.0
    #: chi^(0), both joints.
    chi_hat0: float = 0.0
    #: tau(0): "zero", or "gravity" for the torque g(q(0)) that holds the arm at q(0).
    tau0: Literal["zero", "gravity"] = "zero"
    #: Gains in place of the paper's (``--gains``), both joints; empty: the paper's.
    gains: Mapping[str, float] = field(default_factory=dict)
    #: Other keywords of ``Controller`` (``--set``), both joints; they replace
    #: ``PAPER_LAW``'s where they name the same setting.
    controller: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Rejects settings that do not go together (the core checks the values themselves)."""
        if self.mode not in ("continuous", "sampled"):
            raise ValueError(f"mode must be continuous or sampled, not {self.mode!r}")
        if self.acceleration not in ("measured", "nominal"):
            raise ValueError(f"acceleration must be measured or nominal, not {self.acceleration!r}")
        if self.mode == "continuous" and self.plant_substeps != 1:
            raise ValueError("plant_substeps applies only to mode sampled")
        if self.tau0 not in ("zero", "gravity"):
            raise ValueError(f"tau0 must be zero or gravity, not {self.tau0!r}")

    def as_dict(self) -> dict[str, Any]:
        """The settings as a JSON-ready dict (``gains`` and ``controller`` only when given)."""
        out = dataclasses.asdict(self)
        for name in ("gains", "controller"):
            if not out[name]:
                del out[name]
            else:
                out[name] = dict(out[name])
        return out


def initial_torque(settings: ArmSettings, arm: TwoLinkArm) -> list[float]:
    """tau(0) per joint, N m, as ``settings.tau0`` says."""
    if settings.tau0 == "gravity":
        return [float(v) for v in arm.gravity_torque(ARM_X0[0])]
    return [0.0, 0.0]


def controller(settings: ArmSettings, arm: TwoLinkArm | None = None) -> Controller:
    """The study's controller: the paper's gains and law on both joints, with ``settings``."""
    arm = TwoLinkArm.standard() if arm is None else arm
    keywords: dict[str, Any] = {**PAPER_LAW, **settings.controller}
    if keywords.get("chi") is not None:  # a fixed chi: no adaptation to bound
        if settings.psi != ArmSettings.psi or settings.chi_hat0 != ArmSettings.chi_hat0:
            raise ValueError("psi and chi_hat0 apply to an adaptive chi^, not to a fixed chi")
        for name in ("leakage", "chi_hat_max"):
            if name not in settings.controller:
                keywords.pop(name, None)
    else:
        keywords.update(psi=settings.psi, chi_hat0=settings.chi_hat0)
    return Controller(
        gains_with(Gains.paper(), settings.gains),
        channels=2,
        terminal_time=settings.terminal_time,
        u0=initial_torque(settings, arm),
        **keywords,
    )


def run(settings: ArmSettings = ArmSettings()) -> Simulation:
    """Simulates the arm study with ``settings`` (see the module docs).

    Raises ``DsmcError`` for settings the core rejects (e.g. dt <= 0).
    """
    arm = TwoLinkArm.standard()
    return simulate(
        controller(settings, arm),
        arm,
        arm_reference(),
        ARM_X0,
        horizon=settings.horizon,
        dt=settings.dt,
        mode=settings.mode,
        acceleration=settings.acceleration,
        plant_substeps=settings.plant_substeps if settings.mode == "sampled" else None,
    )


def summarize(sim: Simulation, settings: ArmSettings) -> dict[str, Any]:
    """The numbers to check a run by, per joint (lists in ``ARM_JOINTS`` order), and the settings.

    As for the pendulum, the ``..._after_T_plus_1s`` values are taken over t >= T + 1 s, in rad;
    they are None when the horizon ends before T + 1 s. chi^ takes a few seconds to catch up with the arm's
    disturbance, so the errors over the final third of the run, once adapted, are given too.
    Torques are in N m.
    """
    window_start = settings.terminal_time + 1.0
    after = sim.t >= window_start - 1e-9 * settings.dt
    final_start = float(sim.t[0] + 2.0 * (sim.t[-1] - sim.t[0]) / 3.0)
    final = sim.t >= final_start

    def per_joint(values: np.ndarray, reduce) -> list[float] | None:
        """``reduce`` of each column, None (JSON null) when there are no rows."""
        return [float(reduce(values[:, j])) for j in range(values.shape[1])] if len(values) else None

    def peak(values: np.ndarray) -> list[float] | None:
        return per_joint(values, lambda v: np.max(np.abs(v)))

    def rms(values: np.ndarray) -> list[float] | None:
        return per_joint(values, lambda v: np.sqrt(np.mean(v**2)))

    arm = TwoLinkArm.standard()
    d = arm.disturbance
    return {
        "joints": list(ARM_JOINTS),
        "max_abs_error_after_T_plus_1s": peak(sim.e[after]),
        "rms_error_after_T_plus_1s": rms(sim.e[after]),
        "max_abs_velocity_error_after_T_plus_1s": peak(sim.e_dot[after]),
        "error_window_start_s": window_start,
        "max_abs_error_final_third": peak(sim.e[final]),
        "final_third_start_s": final_start,
        "max_abs_tau": peak(sim.u),
        "final_tau": [float(v) for v in sim.u[-1]],
        "total_variation_tau": [float(v) for v in np.sum(np.abs(np.diff(sim.u, axis=0)), axis=0)],
        "final_chi_hat": [float(v) for v in sim.chi_hat[-1]],
        "s0": [float(v) for v in sim.s[0]],
        "sigma0": [float(v) for v in sim.sigma[0]],
        "max_abs_sigma_after_T_plus_1s": peak(sim.sigma[after]),
        "samples": len(sim),
        "settings": settings.as_dict(),
        "tau0": initial_torque(settings, arm),
        "fixed": {
            "gains": Gains.paper().as_dict(),
            "switching": "saturation",
            "phi": 0.05,
            "adaptation": "the paper's (22), unbounded (leakage 0, chi^ <= 1e9) unless settings.controller says otherwise",
            "q0": list(ARM_X0[0]),
            "q_dot0": list(ARM_X0[1]),
            "reference": list(ARM_REFERENCE),
            "arm": {
                "mass": [arm.mass1, arm.mass2],
                "length": [arm.length1, arm.length2],
                "com": [arm.com1, arm.com2],
                "inertia": [arm.inertia1, arm.inertia2],
                "gravity": arm.gravity,
            },
            "disturbance": {
                "amplitude": [d.amplitude1, d.amplitude2],
                "frequency": [d.frequency1, d.frequency2],
                "formula": "tau_d,i = amplitude_i sin(frequency_i t), N m (no friction)",
            },
        },
        "integration": (
            "fixed-step RK4 of (q, q', tau, int s, chi^) together"
            if settings.mode == "continuous"
            else "controller: explicit Euler per sample; arm: RK4 with tau held"
        ),
    }


# --- figures ----------------------------------------------------------------------------------

#: The figures' file stems, in the order ``figures`` writes them.
ARM_FIGURES = ("arm_tracking", "arm_error", "arm_torque", "arm_sigma", "arm_chi_hat")

#: Joint angles q_i and torques tau_i, in the labels of the arm's figures.
ARM_LABELS = {
    "x1": "$q_{i}$",
    "error": "$q_{i} - q_{{i}d}$",
    "u": "$\\tau_{i}$",
    "sigma": "$\\sigma_{i}$",
    "chi_hat": "$\\hat\\chi_{i}$",
}


def figures(
    sim: Simulation,
    out_dir: str | Path,
    args: Any = None,
    *,
    arm: TwoLinkArm | None = None,
    terminal_time: float | None = None,
) -> list[Path]:
    """Writes the arm figures (``ARM_FIGURES``) of ``sim`` into ``out_dir`` with
    ``dsmc.plotting.save`` (``args.format``, ``args.dpi``); with ``arm``, the torque figure shows
    the gravity torque g(q) along the run, dashed. Returns the paths."""
    from dsmc import plotting as p

    common = dict(channels=ARM_JOINTS, labels=ARM_LABELS, terminal_time=terminal_time)
    extra = None if arm is None else {"gravity torque $g_i(q)$": np.array([arm.gravity_torque(q) for q in sim.x1])}
    references = [text.replace("x_{1d}", f"q_{{{i + 1}d}}") for i, text in enumerate(p.reference_labels(sim))]
    drawn = (
        p.tracking_figure(
            sim, title="Joint tracking: two-link arm", symbols={"x1": "joint angle $q_i$"}, references=references,
            **common,
        ),
        p.error_figure(sim, **common),
        p.signal_figure(sim, "u", title="Joint torques", symbols={"u": "torque $\\tau_i$"}, extra=extra, **common),
        p.sigma_figure(
            sim, title="PID sliding manifolds $\\sigma_i(t)$ (linear within $\\pm\\Phi$, logarithmic beyond)", **common
        ),
        p.chi_hat_figure(sim, title="Adaptive switching gains $\\hat\\chi_i$", **common),
    )
    return [p.save(fig, out_dir, stem, args) for stem, fig in zip(ARM_FIGURES, drawn)]


# --- command line ------------------------------------------------------------------------------

_DEFAULTS = ArmSettings()

DESCRIPTION = """\
Simulates the planar two-link arm (two uniform 1 kg, 1 m rods in a vertical plane, g = 9.81,
with the disturbance torque tau_d = (sin(pi t), 0.5 sin(1.5 t)) N m) under the N-channel
adaptive PID dynamic sliding mode controller: one channel per joint, the paper's gains,
boundary layer Phi = 0.05 and adaptation law (22) on each, the law solved with the coupled
input matrix B = M(q)^-1. The joints track q1d = 0.5 sin(t) and q2d = 0.4 + 0.3 sin(1.5 t) from
q(0) = (0.2, 0.6) rad at rest. Writes arm_tracking, arm_error, arm_torque, arm_sigma and
arm_chi_hat in the --format chosen, and summary.json into --out.

The adaptation rate defaults to psi = 50 (the pendulum's 4.5 adapts too slowly for the arm's
disturbance, which reaches the joints through M^-1). summary.json records every setting."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The arm study's settings, and --gains/--set."""
    parser.add_argument(
        "--terminal-time", "-T", type=float, default=_DEFAULTS.terminal_time, metavar="T",
        help="terminal time T of each joint's l(t), s (eq. 7)",
    )
    parser.add_argument("--horizon", type=float, default=_DEFAULTS.horizon, help="simulated time, s")
    parser.add_argument(
        "--dt", type=float, default=_DEFAULTS.dt,
        help="fixed step, s: the RK4 step, or the sampling period in sampled mode",
    )
    parser.add_argument(
        "--mode", choices=("continuous", "sampled"), default=_DEFAULTS.mode,
        help="continuous: controller and arm integrated together by RK4; sampled: the controller "
        "steps every dt with explicit Euler, the arm by RK4 with the torques held",
    )
    parser.add_argument(
        "--acceleration", choices=("measured", "nominal"), default=_DEFAULTS.acceleration,
        help="the q'' the law uses: measured (the true joint accelerations) or nominal (the model "
        "f + B tau, which misses tau_d)",
    )
    parser.add_argument(
        "--plant-substeps", type=int, default=_DEFAULTS.plant_substeps,
        help="RK4 steps of the arm per control sample (sampled mode only)",
    )
    parser.add_argument("--psi", type=float, default=_DEFAULTS.psi, help="adaptation rate psi of both joints (eq. 22)")
    parser.add_argument("--chi-hat0", type=float, default=_DEFAULTS.chi_hat0, help="initial switching gain chi^(0)")
    parser.add_argument(
        "--tau0", choices=("zero", "gravity"), default=_DEFAULTS.tau0,
        help="initial torque: zero, or gravity (the torque that holds the arm at q(0))",
    )
    add_controller_options(
        parser,
        keywords=MULTI_CONTROLLER_KEYWORDS,
        dedicated={"terminal_time": "--terminal-time", "psi": "--psi", "chi_hat0": "--chi-hat0", "u0": "--tau0"},
        what="both joints' controllers",
    )


def main(args: argparse.Namespace) -> list[Path]:
    """Runs the arm study with the parsed ``args``; writes the figures and summary.json into
    ``args.out``, prints the numbers to check, and returns the files written."""
    settings = ArmSettings(
        terminal_time=args.terminal_time,
        horizon=args.horizon,
        dt=args.dt,
        mode=args.mode,
        acceleration=args.acceleration,
        plant_substeps=args.plant_substeps,
        psi=args.psi,
        chi_hat0=args.chi_hat0,
        tau0=args.tau0,
        gains=dict(args.gains),
        controller=dict(args.settings),
    )
    sim = run(settings)
    summary = summarize(sim, settings)
    paths = figures(sim, args.out, args, arm=TwoLinkArm.standard(), terminal_time=settings.terminal_time)
    paths.append(write_json(Path(args.out) / "summary.json", summary))
    errors = summary["max_abs_error_after_T_plus_1s"]
    error_text = "n/a (horizon < T + 1 s)" if errors is None else ", ".join(f"{e:.3g}" for e in errors) + " rad"
    print(
        f"max |e| for t >= T + 1 s (shoulder, elbow): {error_text}; max |tau|: "
        + ", ".join(f"{v:.3g}" for v in summary["max_abs_tau"])
        + " N m; final chi^: "
        + ", ".join(f"{v:.3g}" for v in summary["final_chi_hat"])
    )
    return paths
