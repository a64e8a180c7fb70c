"""The MuJoCo study (``python -m dsmc mujoco``): dsmc against computed-torque PD on the shipped
MJCF two-link arm, integrated by MuJoCo, with a nominal model 25 % heavier than the arm and
without its friction.

The arm (``dsmc.mujoco.arm()``) is ``TwoLinkArm.standard()``'s links with joint damping, dry
friction and torque limits; MuJoCo integrates it (implicitfast, 0.5 ms) and the controllers
sample it every ``dt`` (1 ms), holding the torque in between. Both controllers use the same
nominal ``dsmc.mujoco.Model``: every body's mass and inertia times ``mass_scale`` (1.25), no
damping and no dry friction. The joints track the arm study's references, q1d = 0.5 sin(t) and
q2d = 0.4 + 0.3 sin(1.5 t), from q(0) = (0.2, 0.6) rad at rest.

"The same poles": every pole of both at ``pole`` (-10 rad/s). dsmc's gains are
``Gains.design(error_pole=pole, sigma_poles=(pole, pole), reaching_rate=-pole)`` (so e' = pole e on
s = 0, the PID manifold's poles and the reaching rate all at pole), with the recommended adaptation
and the torque limits as output limits; u(0) is the nominal model's gravity torque at q(0).
Computed torque puts both poles of e'' + kd e' + kp e = 0 at pole (kp = pole^2, kd = -2 pole).
Both get the acceleration they need from the model (computed torque) or MuJoCo's measured
q'' at each sample (dsmc, ``acceleration="measured"``).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from dsmc._dsmc import Controller, Gains, Sine
from dsmc.studies.common import write_json

__all__ = ["DESCRIPTION", "HELP", "NAME", "MujocoSettings", "add_arguments", "controllers", "figure", "main", "run", "summarize"]

NAME = "mujoco"
HELP = "dsmc against computed-torque PD on a MuJoCo arm, its model 1.25 times too heavy: figure and mujoco.json"

#: q(0) = (0.2, 0.6) rad at rest, as in the arm study.
MUJOCO_Q0 = (0.2, 0.6)

#: The errors are compared over t >= this, s (after the initial transient).
ERROR_WINDOW_START = 2.0


def references() -> list[Sine]:
    """The arm study's joint references: 0.5 sin(t) and 0.4 + 0.3 sin(1.5 t), rad."""
    return [Sine(0.5), Sine(0.3, omega=1.5, offset=0.4)]


@dataclass(frozen=True)
class MujocoSettings:
    """The choices of the MuJoCo study, with the defaults of ``python -m dsmc mujoco``."""

    #: Simulated time, s (> 2 s: the errors are taken after 2 s).
    horizon: float = 10.0
    #: Sampling period of both controllers, s: a whole number of MuJoCo's 0.5 ms steps.
    dt: float = 1e-3
    #: Every pole of both controllers, rad/s (< 0).
    pole: float = -10.0
    #: The nominal model's masses and inertias over the arm's.
    mass_scale: float = 1.25
    #: The q'' dsmc's law uses: MuJoCo's at each sample ("measured") or the model's ("nominal").
    acceleration: Literal["measured", "nominal"] = "measured"
    #: The arm's dry friction over the shipped arm's (0.2 and 0.1 N m): what dsmc's smooth law
    #: rejects least well, a torque that jumps where a joint reverses.
    friction_scale: float = 1.0

    def __post_init__(self) -> None:
        """Rejects values the study cannot use (MuJoCo and the core check the rest)."""
        if not (math.isfinite(self.horizon) and self.horizon > ERROR_WINDOW_START):
            raise ValueError(f"horizon must be a finite number of seconds > {ERROR_WINDOW_START}, not {self.horizon!r}")
        if not (math.isfinite(self.pole) and self.pole < 0):
            raise ValueError(f"pole must be a finite number < 0, not {self.pole!r}")
        if not (math.isfinite(self.mass_scale) and self.mass_scale > 0):
            raise ValueError(f"mass_scale must be a finite number > 0, not {self.mass_scale!r}")
        if not (math.isfinite(self.friction_scale) and self.friction_scale >= 0):
            raise ValueError(f"friction_scale must be a finite number >= 0, not {self.friction_scale!r}")
        if self.acceleration not in ("measured", "nominal"):
            raise ValueError(f"acceleration must be measured or nominal, not {self.acceleration!r}")


