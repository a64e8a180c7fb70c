"""``python -m dsmc actuators``: the paper's pendulum behind actuators as they are.

Each row runs the paper's pendulum at 1 kHz with the measured acceleration and dsmc's recommended
controller, behind one actuator effect: none (``ideal``), the controller's own slew limit
(``rate_limited``, ``Controller(rate_limit=)``), a first-order lag, one sample of delay, 8-bit
quantization of u (``pwm``), and a downstream limit during a window that the controller is not
told of (``external_limit_naive``) or is told of with ``Controller.step(applied=)``
(``external_limit_applied``). The first five run through ``dsmc.simulate(actuator=...)``; the two
external-limit rows are a step loop, as firmware with a limiter downstream would run them.
"""

from __future__ import annotations

import argparse
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

import dsmc
from dsmc.studies.common import write_json

NAME = "actuators"
HELP = "the paper's pendulum behind a slew limit, a lag, a delay, 8-bit PWM and a downstream limit"
DESCRIPTION = """\
The paper's pendulum, sampled at 1 kHz with the measured acceleration, dsmc's recommended
controller, behind one actuator effect per row: ideal; the controller's slew limit rate_limit
(below the ideal run's largest |u'|); a first-order lag of 20 ms; one sample of delay; 8-bit
quantization of u over [-u_max, u_max] (pwm); and a downstream limit |u| <= --limit during
[--limit-from, --limit-to] s that the controller is not told of (external_limit_naive) or is
told of through Controller.step(applied=) (external_limit_applied).

Writes actuators.json (per row: max_abs_error_after_2s, total_variation_u and max_abs_u_rate of
the u the plant got; for the external-limit rows recovery_error, max |e| in the 2 s after the
limit is lifted, and max_abs_windup, the largest |u_controller - u_applied| while it acts; for
rate_limited its rate_limit) and actuators.<format> (e and the applied u of each row)."""

__all__ = ["DESCRIPTION", "HELP", "NAME", "ActuatorSettings", "Row", "add_arguments", "main", "run", "summary"]


@dataclass(frozen=True)
class ActuatorSettings:
    """The settings of the study; all recorded in actuators.json."""

    #: Sampling period and end of the runs, s.
    dt: float = 1e-3
    horizon: float = 10.0
    #: The controller's slew limit, N/s (the ideal run reaches about 24.5 N/s at its start).
    rate_limit: float = 15.0
    #: Time constant of the lag, s; delay, samples.
    lag: float = 0.02
    delay_samples: int = 1
    #: PWM: 8 bits over [-pwm_range, pwm_range] N (the ideal run's |u| stays below 7.2 N).
    pwm_bits: int = 8
    pwm_range: float = 8.0
    #: The downstream limit, N, and when it acts, s.
    limit: float = 5.5
    limit_from: float = 3.0
    limit_to: float = 5.0


@dataclass
class Row:
    """One run, sample by sample: time, true error, the controller's u and what the plant got."""

    t: np.ndarray
    e: np.ndarray
    u: np.ndarray
    applied: np.ndarray


def _simulated(settings: ActuatorSettings, controller: dsmc.Controller, actuator: dsmc.Actuator | None) -> Row:
    sim = dsmc.simulate(
        controller, dsmc.InvertedPendulum.paper(), dsmc.Sine.paper(), [0.5, -1.0],
        horizon=settings.horizon, dt=settings.dt, mode="sampled", actuator=actuator,
    )
    e = sim.x[:, 0] - sim.reference[:, 0]
    return Row(sim.t, e, sim.u, sim.u_applied)


def _externally_limited(settings: ActuatorSettings, *, told: bool) -> Row:
    """The step loop with |u| <= limit applied during [limit_from, limit_to); `told`: applied= each step."""
    plant, reference = dsmc.InvertedPendulum.paper(), dsmc.Sine.paper()
    controller = dsmc.Controller()
    n = int(round(settings.horizon / settings.dt)) + 1
    t = np.arange(n) * settings.dt
    e, u, applied = np.empty(n), np.empty(n), np.empty(n)
    x, held = np.array([0.5, -1.0]), 0.0
    for k in range(n):
        out = controller.step(
            t[k], x, reference, plant, settings.dt, plant.acceleration(t[k], x, held), applied=held if told else None
        )
        limited = settings.limit_from <= t[k] < settings.limit_to
        held = float(np.clip(out.u, -settings.limit, settings.limit)) if limited else out.u
        e[k], u[k], applied[k] = x[0] - reference.at(t[k])[0], out.u, held
        x = plant.step(x, held, t[k], settings.dt)
    return Row(t, e, u, applied)


