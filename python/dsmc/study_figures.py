"""Figures of the studies beyond the paper: ``python -m dsmc compare`` and ``robustness`` (needs
matplotlib: the ``plot`` extra, imported only when a figure is drawn, without pyplot)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dsmc._dsmc import Simulation
from dsmc.compare import CONTROLLERS, DRIFT_VARIANTS, SCENARIOS, Comparison, CompareSettings, tracking_error

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from dsmc.robustness import Robustness

__all__ = ["chi_hat_figure", "control_figure", "drift_figure", "error_figure", "robustness_figure"]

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
    fig = _new(9.0, 1.7 * len(runs) + 0.6)
    axes = fig.subplots(len(runs), 2, sharex="col", squeeze=False)
    for row, (key, sim) in zip(axes, runs.items()):
        whole, zoom = row
        whole.plot(sim.t, sim.u, color=COLOURS[key], linewidth=0.8)
        inside = (sim.t >= window[0]) & (sim.t <= window[1])
        zoom.plot(sim.t[inside], sim.u[inside], color=COLOURS[key], linewidth=0.9, drawstyle="steps-post")
        whole.axvspan(*window, color="0.85", zorder=0)
        whole.set_ylabel("$u$ (N)")
        whole.set_title(LABELS[key], fontsize=9, loc="left")
        zoom.set_title(f"{LABELS[key]}, t in [{window[0]:g}, {window[1]:g}] s", fontsize=9, loc="left")
        for ax in row:
            ax.grid(True, color="0.92")
    axes[-1][0].set_xlabel("time $t$ (s)")
    axes[-1][1].set_xlabel("time $t$ (s)")
    axes[0][0].set_xlim(runs[next(iter(runs))].t[0], runs[next(iter(runs))].t[-1])
    fig.suptitle(f"Control input u, {title}", fontsize=11)
    return fig


def error_figure(comparison: Comparison) -> Figure:
    """|x1 - x1d| over time, log scale, every controller, one panel per scenario."""
    fig = _new(12.0, 3.8)
    axes = fig.subplots(1, len(SCENARIOS), sharey=True)
    for ax, scenario in zip(axes, SCENARIOS):
        for key, sim in comparison.runs[scenario.key].items():
            ax.semilogy(sim.t, np.maximum(np.abs(tracking_error(sim)), 1e-8), color=COLOURS[key],
                        linewidth=0.8, label=LABELS[key])
        ax.set_title(scenario.title, fontsize=9)
        ax.set_xlabel("time $t$ (s)")
        ax.grid(True, color="0.92")
    axes[0].set_ylabel("$|x_1 - x_{1d}|$ (rad)")
    axes[0].set_ylim(1e-8, 1.0)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8)
    fig.suptitle("Tracking error", fontsize=11)
    return fig


def chi_hat_figure(comparison: Comparison) -> Figure:
    """The paper's chi^ in each scenario (the baselines' gains are fixed)."""
    fig = _new(6.4, 3.6)
    ax = fig.add_subplot()
    # (a) and (c) nearly coincide: (a) drawn wide and pale, (c) dashed over it.
    styles = ({"linewidth": 3.5, "alpha": 0.45}, {"linewidth": 1.4}, {"linewidth": 1.4, "linestyle": "--"})
    for k, (scenario, style) in enumerate(zip(SCENARIOS, styles)):
        sim = comparison.runs[scenario.key]["paper"]
        ax.plot(sim.t, sim.chi_hat, color=f"C{k}", label=scenario.title, **style)
    ax.set_xlabel("time $t$ (s)")
    ax.set_ylabel("$\\hat\\chi$ (rad/s$^3$)")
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
    fig = _new(8.0, 8.0)
    top, middle, bottom = fig.subplots(3, 1, sharex=True)
    for k, variant in enumerate(DRIFT_VARIANTS):
        sim = runs[variant.key]
        top.plot(sim.t, sim.chi_hat, color=f"C{k}", linewidth=1.4, label=variant.label)
        centres, du = _windows(sim, np.abs(np.diff(sim.u, append=sim.u[-1])), 1.0)
        middle.semilogy(centres, du.sum(axis=1), color=f"C{k}", linewidth=1.0)
        centres, e = _windows(sim, tracking_error(sim), 1.0)
        bottom.semilogy(centres, np.sqrt(np.mean(e**2, axis=1)), color=f"C{k}", linewidth=1.0)
    top.set_ylabel("$\\hat\\chi$ (rad/s$^3$)")
    top.set_title(
        f"Drift of $\\hat\\chi$: sampled at {1 / settings.dt:g} Hz, noise {settings.noise_x1:g} rad on $x_1$, "
        f"{settings.noise_x2:g} rad/s on $x_2$, {settings.noise_acceleration:g} rad/s$^2$ on $\\dot x_2$",
        fontsize=9,
    )
    top.legend(loc="upper left", fontsize=8)
    middle.set_ylabel("total variation of $u$\nover 1 s (N)")
    bottom.set_ylabel("RMS of $x_1 - x_{1d}$\nover 1 s (rad)")
    bottom.set_xlabel("time $t$ (s)")
    for ax in (top, middle, bottom):
        ax.grid(True, color="0.92")
    bottom.set_xlim(0.0, runs[DRIFT_VARIANTS[0].key].t[-1])
    return fig


def robustness_figure(study: Robustness) -> Figure:
    """The distributions of four metrics over the Monte Carlo runs, a box per controller (log
    scale; whiskers at the 5th and 95th percentiles), and the share of runs within the tracking
    tolerance as the tolerance varies, the chosen one marked."""
    fig = _new(12.0, 6.6)
    grid = fig.subplots(2, 3)
    panels = (
        ("max_after", "max $|x_1 - x_{1d}|$, $t \\geq$ after (rad)"),
        ("rms_after", "RMS $x_1 - x_{1d}$, $t \\geq$ after (rad)"),
        ("max_abs_u", "max $|u|$ (N)"),
        ("total_variation_u", "total variation of $u$ (N)"),
        ("high_frequency_energy_u", f"$\\int u_{{hp}}^2$ above {study.settings.cutoff_hz:g} Hz (N$^2$ s)"),
    )
    keys = [c.key for c in CONTROLLERS if c.key in study.controllers]
    for ax, (name, title) in zip(grid.flat, panels):
        data = []
        for key in keys:
            values = getattr(study.sweep, name)[study.controllers.index(key)]
            data.append(np.maximum(values[np.isfinite(values)], 1e-9))
        parts = ax.boxplot(data, whis=(5, 95), showfliers=False, patch_artist=True, widths=0.6)
        for patch, key in zip(parts["boxes"], keys):
            patch.set_facecolor(COLOURS[key])
            patch.set_alpha(0.55)
        ax.set_yscale("log")
        ax.set_xticks(range(1, len(keys) + 1), [SHORT[k] for k in keys], fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.grid(True, axis="y", color="0.92")
    share = grid.flat[5]
    tolerances = np.logspace(-5, 0, 200)
    for key in keys:
        i = study.controllers.index(key)
        worst = np.where(study.sweep.completed[i], study.sweep.max_after[i], np.inf)
        share.semilogx(tolerances, [np.mean(worst <= tol) for tol in tolerances], color=COLOURS[key],
                       linewidth=1.4, label=LABELS[key])
    share.axvline(study.settings.tolerance, color="0.4", linestyle=":", linewidth=1.0)
    share.set_title("share of runs with max $|e| \\leq$ tolerance", fontsize=9)
    share.set_xlabel("tolerance (rad); dotted: the chosen one")
    share.set_ylim(0.0, 1.02)
    share.grid(True, color="0.92")
    share.legend(loc="upper left", fontsize=7)
    s = study.settings
    fig.suptitle(
        f"Robustness: {s.runs} pendulums, masses and length x U({1 - s.spread:g}, {1 + s.spread:g}), "
        f"disturbance x U({s.disturbance_scale[0]:g}, {s.disturbance_scale[1]:g}); "
        f"the controllers' model is the paper's pendulum (seed {s.seed})",
        fontsize=10,
    )
    return fig
