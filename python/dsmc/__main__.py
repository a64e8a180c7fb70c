"""Command line: ``python -m dsmc paper --out DIR`` reproduces the paper's Section 4."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from dsmc.arm_cli import add_arm_command, arm_command
from dsmc.paper import PaperSettings, run, summarize
from dsmc.studies_cli import add_commands as add_study_commands

__all__ = ["main"]

DEFAULTS = PaperSettings()

PAPER_HELP = """\
Simulates the inverted pendulum of Section 4 (eq. 29, with the disturbance d = 0.3 cos(x1)
+ 0.2 cos(pi t) + 0.1 sin(1.5 t) u) under the adaptive PID dynamic sliding mode controller with
the paper's gains (kp 4, ki 2, kd 1, g1 5, g2 0.6, psi 4.5, Phi 0.05, gamma 3, kappa 15,
eta 3/5), x(0) = [0.5, -1] and x1d = 0.5 sin(t). Writes Figs. 2-7 (fig2_angle.png,
fig3_velocity.png, fig4_control.png, fig5_chi_hat.png, fig6_s.png, fig7_sigma.png) and
summary.json into --out.

The paper does not give T, the horizon, u(0), chi^(0), the integration method or its step:
the options below set them, their defaults are this program's choices, and summary.json
records the values used."""


class _HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Keeps the description's paragraphs and shows each option's default."""


def _parser() -> argparse.ArgumentParser:
    """The argument parser: one command, ``paper``, with the settings the paper leaves open."""
    parser = argparse.ArgumentParser(
        prog="python -m dsmc",
        description="Adaptive chattering-free PID sliding mode control (Mobayen 2015).",
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    paper = commands.add_parser(
        "paper",
        help="reproduce the paper's Section 4: Figs. 2-7 and summary.json",
        description=PAPER_HELP,
        formatter_class=_HelpFormatter,
    )
    paper.add_argument(
        "--out",
        type=Path,
        required=True,
        metavar="DIR",
        default=argparse.SUPPRESS,
        help="output directory (created if missing)",
    )
    paper.add_argument(
        "--terminal-time",
        "-T",
        type=float,
        default=DEFAULTS.terminal_time,
        metavar="T",
        help="terminal time T of l(t), s (eq. 7; not given in the paper)",
    )
    paper.add_argument(
        "--horizon", type=float, default=DEFAULTS.horizon, help="simulated time, s (not given in the paper)"
    )
    paper.add_argument(
        "--dt",
        type=float,
        default=DEFAULTS.dt,
        help="fixed step, s: the RK4 step, or the sampling period in sampled mode (not given in the paper)",
    )
    paper.add_argument(
        "--mode",
        choices=("continuous", "sampled"),
        default=DEFAULTS.mode,
        help="continuous: controller and plant integrated together by RK4 (the paper's "
        "continuous-time setting); sampled: the controller steps every dt with explicit Euler, "
        "the plant by RK4 with u held (as firmware runs it)",
    )
    paper.add_argument(
        "--acceleration",
        choices=("measured", "nominal"),
        default=DEFAULTS.acceleration,
        help="the x2' the law uses (through s' and f'): measured (the true acceleration, "
        "disturbance included) or nominal (the model f + b u, which misses d)",
    )
    paper.add_argument(
        "--plant-substeps",
        type=int,
        default=DEFAULTS.plant_substeps,
        help="RK4 steps of the plant per control sample (sampled mode only)",
    )
    paper.add_argument("--u0", type=float, default=DEFAULTS.u0, help="u(0), N (not given in the paper)")
    paper.add_argument(
        "--chi-hat0",
        type=float,
        default=DEFAULTS.chi_hat0,
        help="initial switching gain chi^(0) (not given in the paper)",
    )
    paper.add_argument("--dpi", type=int, default=150, help="resolution of the PNG files")
    add_arm_command(commands, _HelpFormatter)  # arm (N = 2 channels)
    add_study_commands(commands, _HelpFormatter)  # compare, robustness
    return parser


def _paper(args: argparse.Namespace) -> None:
    """Runs the paper's study with the parsed settings and writes the figures and summary.json."""
    import matplotlib  # noqa: F401  (fail before simulating when the plot extra is missing)

    from dsmc.plotting import paper_figures

    settings = PaperSettings(
        terminal_time=args.terminal_time,
        horizon=args.horizon,
        dt=args.dt,
        mode=args.mode,
        acceleration=args.acceleration,
        plant_substeps=args.plant_substeps,
        u0=args.u0,
        chi_hat0=args.chi_hat0,
    )
    sim = run(settings)
    summary = summarize(sim, settings)
    figures = paper_figures(sim, args.out, terminal_time=settings.terminal_time, dpi=args.dpi)
    summary_path = args.out / "summary.json"
    summary_path.write_text(json.dumps(summary, indent=2) + "\n")
    for path in [*figures, summary_path]:
        print(path)
    error = summary["max_abs_error_after_T"]
    error_text = "n/a (horizon < T + 1 s)" if error is None else f"{error:.3g} rad"
    print(
        f"max |e| for t >= T + 1 s: {error_text}, max |u|: {summary['max_abs_u']:.3g} N, "
        f"final chi^: {summary['final_chi_hat']:.3g}"
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line with ``argv`` (default: ``sys.argv[1:]``); returns the exit code."""
    args = _parser().parse_args(argv)
    try:
        if args.command == "paper":
            _paper(args)
        elif args.command == "arm":
            arm_command(args)
        elif args.command in ("compare", "robustness"):
            args.handler(args)
    except ValueError as error:  # DsmcError from the core, or settings that do not go together
        print(f"python -m dsmc {args.command}: {error}", file=sys.stderr)
        return 1
    except ModuleNotFoundError as error:
        if error.name != "matplotlib":
            raise
        print('matplotlib is needed for the figures: pip install ".[plot]"', file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
