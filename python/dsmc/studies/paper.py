"""The paper's Section 4 (``python -m dsmc paper``): its setup, the choices it leaves open, one
run, a summary, and Figs. 2-7 with the paper's captions and labels.

The paper gives the pendulum (eq. 29), the disturbance, the gains, x(0) = [0.5, -1] and
x1d = 0.5 sin(t) (eq. 30). It does not give the terminal time T, the simulated horizon, u(0),
chi^(0), the integration method or its step: ``PaperSettings`` holds those choices, with the
defaults of ``python -m dsmc paper``. The controller is the paper's exactly,
``Controller.paper(T)``: its adaptation (22) is unbounded, as in the paper's figures.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from dsmc._dsmc import Controller, Gains, InvertedPendulum, Simulation, Sine, simulate
from dsmc.studies.common import add_controller_options, gains_with, write_json

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "DESCRIPTION",
    "HELP",
    "NAME",
    "PAPER_FIGURES",
    "PAPER_LABELS",
    "PAPER_REFERENCES",
    "PAPER_UNITS",
    "PAPER_X0",
    "FigureSpec",
    "PaperSettings",
    "add_arguments",
    "controller",
    "figures",
    "main",
    "run",
    "summarize",
]

NAME = "paper"
HELP = "reproduce the paper's Section 4: Figs. 2-7, the error on a log scale, and summary.json"

#: x(0) = [0.5, -1] (Section 4): angle in rad, angular velocity in rad/s.
PAPER_X0 = (0.5, -1.0)

#: The units of the paper's pendulum: angle in rad, the cart's force in N.
PAPER_UNITS = {"x1": "rad", "x2": "rad/s", "u": "N"}

#: The axis names of the paper's figures.
PAPER_LABELS = {"x1": "angle $x_1$", "x2": "angular velocity $x_2$", "u": "force $u$"}

#: The legend entries of the paper's reference, x1d = 0.5 sin(t), and its rate.
PAPER_REFERENCES = {"x1": "$x_{1d} = 0.5\\,\\sin t$", "x2": "$x_{2d} = \\dot x_{1d} = 0.5\\,\\cos t$"}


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
    #: Gains in place of the paper's (``--gains``), by name; empty: the paper's.
    gains: Mapping[str, float] = field(default_factory=dict)
    #: Other keywords of ``Controller`` (``--set``); empty: the paper's law exactly.
    controller: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Rejects settings that do not go together (the core checks the values themselves)."""
        if self.mode not in ("continuous", "sampled"):
            raise ValueError(f"mode must be continuous or sampled, not {self.mode!r}")
        if self.acceleration not in ("measured", "nominal"):
            raise ValueError(f"acceleration must be measured or nominal, not {self.acceleration!r}")
        if self.mode == "continuous" and self.plant_substeps != 1:
            raise ValueError("plant_substeps applies only to mode sampled")

    def as_dict(self) -> dict[str, Any]:
        """The settings as a JSON-ready dict (``gains`` and ``controller`` only when given)."""
        out = dataclasses.asdict(self)
        for name in ("gains", "controller"):
            if not out[name]:
                del out[name]
            else:
                out[name] = dict(out[name])
        return out


def controller(settings: PaperSettings) -> Controller:
    """The controller of the run: ``Controller.paper(T)`` with u(0) and chi^(0) as set, and any
    ``gains`` and ``controller`` keywords in place of the paper's."""
    keywords: dict[str, Any] = {"adaptation": "paper", "terminal_time": settings.terminal_time, "u0": settings.u0}
    keywords.update(settings.controller)
    fixed = keywords.get("adaptation") == "fixed" or keywords.get("chi") is not None
    if not (fixed and settings.chi_hat0 == 0.0):  # chi^(0) means nothing to a fixed chi
        keywords["chi_hat0"] = settings.chi_hat0
    return Controller(gains_with(Gains.paper(), settings.gains), **keywords)