def controllers(settings: MujocoSettings, model: Any, limits: np.ndarray) -> dict[str, Any]:
    """The two controllers, by row name: ``dsmc`` and ``computed_torque``."""
    from dsmc.mujoco import ComputedTorque

    pole = settings.pole
    gains = Gains.design(error_pole=pole, sigma_poles=(pole, pole), reaching_rate=-pole)
    f, b = model.f_and_b(MUJOCO_Q0, (0.0, 0.0))
    hold = np.linalg.solve(b, -f)  # the nominal gravity torque at q(0)
    bound = np.min(np.abs(limits), axis=1)
    dsmc_controller = Controller(gains, channels=len(bound), u0=hold.tolist(), output_limit=bound.tolist())
    return {"dsmc": dsmc_controller, "computed_torque": ComputedTorque((pole, pole), output_limit=bound)}


def run(settings: MujocoSettings = MujocoSettings()) -> dict[str, Any]:
    """Both controllers' runs on the shipped arm, by row name (``dsmc.mujoco.Run`` each)."""
    import dsmc.mujoco as dm

    plant = dm.Plant(dm.scaled(dm.arm(), frictionloss=settings.friction_scale))
    model = dm.Model(dm.scaled(dm.arm(), mass=settings.mass_scale, damping=0.0, frictionloss=0.0))
    runs = {}
    for name, controller in controllers(settings, model, plant.limits).items():
        acceleration = settings.acceleration if name == "dsmc" else "nominal"
        runs[name] = dm.simulate(
            controller, plant, model, references(), MUJOCO_Q0,
            horizon=settings.horizon, dt=settings.dt, acceleration=acceleration,
        )
    return runs


def summarize(runs: dict[str, Any], settings: MujocoSettings) -> dict[str, Any]:
    """The rows ``dsmc`` and ``computed_torque`` (per joint: max |e| for t >= 2 s in rad, the
    total variation of u in N m, max |u| in N m), their ratios dsmc / computed torque, and the
    settings."""
    import dsmc.mujoco as dm

    rows = {
        name: {
            "max_abs_error_after_2s": r.max_abs_error(ERROR_WINDOW_START).tolist(),
            "total_variation_u": r.total_variation().tolist(),
            "max_abs_u": np.max(np.abs(r.u), axis=0).tolist(),
        }
        for name, r in runs.items()
    }
    ratio = {
        key: (np.array(rows["dsmc"][key]) / np.array(rows["computed_torque"][key])).tolist()
        for key in ("max_abs_error_after_2s", "total_variation_u")
    }
    plant = dm.Plant(dm.arm())
    return {
        "joints": list(dm.ARM_JOINTS),
        **rows,
        "dsmc_over_computed_torque": ratio,
        "samples": len(runs["dsmc"].t),
        "settings": dataclasses.asdict(settings),
        "fixed": {
            "arm": "dsmc.mujoco.arm(): TwoLinkArm.standard()'s links, joint damping 0.5 and 0.3 N m s/rad, "
            "dry friction 0.2 and 0.1 N m times friction_scale",
            "torque_limits": plant.limits.tolist(),
            "mujoco": {"integrator": "implicitfast", "timestep": plant.timestep},
            "nominal_model": "masses and inertias times mass_scale, no damping, no dry friction",
            "dsmc": "Gains.design(error_pole=pole, sigma_poles=(pole, pole), reaching_rate=-pole), "
            "recommended adaptation, output limits = torque limits, u(0) = nominal gravity torque at q(0)",
            "computed_torque": "u = B^-1 (r'' - kd e' - kp e - f), kp = pole^2, kd = -2 pole",
            "q0": list(MUJOCO_Q0),
            "reference": ["q1d = 0.5 sin(t)", "q2d = 0.4 + 0.3 sin(1.5 t)"],
            "error_window_start_s": ERROR_WINDOW_START,
        },
    }


