"""Figures of an N-channel run on the two-link arm (needs matplotlib: the ``plot`` extra).

One panel per joint, time in s. matplotlib is imported only when a figure is drawn, and figures
are drawn on ``matplotlib.figure.Figure`` objects without pyplot, as in ``dsmc.plotting``.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from dsmc._dsmc import MultiSimulation, TwoLinkArm

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "ARM_FIGURES",
    "arm_figures",
    "chi_hat_figure",
    "error_figure",
    "sigma_figure",
    "torque_figure",
    "tracking_figure",
]

#: The joints' names and symbols, in channel order.
JOINTS = (("shoulder", "1"), ("elbow", "2"))

#: File names, in the order ``arm_figures`` writes them.
ARM_FIGURES = ("arm_tracking.png", "arm_error.png", "arm_torque.png", "arm_sigma.png", "arm_chi_hat.png")

SIGNAL = dict(color="C0", linewidth=1.5)
REFERENCE = dict(color="C3", linestyle="--", linewidth=1.3)


def _panels(title: str, *, height: float = 5.2) -> tuple[Figure, list[Axes]]:
    """A figure with one panel per joint, sharing the time axis."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, height), layout="constrained")
    axes = list(fig.subplots(2, 1, sharex=True))
    fig.suptitle(title, fontsize=11)
    return fig, axes


def _finish(sim: MultiSimulation, axes: list[Axes], terminal_time: float | None) -> None:
    """Grid, time limits and label, the line t = T where the terminal functions end, and one
    legend: above the top panel for a figure of panels (the panels share their labels)."""
    for ax in axes:
        if terminal_time is not None and sim.t[0] < terminal_time < sim.t[-1]:
            ax.axvline(terminal_time, color="0.55", linestyle=":", linewidth=1.0, label=f"$T$ = {terminal_time:g} s")
        ax.set_xlim(sim.t[0], sim.t[-1])
        ax.grid(True, color="0.92")
    if len(axes) == 1:
        axes[0].legend(loc="best", fontsize=8, framealpha=0.9)
    else:
        handles, labels = axes[0].get_legend_handles_labels()
        axes[0].legend(
            handles, labels, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=len(labels), fontsize=8, frameon=False
        )
    axes[-1].set_xlabel("time $t$ (s)")


def tracking_figure(sim: MultiSimulation, *, terminal_time: float | None = None) -> Figure:
    """Each joint's angle q_i (solid) with its reference q_id (dashed), rad."""
    fig, axes = _panels("Joint tracking: two-link arm")
    for j, (ax, (name, i)) in enumerate(zip(axes, JOINTS)):
        ax.plot(sim.t, sim.x1[:, j], **SIGNAL, label="joint angle $q_i$")
        ax.plot(sim.t, sim.reference[:, j, 0], **REFERENCE, label="reference $q_{id}$")
        ax.axhline(0.0, color="0.8", linewidth=0.8, zorder=0)
        ax.set_ylabel(f"{name} $q_{i}$ (rad)")
    _finish(sim, axes, terminal_time)
    return fig


def error_figure(sim: MultiSimulation, *, terminal_time: float | None = None) -> Figure:
    """|e_i| = |q_i - q_id| of each joint on a log scale, rad."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    for j, (name, i) in enumerate(JOINTS):
        error = np.abs(sim.e[:, j])
        ax.semilogy(sim.t, np.where(error > 0.0, error, np.nan), color=f"C{j}", linewidth=1.3, label=f"{name} $|e_{i}|$")
    ax.set_ylabel("tracking error $|q_i - q_{id}|$ (rad)")
    ax.set_title("Tracking error", fontsize=11)
    ax.set_ylim(bottom=1e-5)
    _finish(sim, [ax], terminal_time)
    return fig


def torque_figure(sim: MultiSimulation, arm: TwoLinkArm | None = None, *, terminal_time: float | None = None) -> Figure:
    """Each joint's torque tau_i, N m; with ``arm``, dashed, the gravity torque g_i(q) along the run."""
    fig, axes = _panels("Joint torques")
    gravity = None if arm is None else np.array([arm.gravity_torque(q) for q in sim.x1])
    for j, (ax, (name, i)) in enumerate(zip(axes, JOINTS)):
        ax.plot(sim.t, sim.u[:, j], **SIGNAL, label="torque $\\tau_i$", zorder=3)
        if gravity is not None:
            ax.plot(sim.t, gravity[:, j], color="0.45", linestyle="--", linewidth=1.1, label="gravity torque $g_i(q)$")
        ax.axhline(0.0, color="0.8", linewidth=0.8, zorder=0)
        ax.set_ylabel(f"{name} $\\tau_{i}$ (N m)")
    _finish(sim, axes, terminal_time)
    return fig


