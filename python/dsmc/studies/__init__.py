"""The studies of ``python -m dsmc``: one module each, holding its setup, its run, its summary and
its figures. ``dsmc.cli`` builds the command line from this registry.

A study module ``dsmc/studies/<name>.py`` defines:

- ``NAME: str``: the subcommand (``python -m dsmc NAME``), the module's name with any ``_`` as ``-``
  (``design_study.py`` is ``design-study``);
- ``HELP: str``: one line, for the list of commands;
- ``DESCRIPTION: str``: the text of ``python -m dsmc NAME --help``;
- ``add_arguments(parser: argparse.ArgumentParser) -> None``: adds the study's own options;
- ``main(args: argparse.Namespace) -> list[pathlib.Path]``: runs the study, writes its files into
  ``args.out``, prints a summary, and returns the files written.

The command line adds ``--out DIR`` (required, a ``pathlib.Path``; ``main`` creates it),
``--format {png,pdf,svg}`` (default png) and ``--dpi N`` (default 150) to every study itself; save
figures with ``dsmc.plotting.save(fig, args.out, stem, args)``, which creates the directory and
applies the last two. Before ``main`` it checks that matplotlib is installed; after it, it lists
the returned files, one per line, below the study's summary. ``main`` raises ``ValueError``
(``DsmcError`` included) for settings that do not go together: the command line prints it after
the program's and the study's name and exits with 1. ``add_arguments`` must not add --out,
--format or --dpi. ``dsmc.studies.common`` has the helpers the studies share: ``--gains`` and
``--set`` for a study that runs the paper's controller (``add_controller_options``,
``controller_options``), ``write_json`` and ``ProgressBar``.
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["NAMES", "available", "check", "load"]

#: The study modules, in the order of the command line's list of commands. A module not written
#: yet is skipped.
NAMES = (
    "paper", "arm", "compare", "robustness", "soak", "setpoint", "sensors", "tune", "mujoco", "design_study",
    "actuators", "sample_time",
)

#: What a study module must define: name -> what it is.
REQUIRED = {
    "NAME": "a str, the subcommand",
    "HELP": "a str, one line",
    "DESCRIPTION": "a str, the --help text",
    "add_arguments": "a function (parser) -> None",
    "main": "a function (args) -> list[Path]",
}


def check(module: ModuleType) -> ModuleType:
    """``module`` if it defines the study interface; TypeError naming what it lacks otherwise."""
    missing = []
    for name, what in REQUIRED.items():
        value = getattr(module, name, None)
        ok = isinstance(value, str) and bool(value) if name.isupper() else callable(value)
        if not ok:
            missing.append(f"{name} ({what})")
    if missing:
        raise TypeError(f"study module {module.__name__} does not define " + ", ".join(missing))
    return module


def load(name: str) -> ModuleType | None:
    """The study module ``dsmc.studies.<name>``, checked, or None when it does not exist (yet).
    An import error inside an existing module is raised, not hidden."""
    qualified = f"{__name__}.{name}"
    try:
        module = importlib.import_module(qualified)
    except ModuleNotFoundError as error:
        if error.name == qualified:
            return None
        raise
    return check(module)


def available() -> list[ModuleType]:
    """The study modules that exist, in ``NAMES`` order."""
    modules = [m for m in (load(name) for name in NAMES) if m is not None]
    names = [m.NAME for m in modules]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise TypeError(f"two study modules define the same NAME: {', '.join(duplicates)}")
    return modules