def figure(runs: dict[str, Any], out_dir: str | Path, args: Any = None) -> Path:
    """``mujoco`` (``args.format``): |e| (log scale) and u of both controllers, per joint."""
    import matplotlib.pyplot as plt

    import dsmc.mujoco as dm
    from dsmc import plotting

    fig, axes = plt.subplots(2, 2, figsize=(11, 6.5), sharex=True, constrained_layout=True)
    labels = {"dsmc": "dsmc", "computed_torque": "computed-torque PD"}
    for j, joint in enumerate(dm.ARM_JOINTS):
        for name, r in runs.items():
            axes[0, j].semilogy(r.t, np.maximum(np.abs(r.e[:, j]), 1e-9), label=labels[name], lw=0.9)
            axes[1, j].plot(r.t, r.u[:, j], label=labels[name], lw=0.9)
        axes[0, j].axvline(ERROR_WINDOW_START, color="0.6", ls=":", lw=0.8)
        axes[0, j].set_title(f"{joint}: tracking error")
        axes[0, j].set_ylabel(f"$|q_{j + 1} - q_{{{j + 1}d}}|$, rad")
        axes[1, j].set_title(f"{joint}: torque")
        axes[1, j].set_ylabel(f"$\\tau_{j + 1}$, N m")
        axes[1, j].set_xlabel("t, s")
    axes[0, 0].legend()
    fig.suptitle("MuJoCo two-link arm, nominal model 25 % heavier and frictionless")
    path = plotting.save(fig, out_dir, "mujoco", args)
    plt.close(fig)
    return path


DESCRIPTION = """\
Drives the shipped MJCF two-link arm (dsmc.mujoco.arm(): two uniform 1 kg, 1 m links in a
vertical plane, joint damping and dry friction, torque limits 60 and 30 N m), integrated by
MuJoCo, with dsmc and with computed-torque PD sampled every --dt. Both use a nominal model whose
masses and inertias are --mass-scale times the arm's, without damping or friction, and put every
pole at --pole; --friction-scale scales the arm's dry friction. The joints track q1d = 0.5 sin(t), q2d = 0.4 + 0.3 sin(1.5 t) from q(0) = (0.2,
0.6) rad. Writes the figure mujoco and mujoco.json (rows dsmc and computed_torque: max |e| per
joint after 2 s, total variation of u) into --out. Needs the mujoco extra."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The study's settings."""
    defaults = MujocoSettings()
    parser.add_argument("--horizon", type=float, default=defaults.horizon, help="simulated time, s (> 2)")
    parser.add_argument(
        "--dt", type=float, default=defaults.dt, help="sampling period, s: a whole number of MuJoCo's 0.5 ms steps"
    )
    parser.add_argument("--pole", type=float, default=defaults.pole, help="every pole of both controllers, rad/s (< 0)")
    parser.add_argument(
        "--mass-scale", type=float, default=defaults.mass_scale, help="the nominal model's masses over the arm's"
    )
    parser.add_argument(
        "--acceleration", choices=("measured", "nominal"), default=defaults.acceleration,
        help="the q'' dsmc's law uses: MuJoCo's at each sample, or the nominal model's",
    )
    parser.add_argument(
        "--friction-scale", type=float, default=defaults.friction_scale,
        help="the arm's dry friction over the shipped arm's 0.2 and 0.1 N m",
    )


def main(args: argparse.Namespace) -> list[Path]:
    """Runs the study with the parsed ``args``; writes the figure and mujoco.json into
    ``args.out``, prints the numbers to check, and returns the files written."""
    try:
        import dsmc.mujoco  # noqa: F401
    except ImportError as error:
        raise ValueError(f'MuJoCo is needed: pip install "dsmc[mujoco]" ({error.__cause__ or error})') from error
    settings = MujocoSettings(
        horizon=args.horizon, dt=args.dt, pole=args.pole, mass_scale=args.mass_scale,
        acceleration=args.acceleration, friction_scale=args.friction_scale,
    )
    runs = run(settings)
    summary = summarize(runs, settings)
    paths = [figure(runs, args.out, args), write_json(Path(args.out) / "mujoco.json", summary)]
    for name in ("dsmc", "computed_torque"):
        row = summary[name]
        print(
            f"{name}: max |e| after 2 s " + ", ".join(f"{v:.3g}" for v in row["max_abs_error_after_2s"])
            + " rad; TV(u) " + ", ".join(f"{v:.4g}" for v in row["total_variation_u"]) + " N m"
        )
    return paths