def _symlog(ax: Axes, values: np.ndarray, phi: float) -> None:
    """A symmetric log scale, linear for |y| <= phi, ticked at 0, +-phi and the decades beyond."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    ax.set_yscale("symlog", linthresh=phi, linscale=1.5)
    top = max(float(np.max(np.abs(values))), 2.0 * phi)
    # Decades at least 4 phi out, so that their labels stay clear of phi's.
    decades = [10.0**k for k in range(int(np.ceil(np.log10(4.0 * phi))), int(np.ceil(np.log10(top))) + 1)]
    ticks = [0.0, phi, -phi, *decades, *(-d for d in decades)]
    ax.yaxis.set_major_locator(FixedLocator(sorted(ticks)))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
    ax.set_ylim(-1.3 * top, 1.3 * top)


def sigma_figure(sim: MultiSimulation, *, phi: float = 0.05, terminal_time: float | None = None) -> Figure:
    """Each joint's PID sliding manifold sigma_i (eq. 11) on a symmetric log scale, linear within
    the boundary layer |sigma_i| <= phi (shaded)."""
    fig, axes = _panels("PID sliding manifolds $\\sigma_i(t)$ (linear within $\\pm\\Phi$, logarithmic beyond)")
    for j, (ax, (name, i)) in enumerate(zip(axes, JOINTS)):
        ax.plot(sim.t, sim.sigma[:, j], **SIGNAL, label="$\\sigma_i$")
        ax.axhspan(-phi, phi, color="C2", alpha=0.15, linewidth=0, label=f"boundary layer $|\\sigma_i| \\leq \\Phi$ = {phi:g}")
        _symlog(ax, sim.sigma[:, j], phi)
        ax.axhline(0.0, color="0.8", linewidth=0.8, zorder=0)
        ax.set_ylabel(f"{name} $\\sigma_{i}$ (rad/s$^2$)")
    _finish(sim, axes, terminal_time)
    return fig


def chi_hat_figure(sim: MultiSimulation, *, terminal_time: float | None = None) -> Figure:
    """Each joint's adaptive switching gain chi^_i (eq. 22)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 3.6), layout="constrained")
    ax = fig.add_subplot()
    for j, (name, i) in enumerate(JOINTS):
        ax.plot(sim.t, sim.chi_hat[:, j], color=f"C{j}", linewidth=1.5, label=f"{name} $\\hat\\chi_{i}$")
    ax.set_ylabel("$\\hat\\chi_i$ (rad/s$^3$)")
    ax.set_title("Adaptive switching gains $\\hat\\chi_i$", fontsize=11)
    _finish(sim, [ax], terminal_time)
    return fig


def arm_figures(
    sim: MultiSimulation,
    out_dir: str | Path,
    *,
    arm: TwoLinkArm | None = None,
    phi: float = 0.05,
    terminal_time: float | None = None,
    dpi: int = 150,
) -> list[Path]:
    """Writes the arm figures (``ARM_FIGURES``) of ``sim`` as PNG files into ``out_dir`` (created
    if missing) and returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    figures = (
        tracking_figure(sim, terminal_time=terminal_time),
        error_figure(sim, terminal_time=terminal_time),
        torque_figure(sim, arm, terminal_time=terminal_time),
        sigma_figure(sim, phi=phi, terminal_time=terminal_time),
        chi_hat_figure(sim, terminal_time=terminal_time),
    )
    paths = []
    for name, fig in zip(ARM_FIGURES, figures):
        path = out / name
        fig.savefig(path, dpi=dpi)
        paths.append(path)
    return paths
