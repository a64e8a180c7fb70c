"""Figures of a run, any ``Simulation`` (one channel, or N: ``sim.channels``), and
``save``, which writes a figure in the format and resolution the command line asks for.

Needs matplotlib (the ``plot`` extra), imported only when a figure is drawn, so ``import dsmc``
and ``import dsmc.plotting`` work without it. Figures are ``matplotlib.figure.Figure`` objects,
drawn without pyplot: no display or backend is needed.

The labels come from the run, not from the paper: the reference's formula from
``sim.settings["reference"]`` (a ``Sine`` becomes ``x1d = 0.5 sin(2 t)``), the units from the
plant named in ``sim.settings["plant"]`` (rad, rad/s and N for the pendulum; rad and N m for the
arm; none for a plant written in Python), the boundary layer and the terminal time from
``sim.controller``. Every figure takes ``units=`` and ``labels=`` to say otherwise, e.g.
``units={"x1": "m", "u": "A"}, labels={"u": "current $i$"}``: the units of the other signals
follow from those of x1 (e, s and sigma as the paper's dimensionless g2 and kd make them).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, Union

import numpy as np

from dsmc._dsmc import Simulation
from dsmc._files import write_atomically

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "FORMATS",
    "axis_label",
    "channel_count",
    "chi_hat_figure",
    "error_figure",
    "reference_labels",
    "run_figures",
    "save",
    "sigma_figure",
    "signal",
    "signal_figure",
    "tracking_figure",
    "units_of",
]

#: Any recorded run.
AnySimulation = Simulation

#: The file formats ``save`` writes (the command line's ``--format``).
FORMATS = ("png", "pdf", "svg")

#: What a terminal-time argument may be: "run" (from the run's controller), None (no line) or t.
TerminalTime = Union[float, None, Literal["run"]]

#: The signals the figures draw and their symbols (legend entries, and axis names by default).
SYMBOLS: dict[str, str] = {
    "x1": "$x_1$",
    "x2": "$x_2$",
    "u": "$u$",
    "u_dot": "$\\dot u$",
    "e": "$e$",
    "e_dot": "$\\dot e$",
    "error": "$x_1 - x_{1d}$",
    "acceleration": "$\\dot x_2$",
    "s": "$s$",
    "s_dot": "$\\dot s$",
    "sigma": "$\\sigma$",
    "chi_hat": "$\\hat\\chi$",
    "chi_hat_dot": "$\\dot{\\hat\\chi}$",
}

#: The power of 1/s each signal carries relative to x1 (None: in the units of u).
_ORDER: dict[str, int | None] = {
    "x1": 0, "e": 0, "error": 0, "x2": 1, "e_dot": 1, "s": 1, "acceleration": 2, "s_dot": 2, "sigma": 2,
    "chi_hat": 3, "chi_hat_dot": 4, "u": None, "u_dot": None,
}

#: Units of the built-in plants, by the class name that starts the plant's repr.
_PLANT_UNITS: dict[str, dict[str, str]] = {
    "InvertedPendulum": {"x1": "rad", "x2": "rad/s", "u": "N"},
    "DecoupledPendulums": {"x1": "rad", "x2": "rad/s", "u": "N"},
    "TwoLinkArm": {"x1": "rad", "x2": "rad/s", "u": "N m"},
}

_SIGNAL = dict(color="C0", linewidth=1.5)
_REFERENCE = dict(color="C3", linestyle="--", linewidth=1.3)


# --- saving ---------------------------------------------------------------------------------


def save(
    fig: Figure,
    path: str | Path,
    stem: str | None = None,
    args: Any = None,
    *,
    format: str | None = None,  # noqa: A002  (the command line's name)
    dpi: int | None = None,
) -> Path:
    """Writes ``fig`` and returns the path written; the directory is created if missing, and the
    file is written whole under a temporary name, then renamed (Ctrl-C leaves no truncated figure).

    As matplotlib's ``savefig``, ``save(fig, "out/control.pdf")`` writes that file, in the
    format its suffix names (png when it has none, which is then added). With a ``stem``,
    ``path`` is a directory: ``save(fig, out_dir, stem, args)`` writes ``out_dir/stem.FORMAT``, as
    the studies do. The format is ``format`` if given, else the path's suffix, else
    ``args.format`` (the command line's ``--format``), else png; the resolution ``dpi``, else
    ``args.dpi``, else 150 dpi. Raises ValueError for a format other than png, pdf or svg, and
    for a ``format=`` that contradicts the path's suffix."""
    target = Path(path)
    suffix = target.suffix[1:].lower() if stem is None else ""
    if format is not None and suffix and format != suffix:
        raise ValueError(f"format={format!r} contradicts the path's suffix .{suffix} ({target})")
    fmt = format or suffix or getattr(args, "format", None) or "png"
    resolution = dpi if dpi is not None else getattr(args, "dpi", None) or 150
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, not {fmt!r}")
    if stem is not None:
        target = target / f"{stem}.{fmt}"
    elif not suffix:
        target = target.with_name(f"{target.name}.{fmt}")
    return write_atomically(target, lambda p: fig.savefig(p, format=fmt, dpi=resolution))


# --- what a run holds -----------------------------------------------------------------------


def channel_count(sim: AnySimulation) -> int:
    """N: 1 for the scalar controller's run, else ``sim.channels``."""
    return 1 if sim.channels is None else int(sim.channels)


def signal(sim: AnySimulation, name: str) -> np.ndarray:
    """Signal ``name`` of ``sim`` as an array of shape (samples, N): a field of the simulation
    (``u``, ``e``, ``sigma``, ...), or ``x1``, ``x2``, ``x1d``, ``x2d`` (the reference and its
    rate) or ``error``, the true tracking error x1 - x1d (``e`` is what the controller measured,
    through any noise). Raises ValueError for a signal the run did not record."""
    if sim.channels is not None:
        parts = {"x1": lambda: sim.x1, "x2": lambda: sim.x2}
        ref = lambda k: None if sim.reference is None else sim.reference[:, :, k]  # noqa: E731
    else:
        parts = {
            "x1": lambda: None if sim.x is None else sim.x[:, 0],
            "x2": lambda: None if sim.x is None else sim.x[:, 1],
        }
        ref = lambda k: None if sim.reference is None else sim.reference[:, k]  # noqa: E731
    parts["x1d"] = lambda: ref(0)
    parts["x2d"] = lambda: ref(1)

    def error() -> np.ndarray | None:
        x1, x1d = parts["x1"](), parts["x1d"]()
        return None if x1 is None or x1d is None else x1 - x1d

    parts["error"] = error
    values = parts[name]() if name in parts else getattr(sim, name, None)
    if values is None:
        raise ValueError(f"the run did not record {name!r} (simulate(..., record=...))")
    values = np.asarray(values)
    return values.reshape(len(values), -1)


def units_of(sim: AnySimulation) -> dict[str, str]:
    """The units of x1, x2 and u of the run's plant, from ``sim.settings["plant"]``: the built-in
    pendulums' and arm's; {} for a plant written in Python (its units are unknown)."""
    plant = str(getattr(sim, "settings", {}).get("plant", ""))
    return dict(_PLANT_UNITS.get(plant.split("(", 1)[0], {}))


def _unit(name: str, units: Mapping[str, str]) -> str | None:
    """The unit of signal ``name`` given those of x1, x2 and u (or ``units[name]`` itself)."""
    if name in units:
        return units[name] or None
    order = _ORDER.get(name)
    if order is None:
        base = units.get("u")
        return None if not base else (f"{base}/s" if name == "u_dot" else base)
    if order == 1 and units.get("x2"):
        return units["x2"]
    base = units.get("x1")
    if not base:
        return None
    return base if order == 0 else f"{base}/s" if order == 1 else f"{base}/s$^{order}$"


def axis_label(
    name: str,
    *,
    units: Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
    channel: int | None = None,
    channels: Sequence[str] | None = None,
) -> str:
    """The axis label of signal ``name``: ``labels[name]`` (default its symbol) with its unit
    in parentheses when known, preceded by the channel's name on a panel of one channel. A
    ``{i}`` in a label becomes the channel's number (1-based)."""
    text = (labels or {}).get(name, SYMBOLS.get(name, name))
    if channel is not None:
        text = text.replace("{i}", str(channel + 1))
        if channels is not None:
            text = f"{channels[channel]} {text}"
    unit = _unit(name, units or {})
    return f"{text} ({unit})" if unit else text


def _number(value: float) -> str:
    return f"{value:g}"


def _sine_text(fields: dict[str, float], derivative: bool) -> str:
    """``offset + amplitude sin(omega t + phase)`` (or its derivative) in LaTeX."""
    a, w, p, c = (fields.get(k, d) for k, d in (("amplitude", 0.0), ("omega", 1.0), ("phase", 0.0), ("offset", 0.0)))
    argument = ("t" if w == 1.0 else f"{_number(w)}\\,t") + ("" if p == 0.0 else f" {'+' if p > 0 else '-'} {_number(abs(p))}")
    if derivative:
        return "0" if a * w == 0.0 else f"{_number(a * w)}\\,\\cos({argument})"
    wave = "" if a == 0.0 else f"{_number(a)}\\,\\sin({argument})"
    if c == 0.0:
        return wave or "0"
    return _number(c) if not wave else f"{_number(c)} + {wave}"


def _split_top(text: str) -> list[str]:
    """The items of a list repr "[a, b(c, d), ...]", split at the top-level commas."""
    items, depth, start = [], 0, 0
    for k, char in enumerate(text):
        if char in "([{<":
            depth += 1
        elif char in ")]}>":
            depth -= 1
        elif char == "," and depth == 0:
            items.append(text[start:k].strip())
            start = k + 1
    items.append(text[start:].strip())
    return [item for item in items if item]


def _reference_label(text: str, which: str) -> str:
    """The legend entry of one channel's reference, from its repr."""
    symbol = "x_{1d}" if which == "x1" else "x_{2d}"
    match = re.fullmatch(r"Sine\((.*)\)", text.strip())
    if match:
        fields = {k: float(v) for k, v in re.findall(r"(\w+)=([-+0-9.eE]+|inf|nan)", match.group(1))}
        return f"${symbol} = {_sine_text(fields, which == 'x2')}$"
    try:
        value = float(text)
    except ValueError:
        return f"${symbol}$" if which == "x1" else "$x_{2d} = \\dot x_{1d}$"
    return f"${symbol} = {_number(value) if which == 'x1' else '0'}$"


def reference_labels(sim: AnySimulation, which: str = "x1") -> list[str]:
    """The legend entry of each channel's reference (``which``: "x1" for x1d, "x2" for x1d'),
    from ``sim.settings["reference"]``: a Sine's formula, a set point's value, or the symbol
    alone for a reference given as a Python function."""
    n = channel_count(sim)
    text = str(getattr(sim, "settings", {}).get("reference", "")).strip()
    items = _split_top(text[1:-1]) if text.startswith("[") and text.endswith("]") else [text]
    if len(items) != n:
        items = items[:1] * n
    return [_reference_label(item, which) for item in items]


def _terminal_line(sim: AnySimulation, terminal_time: TerminalTime) -> float | None:
    """Where the terminal function reaches zero: ``terminal_time`` itself, or with "run" t0 + T
    of the run's controller when the run started it afresh (None for the baselines)."""
    if terminal_time != "run":
        return terminal_time  # type: ignore[return-value]
    settings = getattr(sim, "settings", {})
    T = getattr(sim.controller, "terminal_time", None)
    if T is None or "elapsed=None" not in str(settings.get("controller", "")):
        return None
    return float(settings.get("t0", 0.0)) + float(np.max(T))


def _new(width: float, height: float) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def _panels(sim: AnySimulation, title: str | None) -> tuple[Figure, list[Axes]]:
    """One panel per channel, sharing the time axis: 6.4 x 3.6 in for one, taller for more."""
    n = channel_count(sim)
    fig = _new(6.4, 3.6 if n == 1 else 1.6 + 1.8 * n)
    axes = list(np.atleast_1d(fig.subplots(n, 1, sharex=True)))
    if title:
        if n == 1:
            axes[0].set_title(title, fontsize=11)
        else:
            fig.suptitle(title, fontsize=11)
    return fig, axes


def _finish(sim: AnySimulation, axes: list[Axes], terminal: float | None) -> None:
    """Grid, time limits and label, the dotted line at t = T, and one legend (above the top
    panel for a figure of panels, which share their labels)."""
    for ax in axes:
        if terminal is not None and sim.t[0] < terminal < sim.t[-1]:
            ax.axvline(terminal, color="0.55", linestyle=":", linewidth=1.0, label=f"$T$ = {terminal - sim.t[0]:g} s")
        ax.set_xlim(sim.t[0], sim.t[-1])
        ax.grid(True, color="0.92")
    if len(axes) == 1:
        axes[0].legend(loc="best", fontsize=9, framealpha=0.9)
    else:
        handles, labels = axes[0].get_legend_handles_labels()
        axes[0].legend(
            handles, labels, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=max(1, len(labels)), fontsize=8,
            frameon=False,
        )
    axes[-1].set_xlabel("time $t$ (s)")


def _options(sim: AnySimulation, units: Mapping[str, str] | None, channels: Sequence[str] | None) -> tuple[dict[str, str], Sequence[str] | None]:
    n = channel_count(sim)
    if channels is not None and len(channels) != n:
        raise ValueError(f"channels names {len(channels)} channels, the run has {n}")
    if channels is None and n > 1:
        channels = [f"channel {i + 1}" for i in range(n)]
    return (units_of(sim) if units is None else dict(units)), channels


# --- figures --------------------------------------------------------------------------------


def tracking_figure(
    sim: AnySimulation,
    which: Literal["x1", "x2"] = "x1",
    *,
    title: str | None = None,
    units: Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
    symbols: Mapping[str, str] | None = None,
    channels: Sequence[str] | None = None,
    references: Sequence[str] | None = None,
    terminal_time: TerminalTime = "run",
) -> Figure:
    """x1 (or x2) of each channel, solid, with its reference dashed: one panel per channel.
    ``references`` (one legend entry per channel) replaces the formulas read from the run
    (``reference_labels``); ``symbols`` the legend entry of the signal (default: its symbol)."""
    units_, channels = _options(sim, units, channels)
    refs = reference_labels(sim, which) if references is None else list(references)
    if len(refs) != channel_count(sim):
        raise ValueError(f"references has {len(refs)} entries, the run {channel_count(sim)} channels")
    values, reference = signal(sim, which), signal(sim, which + "d")
    fig, axes = _panels(sim, title)
    legend = (symbols or {}).get(which, SYMBOLS[which])
    for j, ax in enumerate(axes):
        ax.plot(sim.t, values[:, j], **_SIGNAL, label=legend.replace("{i}", str(j + 1)) if len(axes) == 1 else legend)
        ax.plot(sim.t, reference[:, j], **_REFERENCE, label=refs[j] if len(axes) == 1 else "reference")
        ax.axhline(0.0, color="0.8", linewidth=0.8, zorder=0)
        ax.set_ylabel(axis_label(which, units=units_, labels=labels, channel=j if len(axes) > 1 else None, channels=channels))
        if len(axes) > 1:
            ax.text(0.99, 0.03, refs[j], transform=ax.transAxes, ha="right", va="bottom", fontsize=8, color="C3")
    _finish(sim, axes, _terminal_line(sim, terminal_time))
    return fig


def signal_figure(
    sim: AnySimulation,
    name: str,
    *,
    title: str | None = None,
    units: Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
    symbols: Mapping[str, str] | None = None,
    channels: Sequence[str] | None = None,
    overlay: bool = False,
    extra: Mapping[str, np.ndarray] | None = None,
    terminal_time: TerminalTime = "run",
) -> Figure:
    """Signal ``name`` (see ``signal``) over time: one panel per channel, or with ``overlay``
    every channel on one axes (a colour each). ``extra``: more curves in the same units, drawn
    dashed in grey, legend entry -> array of shape (samples, N) (e.g. the gravity torque)."""
    units_, channels = _options(sim, units, channels)
    values = signal(sim, name)
    extras = {label: np.asarray(v, dtype=float).reshape(len(sim.t), -1) for label, v in (extra or {}).items()}
    legend = (symbols or {}).get(name, SYMBOLS.get(name, name))
    if overlay or values.shape[1] == 1:
        fig = _new(6.4, 3.6)
        ax = fig.add_subplot()
        if title:
            ax.set_title(title, fontsize=11)
        for j in range(values.shape[1]):
            label = legend.replace("{i}", str(j + 1)) if channels is None else f"{channels[j]} {legend.replace('{i}', str(j + 1))}"
            ax.plot(sim.t, values[:, j], color=f"C{j}", linewidth=1.5, label=label)
            for k, (text, curve) in enumerate(extras.items()):
                ax.plot(sim.t, curve[:, j], color="0.45", linestyle=("--", ":", "-.")[k % 3], linewidth=1.1,
                        label=text if j == 0 else None)
        ax.axhline(0.0, color="0.8", linewidth=0.8, zorder=0)
        ax.set_ylabel(axis_label(name, units=units_, labels=labels).replace("{i}", "i"))
        axes = [ax]
    else:
        fig, axes = _panels(sim, title)
        for j, ax in enumerate(axes):
            ax.plot(sim.t, values[:, j], **_SIGNAL, label=legend, zorder=3)
            for k, (text, curve) in enumerate(extras.items()):
                ax.plot(sim.t, curve[:, j], color="0.45", linestyle=("--", ":", "-.")[k % 3], linewidth=1.1, label=text)
            ax.axhline(0.0, color="0.8", linewidth=0.8, zorder=0)
            ax.set_ylabel(axis_label(name, units=units_, labels=labels, channel=j, channels=channels))
    _finish(sim, axes, _terminal_line(sim, terminal_time))
    return fig


def error_figure(
    sim: AnySimulation,
    *,
    measured: bool = False,
    title: str | None = "Tracking error",
    units: Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
    channels: Sequence[str] | None = None,
    floor: float | None = None,
    terminal_time: TerminalTime = "run",
) -> Figure:
    """|x1 - x1d| of every channel on a log scale, on one axes: what a linear plot of x1 against
    x1d cannot show once the error is a thousandth of the swing. ``measured``: |e| as the
    controller measured it instead (the same without noise). ``floor``: the lower limit of the
    axis (default: a decade below the 1st percentile of the positive errors after the first
    tenth of the run, so that the dips where the error crosses zero do not squash the plot)."""
    units_, channels = _options(sim, units, channels)
    name = "e" if measured else "error"
    values = np.abs(signal(sim, name))
    fig = _new(6.4, 3.6)
    ax = fig.add_subplot()
    for j in range(values.shape[1]):
        text = (labels or {}).get(name, SYMBOLS[name]).replace("{i}", str(j + 1))
        label = f"$|{text[1:-1]}|$" if len(text) > 1 and text[0] == text[-1] == "$" else f"|{text}|"
        if channels is not None:
            label = f"{channels[j]} {label}"
        ax.semilogy(sim.t, np.where(values[:, j] > 0.0, values[:, j], np.nan), color=f"C{j}", linewidth=1.3, label=label)
    unit = _unit(name, units_)
    ax.set_ylabel("tracking error" + (f" ({unit})" if unit else ""))
    if floor is None:
        tail = values[len(values) // 10 :]
        positive = tail[tail > 0.0]
        floor = 10.0 ** np.floor(np.log10(np.percentile(positive, 1.0))) / 10.0 if positive.size else None
    if floor is not None:
        ax.set_ylim(bottom=floor)
    if title:
        ax.set_title(title, fontsize=11)
    _finish(sim, [ax], _terminal_line(sim, terminal_time))
    return fig


def _symlog(ax: Axes, values: np.ndarray, phi: float) -> None:
    """A symmetric log scale, linear for |y| <= phi, ticked at 0, +-phi and the decades beyond."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, NullLocator

    ax.set_yscale("symlog", linthresh=phi, linscale=1.5)
    finite = values[np.isfinite(values)]
    top = max(float(np.max(np.abs(finite))) if finite.size else 0.0, 2.0 * phi)
    # Decades at least 4 phi out, so that their labels stay clear of phi's.
    decades = [10.0**k for k in range(int(np.ceil(np.log10(4.0 * phi))), int(np.ceil(np.log10(top))) + 1)]
    ticks = [0.0, phi, -phi, *decades, *(-d for d in decades)]
    ax.yaxis.set_major_locator(FixedLocator(sorted(ticks)))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))
    ax.set_ylim(-1.3 * top, 1.3 * top)


def _phis(sim: AnySimulation) -> list[float | None]:
    """Each channel's boundary layer Phi, from the run's controller (None: sign switching)."""
    controller = sim.controller
    if sim.channels is not None:
        return list(controller.phi)
    return [getattr(controller, "phi", None)]


def sigma_figure(
    sim: AnySimulation,
    *,
    title: str | None = None,
    units: Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
    channels: Sequence[str] | None = None,
    log: bool = True,
    terminal_time: TerminalTime = "run",
) -> Figure:
    """The PID sliding manifold sigma (eq. 11) of each channel, a panel each; with ``log`` and a
    boundary layer Phi (from the run's controller) on a symmetric log scale, linear within
    |sigma| <= Phi (shaded)."""
    units_, channels = _options(sim, units, channels)
    values = signal(sim, "sigma")
    fig, axes = _panels(sim, title)
    for j, (ax, phi) in enumerate(zip(axes, _phis(sim))):
        ax.plot(sim.t, values[:, j], **_SIGNAL, label=SYMBOLS["sigma"])
        if phi is not None:
            ax.axhspan(-phi, phi, color="C2", alpha=0.15, linewidth=0, label=f"boundary layer $|\\sigma| \\leq \\Phi$ = {phi:g}")
            if log:
                _symlog(ax, values[:, j], phi)
        ax.axhline(0.0, color="0.8", linewidth=0.8, zorder=0)
        ax.set_ylabel(axis_label("sigma", units=units_, labels=labels, channel=j if len(axes) > 1 else None, channels=channels))
    _finish(sim, axes, _terminal_line(sim, terminal_time))
    return fig


def chi_hat_figure(
    sim: AnySimulation,
    *,
    title: str | None = "Switching gain $\\hat\\chi$",
    units: Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
    channels: Sequence[str] | None = None,
    terminal_time: TerminalTime = "run",
) -> Figure:
    """The switching gain chi^ (eq. 22) of every channel on one axes."""
    return signal_figure(
        sim, "chi_hat", title=title, units=units, labels=labels, channels=channels, overlay=True,
        terminal_time=terminal_time,
    )


def run_figures(
    sim: AnySimulation,
    out_dir: str | Path,
    args: Any = None,
    *,
    prefix: str = "",
    units: Mapping[str, str] | None = None,
    labels: Mapping[str, str] | None = None,
    channels: Sequence[str] | None = None,
) -> list[Path]:
    """The figures of any run, saved with ``save``: ``{prefix}tracking``, ``{prefix}error``,
    ``{prefix}control``, ``{prefix}sigma`` and ``{prefix}chi_hat``; returns their paths."""
    common = dict(units=units, labels=labels, channels=channels)
    figures = (
        ("tracking", tracking_figure(sim, **common)),
        ("error", error_figure(sim, **common)),
        ("control", signal_figure(sim, "u", **common)),
        ("sigma", sigma_figure(sim, **common)),
        ("chi_hat", chi_hat_figure(sim, **common)),
    )
    return [save(fig, out_dir, prefix + stem, args) for stem, fig in figures]
