"""``python -m dsmc setpoint``: a set-point step and a gain change while running, naive and bumpless.

The paper's pendulum holds x1d = 1 rad, steps to -0.5 rad at ``step_at`` and has its gains
changed at ``gains_at``. Naive: the reference just jumps (s and sigma jump with it), and the new
gains come in a new controller (u restarts from u0, a bump under load: what ``reset()`` and a new
object do). Bumpless: ``retarget()`` at the step and ``reconfigure(...)`` at the gain change, which
re-fit the terminal function there (the paper's Assumption 1 at each change), so s and sigma
restart at 0 and u goes on continuously.
"""

from __future__ import annotations

import argparse
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import dsmc
from dsmc.plotting import save
from dsmc.studies.common import bounded, write_json

NAME = "setpoint"
HELP = "a set-point step and a mid-run gain change on the paper's pendulum, naive and bumpless"
DESCRIPTION = """\
The paper's pendulum, sampled at 1 kHz with the measured acceleration, holds a set point of
--from rad, steps to --to rad at --step-at s and changes its gains at --gains-at s (to kp 20,
ki 100, T 0.5 s), once naive (the reference jumps; the new gains come in a new controller, u
restarting at 0) and once bumpless (Controller.retarget() at the step, Controller.reconfigure()
at the gain change: the terminal function is fitted again there, so s and sigma restart at 0).

Writes setpoint.json (for naive and bumpless: overshoot as a fraction of the step,
max_abs_u_jump, the largest |u(k+1) - u(k)| over the changes, N, and max_chi_hat_jump, the
largest change of chi^ within --window s of a change; and the same per change) and
setpoint.<format> (x1 and x1d, u and chi^ of both runs)."""

__all__ = ["DESCRIPTION", "HELP", "NAME", "SetpointSettings", "add_arguments", "main", "run", "summary"]


@dataclass(frozen=True)
class SetpointSettings:
    """The settings of the study; all recorded in setpoint.json."""

    #: The first set point and the one stepped to, rad.
    start: float = 1.0
    target: float = -0.5
    #: When the set point steps and when the gains change, s.
    step_at: float = 4.0
    gains_at: float = 8.0
    #: The end of the run, s.
    horizon: float = 12.0
    #: Sampling period, s.
    dt: float = 1e-3
    #: The gains and terminal time switched to.
    new_gains: dict[str, float] = field(default_factory=lambda: {"kp": 20.0, "ki": 100.0})
    new_terminal_time: float = 0.5
    #: How long after a change its u and chi^ jumps are measured, s.
    window: float = 0.5


@dataclass
class Run:
    """One run, sample by sample."""

    t: np.ndarray
    x1: np.ndarray
    reference: np.ndarray
    u: np.ndarray
    chi_hat: np.ndarray


def run(settings: SetpointSettings, *, bumpless: bool) -> Run:
    """The pendulum from rest at the first set point through both changes."""
    plant = dsmc.InvertedPendulum.paper()
    controller = dsmc.Controller()
    n = int(round(settings.horizon / settings.dt)) + 1
    t = np.arange(n) * settings.dt
    x1, reference, u, chi = (np.empty(n) for _ in range(4))
    x = np.array([settings.start, 0.0])
    step_k, gains_k = round(settings.step_at / settings.dt), round(settings.gains_at / settings.dt)
    new_gains = dsmc.Gains(**settings.new_gains)
    held = 0.0
    for k in range(n):
        set_point = settings.start if k < step_k else settings.target
        if k == step_k and bumpless:
            controller.retarget()
        if k == gains_k:
            if bumpless:
                controller.reconfigure(new_gains, terminal_time=settings.new_terminal_time)
            else:
                controller = dsmc.Controller(new_gains, terminal_time=settings.new_terminal_time)
        acceleration = plant.acceleration(t[k], x, held)
        out = controller.step(t[k], x, set_point, plant, settings.dt, acceleration)
        x1[k], reference[k], u[k], chi[k] = x[0], set_point, out.u, out.chi_hat
        held = out.u
        x = plant.step(x, out.u, t[k], settings.dt)
    return Run(t, x1, reference, u, chi)


def _event(r: Run, at: float, settings: SetpointSettings) -> dict[str, float]:
    """The u and chi^ jumps within the window after a change at `at` (including the sample before)."""
    k = int(round(at / settings.dt))
    end = k + int(round(settings.window / settings.dt))
    du = np.abs(np.diff(r.u[k - 1 : end + 1]))
    return {
        "max_abs_u_jump": float(du.max()),
        "max_chi_hat_jump": float(np.max(np.abs(r.chi_hat[k - 1 : end + 1] - r.chi_hat[k - 1]))),
    }


