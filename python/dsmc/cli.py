"""The command line: ``dsmc STUDY --out DIR`` (or ``python -m dsmc STUDY --out DIR``), one
subcommand per module of ``dsmc.studies``.

Every study gets ``--out DIR`` (required), ``--format {png,pdf,svg}`` and ``--dpi N`` from here,
and its own options from its ``add_arguments``. A study's ``main`` prints its summary and returns
the files it wrote, which are then listed one per line.

The convention every study gets from here, without code of its own:

- every option is checked before any work: an option of ``type=float`` must be finite (NaN and
  infinities are refused), one typed with ``studies.common.bounded`` must lie in its range, and
  the study's optional ``check(args)`` (relations between options) runs next; a misspelt option
  gets a did-you-mean (``--terminal_time``: ``--terminal-time``);
- ``--out`` is created and checked writable (a file is created in it and removed) before the run;
- figures (``plotting.save``) and JSON (``studies.common.write_json``) are written to a temporary
  name and renamed, so Ctrl-C never leaves a truncated file; JSON is strict (NaN as null, noted);
- a failed or interrupted study leaves no empty ``--out`` behind that it created;
- exit status 0 on success; 2 for a usage error (a bad option, an unwritable ``--out``: one line
  on stderr, no traceback); 1 for settings the study or the core rejects (``ValueError``,
  ``DsmcError`` included) or a file that could not be written (``OSError``), one line; 130 after
  Ctrl-C, one line.
"""

from __future__ import annotations

import argparse
import difflib
import importlib.util
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import NoReturn

from dsmc import __version__
from dsmc.plotting import FORMATS
from dsmc.studies.common import bounded, finite_float

__all__ = ["HelpFormatter", "Parser", "build_parser", "main"]

#: The largest --dpi: 1200 dpi is print quality; 5000 took 218 s for one study's figures and
#: 1000000 ran out of memory in matplotlib.
MAX_DPI = 1200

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


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line on stderr ("PROG: error: ...") and
    exit status 2, without the usage text in front."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_common_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of every study: --out, --format, --dpi."""
    parser.add_argument(
        "--out", type=Path, required=True, metavar="DIR", default=argparse.SUPPRESS,
        help="output directory (created if missing)",
    )
    parser.add_argument("--format", choices=FORMATS, default="png", help="file format of the figures")
    parser.add_argument(
        "--dpi", type=bounded(int, 1, MAX_DPI), default=150, metavar="N",
        help=f"resolution of the figures, dots per inch, 1 to {MAX_DPI}",
    )


def check_option_types(parser: argparse.ArgumentParser) -> None:
    """Makes every option of ``type=float`` refuse NaN and infinities (a study that wants them
    says so with a type of its own)."""
    for action in parser._actions:
        if action.type is float:
            action.type = finite_float


def build_parser(prog: str = "dsmc") -> argparse.ArgumentParser:
    """The argument parser: a subcommand per study of ``dsmc.studies.available()``, each with
    the common options and its own; ``args.study`` is the study's module."""
    from dsmc.studies import available

    parser = Parser(prog=prog, description=DESCRIPTION)
    parser.add_argument("--version", action="version", version=f"dsmc {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for study in available():
        sub = commands.add_parser(study.NAME, help=study.HELP, description=study.DESCRIPTION, formatter_class=HelpFormatter)
        add_common_arguments(sub)
        study.add_arguments(sub)
        check_option_types(sub)
        sub.set_defaults(study=study)
    from dsmc import tuner  # a server, not a study: no --out, no figures

    sub = commands.add_parser("tuner", help=tuner.HELP, description=tuner.DESCRIPTION, formatter_class=HelpFormatter)
    tuner.add_arguments(sub)
    sub.set_defaults(tool=tuner)
    return parser


def unknown_option(parser: argparse.ArgumentParser, argv: Sequence[str]) -> str | None:
    """The usage error for the first option of ``argv`` (after the command) that the command's
    parser does not know, with the closest known one ("did you mean --terminal-time?"); None
    when every option is known. Looked at before parsing, so that a misspelt option is named
    even when a required one is missing too."""
    commands = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
    if commands is None:
        return None
    position = next((i for i, token in enumerate(argv) if token in commands.choices), None)
    if position is None:
        return None
    sub = commands.choices[argv[position]]
    known = [option for action in sub._actions for option in action.option_strings if option.startswith("--")]
    for token in argv[position + 1 :]:
        if token == "--":
            break
        if not token.startswith("--"):
            continue
        name = token.partition("=")[0]
        if any(option.startswith(name) for option in known):  # argparse takes unique prefixes
            continue
        guesses = difflib.get_close_matches(name.replace("_", "-"), known, n=1, cutoff=0.6)
        hint = f"; did you mean {guesses[0]}?" if guesses else f" (see {sub.prog} --help)"
        return f"{sub.prog}: error: unrecognized option {name}{hint}"
    return None


def prepare_output(out: Path) -> bool:
    """Creates ``out`` if missing and checks that a file can be written in it (by creating and
    removing one); returns whether it was created. Raises OSError saying why not."""
    created = not out.exists()
    if not created and not out.is_dir():
        raise NotADirectoryError(f"{out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=out, prefix=".dsmc-write-check-"):
        pass
    return created


def _remove_if_empty(out: Path) -> None:
    try:
        out.rmdir()  # only if empty
    except OSError:
        pass


def _reason(error: OSError) -> str:
    return error.strerror or str(error) if not isinstance(error, NotADirectoryError) else str(error)


def main(argv: Sequence[str] | None = None, *, prog: str = "dsmc") -> int:
    """Runs the command line with ``argv`` (default: ``sys.argv[1:]``) under the program name
    ``prog``; returns the exit status."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser(prog)
    problem = unknown_option(parser, argv)
    if problem is not None:
        parser.exit(2, problem + "\n")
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
    check = getattr(args.study, "check", None)
    if check is not None:
        try:
            check(args)
        except (ValueError, argparse.ArgumentTypeError) as error:
            parser.exit(2, f"{name}: error: {error}\n")
    try:
        created = prepare_output(args.out)
    except OSError as error:
        parser.exit(2, f"{name}: error: --out {args.out}: cannot write there ({_reason(error)})\n")
    try:
        paths = args.study.main(args)
    except BaseException as error:
        if created:
            _remove_if_empty(args.out)
        if isinstance(error, KeyboardInterrupt):
            print(f"{name}: interrupted", file=sys.stderr)
            return 130
        if isinstance(error, ValueError):  # DsmcError from the core, or settings that do not go together
            print(f"{name}: {error}", file=sys.stderr)
            return 1
        if isinstance(error, OSError):
            print(f"{name}: could not write {error.filename or args.out}: {_reason(error)}", file=sys.stderr)
            return 1
        raise
    for path in paths:
        print(path)
    return 0
