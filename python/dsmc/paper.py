"""The paper's Section 4 study as data: its setup, the choices it leaves open, one run, a summary.

The paper gives the pendulum (eq. 29), the disturbance, the gains, x(0) = [0.5, -1] and
x1d = 0.5 sin(t) (eq. 30). It does not give the terminal time T, the simulated horizon, u(0),
chi^(0), the integration method or its step: ``PaperSettings`` holds those choices, with the
defaults used by ``python -m dsmc paper``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from dsmc._dsmc import Controller, Gains, InvertedPendulum, Simulation, Sine, simulate

__all__ = ["PAPER_X0", "PaperSettings", "run", "summarize"]

#: x(0) = [0.5, -1] (Section 4): angle in rad, angular velocity in rad/s.
PAPER_X0 = (0.5, -1.0)


@dataclass(frozen=True)
class PaperSettings:
    """The choices the paper leaves open, with the defaults of ``python -m dsmc paper``."""

    #: Terminal time T of l(t) (eq. 7), s: the surface starts at the initial error and reaches
    #: the origin at T. Not given in the paper.
    terminal_time: float = 1.0
    #: Simulated time, s (the paper's figures suggest about 10 s).
    horizon: float = 10.0
    #: Integration step (the sampling period in sampled mode), s.
    dt: float = 1e-3
    #: "continuous": controller and plant integrated together by RK4 (the paper's
    #: continuous-time setting); "sampled": the controller steps every dt (explicit Euler on
    #: u, int(s), chi^) and the plant is integrated by RK4 with u held, as firmware runs it.
    mode: Literal["continuous", "sampled"] = "continuous"
    #: Where the controller's x2' comes from (the law needs it through s' and f'): "measured",
    #: the plant's true acceleration (an ideal accelerometer), or "nominal", the model f + b u.
    acceleration: Literal["measured", "nominal"] = "measured"
    #: RK4 steps of the plant per control sample (sampled mode only).
    plant_substeps: int = 1
    #: u(0), N.
    u0: float = 0.0
    #: chi^(0), the initial switching gain.
    chi_hat0: float = 0.0

    def __post_init__(self) -> None:
        """Rejects settings that do not go together (the core checks the values themselves)."""
        if self.mode not in ("continuous", "sampled"):
            raise ValueError(f"mode must be continuous or sampled, not {self.mode!r}")
        if self.acceleration not in ("measured", "nominal"):
            raise ValueError(f"acceleration must be measured or nominal, not {self.acceleration!r}")
        if self.mode == "continuous" and self.plant_substeps != 1:
            raise ValueError("plant_substeps applies only to mode sampled")

    def as_dict(self) -> dict[str, Any]:
        """The settings as a JSON-ready dict."""
        return dataclasses.asdict(self)


def run(settings: PaperSettings) -> Simulation:
    """Simulates the paper's Section 4 with ``settings``: the pendulum with its disturbance, the
    paper's gains (saturation Phi = 0.05, adaptive psi = 4.5), x(0) = [0.5, -1], x1d = 0.5 sin(t).

    Raises ``DsmcError`` for settings the core rejects (e.g. dt <= 0).
    """
    controller = Controller(
        Gains.paper(),
        terminal_time=settings.terminal_time,
        u0=settings.u0,
        chi_hat0=settings.chi_hat0,
    )
    return simulate(
        controller,
        InvertedPendulum.paper(),
        Sine.paper(),
        PAPER_X0,
        horizon=settings.horizon,
        dt=settings.dt,
        mode=settings.mode,
        acceleration=settings.acceleration,
        plant_substeps=settings.plant_substeps if settings.mode == "sampled" else None,
    )


def summarize(sim: Simulation, settings: PaperSettings) -> dict[str, Any]:
    """The numbers a reader checks against the paper's figures, and the settings behind them.

    Errors "after T" are taken over t >= T + 1 s (the surface reaches the origin at T; the
    extra second lets the reaching transient settle), in rad for the angle; they are None when
    the horizon ends before T + 1 s.
    """
    window_start = settings.terminal_time + 1.0
    after = sim.t >= window_start - 1e-9 * settings.dt
    e_after = sim.e[after]
    e_dot_after = sim.e_dot[after]

    def peak(values: np.ndarray) -> float | None:
        """max |values|, None (JSON null) when empty: a horizon shorter than T + 1 s."""
        return float(np.max(np.abs(values))) if values.size else None

    def rms(values: np.ndarray) -> float | None:
        """The root mean square, None when empty."""
        return float(np.sqrt(np.mean(values**2))) if values.size else None

    return {
        "max_abs_error_after_T": peak(e_after),
        "rms_error_after_T": rms(e_after),
        "max_abs_velocity_error_after_T": peak(e_dot_after),
        "error_window_start_s": window_start,
        "max_abs_u": peak(sim.u),
        "final_u": float(sim.u[-1]),
        "total_variation_u": float(np.sum(np.abs(np.diff(sim.u)))),
        "final_chi_hat": float(sim.chi_hat[-1]),
        "s0": float(sim.s[0]),
        "sigma0": float(sim.sigma[0]),
        "max_abs_s_after_T": peak(sim.s[after]),
        "max_abs_sigma_after_T": peak(sim.sigma[after]),
        "samples": len(sim),
        "settings": settings.as_dict(),
        "fixed_by_the_paper": {
            "gains": Gains.paper().as_dict(),
            "switching": "saturation",
            "phi": 0.05,
            "psi": 4.5,
            "x0": list(PAPER_X0),
            "reference": "x1d = 0.5 sin(t)",
            "disturbance": "d = 0.3 cos(x1) + 0.2 cos(pi t) + 0.1 sin(1.5 t) u",
        },
        "integration": (
            "fixed-step RK4 of (x1, x2, u, int s, chi^) together"
            if settings.mode == "continuous"
            else "controller: explicit Euler per sample; plant: RK4 with u held"
        ),
    }