def summary(naive: Run, bumpless: Run, settings: SetpointSettings) -> dict[str, Any]:
    """The contents of setpoint.json."""
    out: dict[str, Any] = {"settings": asdict(settings)}
    for name, r in (("naive", naive), ("bumpless", bumpless)):
        k0, k1 = round(settings.step_at / settings.dt), round(settings.gains_at / settings.dt)
        travel = (r.x1[k0:k1] - settings.target) / (settings.start - settings.target)  # > 0 short of it, < 0 past it
        overshoot = float(max(0.0, -travel.min()))
        events = {"setpoint": _event(r, settings.step_at, settings), "gains": _event(r, settings.gains_at, settings)}
        out[name] = {
            "overshoot": overshoot,
            "max_abs_u_jump": max(e["max_abs_u_jump"] for e in events.values()),
            "max_chi_hat_jump": max(e["max_chi_hat_jump"] for e in events.values()),
            "events": events,
            "max_abs_error_after_step_settled": float(np.max(np.abs(r.x1 - r.reference)[k0 + int(2.0 / settings.dt) : k1])),
        }
    return out


def figure(naive: Run, bumpless: Run, settings: SetpointSettings) -> Any:
    """x1 and x1d, u and chi^ of both runs, the changes marked."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 7.0), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for r, label, colour in ((naive, "naive", "C3"), (bumpless, "bumpless", "C0")):
        axes[0].plot(r.t, r.x1, color=colour, linewidth=1.3, label=f"$x_1$, {label}")
        axes[1].plot(r.t, r.u, color=colour, linewidth=1.1, label=label)
        axes[2].plot(r.t, r.chi_hat, color=colour, linewidth=1.1, label=label)
    axes[0].plot(naive.t, naive.reference, color="0.3", linestyle="--", linewidth=1.0, label="$x_{1d}$")
    for ax in axes:
        for at, what in ((settings.step_at, "set-point step"), (settings.gains_at, "gain change")):
            ax.axvline(at, color="0.6", linestyle=":", linewidth=1.0)
        ax.grid(True, color="0.92")
        ax.legend(fontsize=8, loc="best")
    axes[0].set_ylabel("angle (rad)")
    axes[1].set_ylabel("force $u$ (N)")
    axes[2].set_ylabel(r"$\hat\chi$")
    axes[2].set_xlabel("time (s)")
    axes[0].set_title(
        f"set point {settings.start:g} -> {settings.target:g} rad at {settings.step_at:g} s, "
        f"gains changed at {settings.gains_at:g} s",
        fontsize=10,
    )
    return fig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The study's own options."""
    d = SetpointSettings()
    parser.add_argument("--from", dest="start", type=float, default=d.start, help="first set point, rad")
    parser.add_argument("--to", dest="target", type=float, default=d.target, help="set point stepped to, rad")
    parser.add_argument("--step-at", type=float, default=d.step_at, help="time of the set-point step, s")
    parser.add_argument("--gains-at", type=float, default=d.gains_at, help="time of the gain change, s")
    parser.add_argument(
        "--window", type=bounded(float, 0.0, None, above=True), default=d.window,
        help="how long after a change its jumps are measured, s",
    )


def check(args: argparse.Namespace) -> None:
    """The times in order: 0 < --step-at, each change's window over before the next change and
    before the end of the run (the horizon)."""
    horizon = SetpointSettings().horizon
    if not 0.0 < args.step_at:
        raise ValueError(f"--step-at must be > 0 s, not {args.step_at:g}")
    if not args.step_at + args.window <= args.gains_at:
        raise ValueError(
            f"--gains-at ({args.gains_at:g} s) must come at least --window ({args.window:g} s) after --step-at "
            f"({args.step_at:g} s)"
        )
    if not args.gains_at + args.window <= horizon:
        raise ValueError(
            f"--gains-at + --window ({args.gains_at:g} + {args.window:g} s) must be at most the run's {horizon:g} s"
        )


def main(args: argparse.Namespace) -> list[Path]:
    """Runs both variants and writes setpoint.json and the figure into args.out."""
    settings = SetpointSettings(start=args.start, target=args.target, step_at=args.step_at, gains_at=args.gains_at, window=args.window)
    naive, bumpless = run(settings, bumpless=False), run(settings, bumpless=True)
    out = Path(args.out)
    data = summary(naive, bumpless, settings)
    path = write_json(out / "setpoint.json", data)
    fig_path = save(figure(naive, bumpless, settings), out, "setpoint", args)
    for name in ("naive", "bumpless"):
        d = data[name]
        print(f"{name}: overshoot {d['overshoot']:.2%} of the step, max |du| {d['max_abs_u_jump']:.3g} N, max chi^ jump {d['max_chi_hat_jump']:.3g}")
    return [path, fig_path]
