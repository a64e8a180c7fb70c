"""The two-link arm study as data: its setup, the choices it leaves open, one run, a summary.

The paper's controller on N = 2 coupled channels: the planar two-link arm of dsmc-core
(``TwoLinkArm.standard()``: two uniform 1 kg, 1 m rods in a vertical plane, with the disturbance
torque ``ArmDisturbance.standard()``), tracking the shoulder angle q1d = 0.5 sin(t) and the elbow
angle q2d = 0.4 + 0.3 sin(1.5 t) from q(0) = (0.2, 0.6) rad, at rest: 0.2 rad off on both joints.
Both joints use the paper's gains and boundary layer; the adaptation rate is psi = 50, not the
pendulum's 4.5: the disturbance reaches the joints through M^-1 and the arm's Lambda (eq. 14) is
about ten times the pendulum's, so psi = 4.5 would take most of the run to adapt.
``ArmSettings`` holds the choices, with the defaults of ``python -m dsmc arm``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from dsmc._dsmc import Gains, MultiController, MultiSimulation, Sine, TwoLinkArm, simulate_multi

__all__ = [
    "ARM_JOINTS",
    "ARM_REFERENCE",
    "ARM_X0",
    "ArmSettings",
    "arm_reference",
    "initial_torque",
    "run",
    "summarize",
]

#: The channels, in order.
ARM_JOINTS = ("shoulder", "elbow")

#: q(0) = (0.2, 0.6) rad and q'(0) = 0: 0.2 rad off the reference on both joints, at rest.
ARM_X0 = ((0.2, 0.6), (0.0, 0.0))

#: The joint references, as text.
ARM_REFERENCE = ("q1d = 0.5 sin(t)", "q2d = 0.4 + 0.3 sin(1.5 t)")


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
        """The settings as a JSON-ready dict."""
        return dataclasses.asdict(self)


def initial_torque(settings: ArmSettings, arm: TwoLinkArm) -> list[float]:
    """tau(0) per joint, N m, as ``settings.tau0`` says."""
    if settings.tau0 == "gravity":
        return [float(v) for v in arm.gravity_torque(ARM_X0[0])]
    return [0.0, 0.0]


def run(settings: ArmSettings) -> MultiSimulation:
    """Simulates the arm study with ``settings`` (see the module docs).

    Raises ``DsmcError`` for settings the core rejects (e.g. dt <= 0).
    """
    arm = TwoLinkArm.standard()
    controller = MultiController(
        Gains.paper(),
        channels=2,
        terminal_time=settings.terminal_time,
        psi=settings.psi,
        chi_hat0=settings.chi_hat0,
        u0=initial_torque(settings, arm),
    )
    return simulate_multi(
        controller,
        arm,
        arm_reference(),
        ARM_X0,
        horizon=settings.horizon,
        dt=settings.dt,
        mode=settings.mode,
        acceleration=settings.acceleration,
        plant_substeps=settings.plant_substeps if settings.mode == "sampled" else None,
    )


def summarize(sim: MultiSimulation, settings: ArmSettings) -> dict[str, Any]:
    """The numbers to check a run by, per joint (lists in ``ARM_JOINTS`` order), and the settings.

    As for the pendulum, errors "after T" are taken over t >= T + 1 s, in rad; they are None
    when the horizon ends before T + 1 s. chi^ takes a few seconds to catch up with the arm's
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
        "max_abs_error_after_T": peak(sim.e[after]),
        "rms_error_after_T": rms(sim.e[after]),
        "max_abs_velocity_error_after_T": peak(sim.e_dot[after]),
        "error_window_start_s": window_start,
        "max_abs_error_final_third": peak(sim.e[final]),
        "final_third_start_s": final_start,
        "max_abs_tau": peak(sim.u),
        "final_tau": [float(v) for v in sim.u[-1]],
        "total_variation_tau": [float(v) for v in np.sum(np.abs(np.diff(sim.u, axis=0)), axis=0)],
        "final_chi_hat": [float(v) for v in sim.chi_hat[-1]],
        "s0": [float(v) for v in sim.s[0]],
        "sigma0": [float(v) for v in sim.sigma[0]],
        "max_abs_sigma_after_T": peak(sim.sigma[after]),
        "samples": len(sim),
        "settings": settings.as_dict(),
        "tau0": initial_torque(settings, arm),
        "fixed": {
            "gains": Gains.paper().as_dict(),
            "switching": "saturation",
            "phi": 0.05,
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
