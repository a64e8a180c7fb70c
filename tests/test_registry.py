"""The registry of studies (dsmc.studies) and the command line built from it (dsmc.cli): every
study module one subcommand, in order, a study not written yet skipped, a broken one reported."""

from __future__ import annotations

import argparse
import sys
import types
from pathlib import Path

import pytest

from dsmc import cli, studies

WRITTEN = ("paper", "arm", "compare", "robustness")


def test_the_registry_lists_the_studies_in_order():
    assert studies.NAMES == (
        "paper", "arm", "compare", "robustness", "soak", "setpoint", "sensors", "tune", "mujoco", "design_study",
        "actuators", "sample_time",
    )
    names = [m.NAME for m in studies.available()]
    assert names[: len(WRITTEN)] == list(WRITTEN)  # the others follow once written
    assert names == [n.replace("_", "-") for n in studies.NAMES if studies.load(n) is not None]


def test_each_study_module_defines_the_interface():
    for module in studies.available():
        assert isinstance(module.NAME, str) and module.NAME
        assert isinstance(module.HELP, str) and "\n" not in module.HELP
        assert isinstance(module.DESCRIPTION, str) and len(module.DESCRIPTION) > len(module.HELP)
        assert callable(module.add_arguments) and callable(module.main)
        assert module.__name__ == f"dsmc.studies.{module.NAME.replace('-', '_')}"


def test_a_study_not_written_yet_is_skipped(monkeypatch):
    monkeypatch.setattr(studies, "NAMES", ("paper", "not_written_yet"))
    assert studies.load("not_written_yet") is None
    assert [m.NAME for m in studies.available()] == ["paper"]
    assert list(cli_commands()) == ["paper", "tuner"]  # the tuner, a server, follows the studies


def test_a_study_that_fails_to_import_is_reported_not_skipped(monkeypatch, tmp_path):
    """A missing dependency inside a study module is an error, not a study "not written yet"."""
    monkeypatch.setattr(studies, "__path__", [*studies.__path__, str(tmp_path)])
    (tmp_path / "broken_study.py").write_text("import a_module_that_does_not_exist\n")
    sys.modules.pop("dsmc.studies.broken_study", None)
    with pytest.raises(ModuleNotFoundError, match="a_module_that_does_not_exist"):
        studies.load("broken_study")
    sys.modules.pop("dsmc.studies.broken_study", None)


def test_a_module_without_the_interface_is_refused():
    module = types.ModuleType("dsmc.studies.half")
    module.NAME, module.HELP = "half", "a study missing its description"
    module.main = lambda args: []
    with pytest.raises(TypeError, match=r"does not define DESCRIPTION \(a str, the --help text\), add_arguments"):
        studies.check(module)


def test_two_studies_with_one_name_are_refused(monkeypatch):
    monkeypatch.setattr(studies, "NAMES", ("paper", "paper"))
    with pytest.raises(TypeError, match="two study modules define the same NAME: paper"):
        studies.available()


def cli_commands() -> dict[str, argparse.ArgumentParser]:
    parser = cli.build_parser()
    (commands,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return commands.choices


def test_the_cli_calls_a_study_s_main_with_its_options(monkeypatch, tmp_path, capsys):
    """A study written to the interface: its options parsed beside --out/--format/--dpi, its
    main called with them, the files it returns listed after its own summary, exit 0; a
    ValueError it raises printed with the program's and the study's name, exit 1."""
    module = types.ModuleType("dsmc.studies.toy")
    module.NAME, module.HELP, module.DESCRIPTION = "toy", "a toy study", "Writes one file; see --size."
    seen = {}

    def add_arguments(parser):
        parser.add_argument("--size", type=int, default=3, help="how big")

    def main(args):
        seen.update(vars(args))
        if args.size < 0:
            raise ValueError("size must be >= 0")
        path = Path(args.out) / "toy.txt"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("x" * args.size)
        print("toy: wrote", args.size)
        return [path]

    module.add_arguments, module.main = add_arguments, main
    monkeypatch.setitem(sys.modules, "dsmc.studies.toy", module)
    monkeypatch.setattr(studies, "NAMES", ("toy",))
    assert cli.main(["toy", "--out", str(tmp_path), "--size", "5", "--format", "svg"], prog="dsmc") == 0
    assert (seen["size"], seen["format"], seen["dpi"], seen["out"]) == (5, "svg", 150, tmp_path)
    assert capsys.readouterr().out == f"toy: wrote 5\n{tmp_path / 'toy.txt'}\n"
    assert cli.main(["toy", "--out", str(tmp_path), "--size", "-1"], prog="python -m dsmc") == 1
    assert capsys.readouterr().err == "python -m dsmc toy: size must be >= 0\n"
    with pytest.raises(SystemExit) as exit_:
        cli.main(["toy"], prog="dsmc")  # --out is required
    assert exit_.value.code == 2 and "the following arguments are required: --out" in capsys.readouterr().err
