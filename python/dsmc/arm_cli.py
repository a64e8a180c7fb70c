"""The ``arm`` command of ``python -m dsmc``: the controller on the two-link arm (N = 2)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from dsmc._dsmc import TwoLinkArm
from dsmc.arm import ArmSettings, run, summarize

__all__ = ["ARM_HELP", "add_arm_command", "arm_command"]

DEFAULTS = ArmSettings()

ARM_HELP = """\
Simulates the planar two-link arm (two uniform 1 kg, 1 m rods in a vertical plane, g = 9.81,
with the disturbance torque tau_d = (sin(pi t), 0.5 sin(1.5 t)) N m) under the N-channel
adaptive PID dynamic sliding mode controller: one channel per joint, the paper's gains and
boundary layer Phi = 0.05 on each, the law solved with the coupled input matrix B = M(q)^-1.
The joints track q1d = 0.5 sin(t) and q2d = 0.4 + 0.3 sin(1.5 t) from q(0) = (0.2, 0.6) rad at
rest. Writes arm_tracking.png, arm_error.png, arm_torque.png, arm_sigma.png, arm_chi_hat.png
and summary.json into --out.

The adaptation rate defaults to psi = 50 (the pendulum's 4.5 adapts too slowly for the arm's
disturbance, which reaches the joints through M^-1). summary.json records every setting."""


def add_arm_command(commands: argparse._SubParsersAction, formatter_class: type[argparse.HelpFormatter]) -> None:
    """Adds the ``arm`` command and its options to the sub-commands ``commands``."""
    arm = commands.add_parser(
        "arm",
        help="the controller on a two-link robot arm (N = 2 channels): figures and summary.json",
        description=ARM_HELP,
        formatter_class=formatter_class,
    )
    arm.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="DIR",
        default=argparse.SUPPRESS,
        help="output directory (created if missing)",
    )
    arm.add_argument(
        "--terminal-time", "-T", type=float, default=DEFAULTS.terminal_time, metavar="T",
        help="terminal time T of each joint's l(t), s (eq. 7)",
    )
    arm.add_argument("--horizon", type=float, default=DEFAULTS.horizon, help="simulated time, s")
    arm.add_argument(
        "--dt", type=float, default=DEFAULTS.dt,
        help="fixed step, s: the RK4 step, or the sampling period in sampled mode",
    )
    arm.add_argument(
        "--mode", choices=("continuous", "sampled"), default=DEFAULTS.mode,
        help="continuous: controller and arm integrated together by RK4; sampled: the controller "
        "steps every dt with explicit Euler, the arm by RK4 with the torques held",
    )
    arm.add_argument(
        "--acceleration", choices=("measured", "nominal"), default=DEFAULTS.acceleration,
        help="the q'' the law uses: measured (the true joint accelerations) or nominal (the model "
        "f + B tau, which misses tau_d)",
    )
    arm.add_argument(
        "--plant-substeps", type=int, default=DEFAULTS.plant_substeps,
        help="RK4 steps of the arm per control sample (sampled mode only)",
    )
    arm.add_argument("--psi", type=float, default=DEFAULTS.psi, help="adaptation rate psi of both joints (eq. 22)")
    arm.add_argument("--chi-hat0", type=float, default=DEFAULTS.chi_hat0, help="initial switching gain chi^(0)")
    arm.add_argument(
        "--tau0", choices=("zero", "gravity"), default=DEFAULTS.tau0,
        help="initial torque: zero, or gravity (the torque that holds the arm at q(0))",
    )
    arm.add_argument("--dpi", type=int, default=150, help="resolution of the PNG files")


def arm_command(args: argparse.Namespace) -> None:
    """Runs the arm study with the parsed settings and writes the figures and summary.json."""
    import matplotlib  # noqa: F401  (fail before simulating when the plot extra is missing)

    from dsmc.arm_plotting import arm_figures

    settings = ArmSettings(
        terminal_time=args.terminal_time,
        horizon=args.horizon,
        dt=args.dt,
        mode=args.mode,
        acceleration=args.acceleration,
        plant_substeps=args.plant_substeps,
        psi=args.psi,
        chi_hat0=args.chi_hat0,
        tau0=args.tau0,
    )
    sim = run(settings)
    summary = summarize(sim, settings)
    figures = arm_figures(
        sim, args.out, arm=TwoLinkArm.standard(), terminal_time=settings.terminal_time, dpi=args.dpi
    )
    summary_path = args.out / "summary.json"
    summary_path.write_text(json.dumps(summary, indent=2) + "\n")
    for path in [*figures, summary_path]:
        print(path)
    errors = summary["max_abs_error_after_T"]
    error_text = "n/a (horizon < T + 1 s)" if errors is None else ", ".join(f"{e:.3g}" for e in errors) + " rad"
    print(
        f"max |e| for t >= T + 1 s (shoulder, elbow): {error_text}; max |tau|: "
        + ", ".join(f"{v:.3g}" for v in summary["max_abs_tau"])
        + " N m; final chi^: "
        + ", ".join(f"{v:.3g}" for v in summary["final_chi_hat"])
    )