def run(settings: ActuatorSettings) -> dict[str, Row]:
    """Every row of the study."""
    q = 2.0 * settings.pwm_range / (2**settings.pwm_bits - 1)
    return {
        "ideal": _simulated(settings, dsmc.Controller(), None),
        "rate_limited": _simulated(settings, dsmc.Controller(rate_limit=settings.rate_limit), None),
        "lag": _simulated(settings, dsmc.Controller(), dsmc.Actuator(lag=settings.lag)),
        "delay": _simulated(settings, dsmc.Controller(), dsmc.Actuator(delay_samples=settings.delay_samples)),
        "pwm": _simulated(settings, dsmc.Controller(), dsmc.Actuator(quantization=q, limit=settings.pwm_range)),
        "external_limit_naive": _externally_limited(settings, told=False),
        "external_limit_applied": _externally_limited(settings, told=True),
    }


def summary(rows: dict[str, Row], settings: ActuatorSettings) -> dict[str, Any]:
    """The contents of actuators.json."""
    out: dict[str, Any] = {"settings": asdict(settings), "rows": {}}
    for name, r in rows.items():
        rate = np.abs(np.diff(r.applied)) / settings.dt
        row: dict[str, Any] = {
            "max_abs_error_after_2s": float(np.max(np.abs(r.e[r.t >= 2.0]))),
            "total_variation_u": float(np.sum(np.abs(np.diff(r.applied)))),
            "max_abs_u_rate": float(rate.max()),
        }
        if name == "rate_limited":
            row["rate_limit"] = settings.rate_limit
        if name.startswith("external_limit"):
            after = (r.t >= settings.limit_to) & (r.t <= settings.limit_to + 2.0)
            during = (r.t >= settings.limit_from) & (r.t < settings.limit_to)
            row["recovery_error"] = float(np.max(np.abs(r.e[after])))
            row["max_abs_windup"] = float(np.max(np.abs(r.u[during] - r.applied[during])))
        out["rows"][name] = row
    naive, told = out["rows"]["external_limit_naive"], out["rows"]["external_limit_applied"]
    out["recovery_ratio_applied_to_naive"] = told["recovery_error"] / naive["recovery_error"]
    return out


def figure(rows: dict[str, Row], settings: ActuatorSettings) -> Any:
    """The error and the applied u of every row."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 7.0), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for i, (name, r) in enumerate(rows.items()):
        axes[0].plot(r.t, r.e, color=f"C{i}", linewidth=0.9, label=name)
        axes[1].plot(r.t, r.applied, color=f"C{i}", linewidth=0.9, label=name)
    for ax in axes:
        ax.axvspan(settings.limit_from, settings.limit_to, color="0.93", zorder=0)
        ax.grid(True, color="0.92")
    axes[0].set_ylim(-0.15, 0.15)
    axes[0].set_ylabel("error $e$ (rad)")
    axes[1].set_ylabel("applied $u$ (N)")
    axes[1].set_xlabel("time (s)")
    axes[0].legend(fontsize=7, ncol=2, loc="upper right")
    axes[0].set_title(f"actuators as they are (shaded: the external limit |u| <= {settings.limit:g} N)", fontsize=10)
    return fig


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The study's own options."""
    d = ActuatorSettings()
    parser.add_argument("--rate-limit", type=float, default=d.rate_limit, help="the controller's slew limit, N/s")
    parser.add_argument("--limit", type=float, default=d.limit, help="the downstream limit on |u|, N")
    parser.add_argument("--limit-from", type=float, default=d.limit_from, help="when the downstream limit starts, s")
    parser.add_argument("--limit-to", type=float, default=d.limit_to, help="when it is lifted, s")


def main(args: argparse.Namespace) -> list[Path]:
    """Runs every row and writes actuators.json and the figure into args.out."""
    if not 2.0 <= args.limit_from < args.limit_to <= 8.0:
        raise ValueError(f"need 2 <= --limit-from < --limit-to <= 8 s, not {args.limit_from} and {args.limit_to}")
    settings = ActuatorSettings(
        rate_limit=args.rate_limit, limit=args.limit, limit_from=args.limit_from, limit_to=args.limit_to
    )
    rows = run(settings)
    data = summary(rows, settings)
    out = Path(args.out)
    path = write_json(out / "actuators.json", data)
    from dsmc.plotting import save

    fig_path = save(figure(rows, settings), out, "actuators", args)
    for name, row in data["rows"].items():
        extra = f", recovery {row['recovery_error']:.3g} rad" if "recovery_error" in row else ""
        print(
            f"{name}: max |e| after 2 s {row['max_abs_error_after_2s']:.3g} rad, TV(u) {row['total_variation_u']:.3g} N, "
            f"max |u'| {row['max_abs_u_rate']:.3g} N/s{extra}"
        )
    return [path, fig_path]
