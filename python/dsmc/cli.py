"""The command line: ``dsmc STUDY --out DIR`` (or ``python -m dsmc STUDY --out DIR``), one
subcommand per module of ``dsmc.studies``.

Every study gets ``--out DIR`` (required), ``--format {png,pdf,svg}`` and ``--dpi N`` from here,
and its own options from its ``add_arguments``. A study's ``main`` prints its summary and returns
the files it wrote, which are then listed one per line. Exit status: 0 on success, 1 for settings
the study or the core rejects (the message on stderr), 2 for a usage error.
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from collections.abc import Sequence
from pathlib import Path

from dsmc import __version__
from dsmc.plotting import FORMATS

__all__ = ["HelpFormatter", "build_parser", "main"]

DESCRIPTION = (
    "Adaptive chattering-free PID sliding mode control (Mobayen 2015): the paper's study and the "
    "studies beyond it. Each command writes its figures and data into --out; COMMAND --help "
    "describes it."
)


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """Keeps the description's paragraphs and shows each option's default, unless its help
    already says what the default is."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if "(default" in text or action.default is None or action.default is False:
            return text
        return super()._get_help_string(action)


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of every study: --out, --format, --dpi."""
    parser.add_argument(
        "--out", type=Path, required=True, metavar="DIR", default=argparse.SUPPRESS,
        help="output directory (created if missing)",
    )
    parser.add_argument("--format", choices=FORMATS, default="png", help="file format of the figures")
    parser.add_argument("--dpi", type=int, default=150, metavar="N", help="resolution of the figures, dots per inch")


def build_parser(prog: str = "dsmc") -> argparse.ArgumentParser:
    """The argument parser: a subcommand per study of ``dsmc.studies.available()``, each with
    the common options and its own; ``args.study`` is the study's module."""
    from dsmc.studies import available

    parser = argparse.ArgumentParser(prog=prog, description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"dsmc {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for study in available():
        sub = commands.add_parser(study.NAME, help=study.HELP, description=study.DESCRIPTION, formatter_class=HelpFormatter)
        add_common_arguments(sub)
        study.add_arguments(sub)
        sub.set_defaults(study=study)
    from dsmc import tuner  # a server, not a study: no --out, no figures

    sub = commands.add_parser("tuner", help=tuner.HELP, description=tuner.DESCRIPTION, formatter_class=HelpFormatter)
    tuner.add_arguments(sub)
    sub.set_defaults(tool=tuner)
    return parser


def main(argv: Sequence[str] | None = None, *, prog: str = "dsmc") -> int:
    """Runs the command line with ``argv`` (default: ``sys.argv[1:]``) under the program name
    ``prog``; returns the exit status."""
    parser = build_parser(prog)
    args = parser.parse_args(argv)
    name = f"{prog} {args.command}"
    if getattr(args, "tool", None) is not None:
        try:
            return int(args.tool.main(args))
        except ValueError as error:  # DsmcError: a --plant that names no plant, a bad --port
            print(f"{name}: {error}", file=sys.stderr)
            return 1
    if importlib.util.find_spec("matplotlib") is None:  # before a long run, not after it
        print(f'{name}: matplotlib is needed for the figures: pip install "dsmc[plot]"', file=sys.stderr)
        return 1
    if args.dpi <= 0:
        parser.exit(2, f"{name}: error: --dpi must be > 0, not {args.dpi}\n")
    try:
        paths = args.study.main(args)
    except ValueError as error:  # DsmcError from the core, or settings that do not go together
        print(f"{name}: {error}", file=sys.stderr)
        return 1
    for path in paths:
        print(path)
    return 0
