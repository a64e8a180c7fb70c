"""Figures of a simulation, after the paper's Figs. 2-7 (needs matplotlib: the ``plot`` extra).

matplotlib is imported only when a figure is drawn, so ``import dsmc`` works without it. The
figures are drawn on ``matplotlib.figure.Figure`` objects, without pyplot, so no display or
backend is needed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dsmc._dsmc import Simulation

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["PAPER_FIGURES", "FigureSpec", "figure", "paper_figures"]


@dataclass(frozen=True)
class FigureSpec:
    """One of the paper's figures: what is drawn and how it is labelled."""

    #: File name of the PNG.
    filename: str
    #: The paper's caption.
    title: str
    #: y-axis label, with units (s, sigma and chi^ in the units they take when g2 and kd are
    #: dimensionless, as in the paper's values).
    ylabel: str
    #: Legend label of the signal.
    label: str
    #: The signal, from a simulation.
    signal: Callable[[Simulation], np.ndarray]
    #: The reference drawn dashed beside it, where the paper shows one.
    reference: Callable[[Simulation], np.ndarray] | None = None
    #: Legend label of the reference.
    reference_label: str = ""


#: Figs. 2-7 of the paper, in order.
PAPER_FIGURES: tuple[FigureSpec, ...] = (
    FigureSpec(
        "fig2_angle.png",
        "Fig. 2  Angular position tracking trajectory",
        "angle $x_1$ (rad)",
        "$x_1$",
        lambda sim: sim.x[:, 0],
        lambda sim: sim.reference[:, 0],
        "$x_{1d} = 0.5\\,\\sin t$",
    ),
    FigureSpec(
        "fig3_velocity.png",
        "Fig. 3  Angular velocity tracking trajectory",
        "angular velocity $x_2$ (rad/s)",
        "$x_2$",
        lambda sim: sim.x[:, 1],
        lambda sim: sim.reference[:, 1],
        "$x_{2d} = \\dot x_{1d} = 0.5\\,\\cos t$",
    ),
    FigureSpec(
        "fig4_control.png",
        "Fig. 4  Control input",
        "force $u$ (N)",
        "$u$",
        lambda sim: sim.u,
    ),
    FigureSpec(
        "fig5_chi_hat.png",
        "Fig. 5  Adaptive parameter $\\hat\\chi$",
        "$\\hat\\chi$ (rad/s$^3$)",
        "$\\hat\\chi$",
        lambda sim: sim.chi_hat,
    ),
    FigureSpec(
        "fig6_s.png",
        "Fig. 6  Dynamic sliding surface $s(t)$",
        "$s$ (rad/s)",
        "$s$",
        lambda sim: sim.s,
    ),
    FigureSpec(
        "fig7_sigma.png",
        "Fig. 7  PID sliding manifold $\\sigma(t)$",
        "$\\sigma$ (rad/s$^2$)",
        "$\\sigma$",
        lambda sim: sim.sigma,
    ),
)


def figure(sim: Simulation, spec: FigureSpec, *, terminal_time: float | None = None) -> Figure:
    """Draws ``spec`` for ``sim``: the signal solid, its reference dashed, time in s; with
    ``terminal_time``, a dotted line at t = T, where the terminal function reaches zero."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(sim.t, spec.signal(sim), color="C0", linewidth=1.6, label=spec.label)
    if spec.reference is not None:
        ax.plot(
            sim.t,
            spec.reference(sim),
            color="C3",
            linestyle="--",
            linewidth=1.4,
            label=spec.reference_label,
        )
    if terminal_time is not None and sim.t[0] < terminal_time < sim.t[-1]:
        ax.axvline(terminal_time, color="0.55", linestyle=":", linewidth=1.0, label=f"$T$ = {terminal_time:g} s")
    ax.axhline(0.0, color="0.8", linewidth=0.8, zorder=0)
    ax.set_xlim(sim.t[0], sim.t[-1])
    ax.set_xlabel("time $t$ (s)")
    ax.set_ylabel(spec.ylabel)
    ax.set_title(spec.title, fontsize=11)
    ax.grid(True, color="0.92")
    ax.legend(loc="best", fontsize=9, framealpha=0.9)
    return fig


def paper_figures(
    sim: Simulation, out_dir: str | Path, *, terminal_time: float | None = None, dpi: int = 150
) -> list[Path]:
    """Writes Figs. 2-7 of ``sim`` as PNG files into ``out_dir`` (created if missing) and
    returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for spec in PAPER_FIGURES:
        path = out / spec.filename
        figure(sim, spec, terminal_time=terminal_time).savefig(path, dpi=dpi)
        paths.append(path)
    return paths