def run(settings: PaperSettings = PaperSettings()) -> Simulation:
    """Simulates the paper's Section 4 with ``settings``: the pendulum with its disturbance, the
    paper's controller (saturation Phi = 0.05, adaptive psi = 4.5, eq. 22 unbounded),
    x(0) = [0.5, -1], x1d = 0.5 sin(t).

    Raises ``DsmcError`` for settings the core rejects (e.g. dt <= 0).
    """
    return simulate(
        controller(settings),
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

    The ``..._after_T_plus_1s`` values are taken over t >= T + 1 s, as their names say (the
    surface reaches the origin at T; the extra second lets the reaching transient settle), in rad
    for the angle; they are None when the horizon ends before T + 1 s.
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
        "max_abs_error_after_T_plus_1s": peak(e_after),
        "rms_error_after_T_plus_1s": rms(e_after),
        "max_abs_velocity_error_after_T_plus_1s": peak(e_dot_after),
        "error_window_start_s": window_start,
        "max_abs_u": peak(sim.u),
        "final_u": float(sim.u[-1]),
        "total_variation_u": float(np.sum(np.abs(np.diff(sim.u)))),
        "final_chi_hat": float(sim.chi_hat[-1]),
        "s0": float(sim.s[0]),
        "sigma0": float(sim.sigma[0]),
        "max_abs_s_after_T_plus_1s": peak(sim.s[after]),
        "max_abs_sigma_after_T_plus_1s": peak(sim.sigma[after]),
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


# --- figures ----------------------------------------------------------------------------------


@dataclass(frozen=True)
class FigureSpec:
    """One figure of the paper study: its file stem, and how it is drawn from a run."""

    #: File name without the extension (``--format`` adds it).
    stem: str
    #: The figure of the run, given the terminal time T for the dotted line at t = T.
    draw: Callable[[Simulation, float | None], Figure]


def _paper_figures() -> tuple[FigureSpec, ...]:
    from dsmc import plotting as p

    common = dict(units=PAPER_UNITS, labels=PAPER_LABELS)

    def tracking(which: str, title: str) -> Callable[[Simulation, float | None], Figure]:
        return lambda sim, T: p.tracking_figure(
            sim, which, title=title, references=[PAPER_REFERENCES[which]], terminal_time=T, **common
        )

    def signal(name: str, title: str) -> Callable[[Simulation, float | None], Figure]:
        return lambda sim, T: p.signal_figure(sim, name, title=title, terminal_time=T, **common)

    return (
        FigureSpec("fig2_angle", tracking("x1", "Fig. 2  Angular position tracking trajectory")),
        FigureSpec(
            "fig2e_error",
            lambda sim, T: p.error_figure(
                sim, title="Fig. 2 as an error: $|x_1 - x_{1d}|$ on a log scale", terminal_time=T, **common
            ),
        ),
        FigureSpec("fig3_velocity", tracking("x2", "Fig. 3  Angular velocity tracking trajectory")),
        FigureSpec("fig4_control", signal("u", "Fig. 4  Control input")),
        FigureSpec("fig5_chi_hat", signal("chi_hat", "Fig. 5  Adaptive parameter $\\hat\\chi$")),
        FigureSpec("fig6_s", signal("s", "Fig. 6  Dynamic sliding surface $s(t)$")),
        FigureSpec("fig7_sigma", signal("sigma", "Fig. 7  PID sliding manifold $\\sigma(t)$")),
    )


#: The figures' file stems, in the order ``figures`` writes them.
PAPER_FIGURES = ("fig2_angle", "fig2e_error", "fig3_velocity", "fig4_control", "fig5_chi_hat", "fig6_s", "fig7_sigma")


def figures(sim: Simulation, out_dir: str | Path, args: Any = None, *, terminal_time: float | None = None) -> list[Path]:
    """Writes Figs. 2-7 of ``sim`` and ``fig2e_error`` (Fig. 2's error, which a linear plot of
    x1 against x1d cannot show, on a log scale) into ``out_dir`` with ``dsmc.plotting.save``
    (``args.format``, ``args.dpi``), with a dotted line at ``terminal_time``; returns the paths."""
    from dsmc.plotting import save

    return [save(spec.draw(sim, terminal_time), out_dir, spec.stem, args) for spec in _paper_figures()]


# --- command line ------------------------------------------------------------------------------

_DEFAULTS = PaperSettings()

DESCRIPTION = """\
Simulates the inverted pendulum of Section 4 (eq. 29, with the disturbance d = 0.3 cos(x1)
+ 0.2 cos(pi t) + 0.1 sin(1.5 t) u) under the paper's adaptive PID dynamic sliding mode
controller exactly (Controller.paper(T): gains kp 4, ki 2, kd 1, g1 5, g2 0.6, psi 4.5,
Phi 0.05, gamma 3, kappa 15, eta 3/5, the adaptation (22) unbounded), x(0) = [0.5, -1] and
x1d = 0.5 sin(t). Writes Figs. 2-7 (fig2_angle, fig3_velocity, fig4_control, fig5_chi_hat,
fig6_s, fig7_sigma), fig2e_error (|x1 - x1d| on a log scale, which Fig. 2 cannot show) in the
--format chosen, and summary.json into --out.

The paper does not give T, the horizon, u(0), chi^(0), the integration method or its step:
the options below set them, their defaults are this program's choices, and summary.json
records the values used. --gains and --set change the controller (summary.json then records
them under settings)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The settings the paper leaves open, and --gains/--set."""
    parser.add_argument(
        "--terminal-time", "-T", type=float, default=_DEFAULTS.terminal_time, metavar="T",
        help="terminal time T of l(t), s (eq. 7; not given in the paper)",
    )
    parser.add_argument(
        "--horizon", type=float, default=_DEFAULTS.horizon, help="simulated time, s (not given in the paper)"
    )
    parser.add_argument(
        "--dt", type=float, default=_DEFAULTS.dt,
        help="fixed step, s: the RK4 step, or the sampling period in sampled mode (not given in the paper)",
    )
    parser.add_argument(
        "--mode", choices=("continuous", "sampled"), default=_DEFAULTS.mode,
        help="continuous: controller and plant integrated together by RK4 (the paper's "
        "continuous-time setting); sampled: the controller steps every dt with explicit Euler, "
        "the plant by RK4 with u held (as firmware runs it)",
    )
    parser.add_argument(
        "--acceleration", choices=("measured", "nominal"), default=_DEFAULTS.acceleration,
        help="the x2' the law uses (through s' and f'): measured (the true acceleration, "
        "disturbance included) or nominal (the model f + b u, which misses d)",
    )
    parser.add_argument(
        "--plant-substeps", type=int, default=_DEFAULTS.plant_substeps,
        help="RK4 steps of the plant per control sample (sampled mode only)",
    )
    parser.add_argument("--u0", type=float, default=_DEFAULTS.u0, help="u(0), N (not given in the paper)")
    parser.add_argument(
        "--chi-hat0", type=float, default=_DEFAULTS.chi_hat0,
        help="initial switching gain chi^(0) (not given in the paper)",
    )
    add_controller_options(
        parser, dedicated={"terminal_time": "--terminal-time", "u0": "--u0", "chi_hat0": "--chi-hat0"}
    )


def main(args: argparse.Namespace) -> list[Path]:
    """Runs the study with the parsed ``args``; writes the figures and summary.json into
    ``args.out``, prints the numbers to check, and returns the files written."""
    settings = PaperSettings(
        terminal_time=args.terminal_time,
        horizon=args.horizon,
        dt=args.dt,
        mode=args.mode,
        acceleration=args.acceleration,
        plant_substeps=args.plant_substeps,
        u0=args.u0,
        chi_hat0=args.chi_hat0,
        gains=dict(args.gains),
        controller=dict(args.settings),
    )
    sim = run(settings)
    summary = summarize(sim, settings)
    paths = figures(sim, args.out, args, terminal_time=settings.terminal_time)
    paths.append(write_json(Path(args.out) / "summary.json", summary))
    error = summary["max_abs_error_after_T_plus_1s"]
    error_text = "n/a (horizon < T + 1 s)" if error is None else f"{error:.3g} rad"
    print(
        f"max |e| for t >= T + 1 s: {error_text}, max |u|: {summary['max_abs_u']:.3g} N, "
        f"final chi^: {summary['final_chi_hat']:.3g}"
    )
    return paths
