"""The main job: `python -m dsmc paper --out DIR` writes Figs. 2-7 and a sane summary.json; and
the command line around it: its name, --version, --format, --gains/--set, help that is true."""

from __future__ import annotations

import argparse
import json
import re
import struct
import subprocess
import sys
from pathlib import Path

import pytest

import dsmc
from dsmc import cli as dsmc_cli
from dsmc.studies import paper

FIGURES = (
    "fig2_angle.png", "fig2e_error.png", "fig3_velocity.png", "fig4_control.png", "fig5_chi_hat.png", "fig6_s.png",
    "fig7_sigma.png",
)

#: The keys of summary.json, as before the study moved to dsmc.studies.paper.
SUMMARY_KEYS = [
    "max_abs_error_after_T_plus_1s", "rms_error_after_T_plus_1s", "max_abs_velocity_error_after_T_plus_1s", "error_window_start_s", "max_abs_u",
    "final_u", "total_variation_u", "final_chi_hat", "s0", "sigma0", "max_abs_s_after_T_plus_1s", "max_abs_sigma_after_T_plus_1s",
    "samples", "settings", "fixed_by_the_paper", "integration",
]


def cli(*args, check=True):
    return subprocess.run([sys.executable, "-m", "dsmc", *args], capture_output=True, text=True, check=check, timeout=300)


def png_size(path):
    """(width, height) from a PNG's IHDR chunk, after checking the signature."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    return struct.unpack(">II", data[16:24])


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "figures"
    result = cli("paper", "--out", str(out))
    return out, result


def test_paper_writes_figs_2_to_7_and_the_error_figure(paper_run):
    out, result = paper_run
    for name in FIGURES:
        width, height = png_size(out / name)
        assert (width, height) == (960, 540), name  # 6.4 x 3.6 in at 150 dpi
        assert (out / name).stat().st_size > 20_000, name  # a drawn plot, not an empty canvas
        assert str(out / name) in result.stdout


def test_paper_summary_is_sane(paper_run):
    out, _ = paper_run
    summary = json.loads((out / "summary.json").read_text())
    assert list(summary) == SUMMARY_KEYS
    assert summary["settings"] == {
        "terminal_time": 1.0, "horizon": 10.0, "dt": 1e-3, "mode": "continuous", "acceleration": "measured",
        "plant_substeps": 1, "u0": 0.0, "chi_hat0": 0.0,
    }
    assert summary["error_window_start_s"] == 2.0 and summary["samples"] == 10001
    # Tracking after T + 1 s: small against the 0.5 rad amplitude (Figs. 2, 3).
    assert 0.0 < summary["rms_error_after_T_plus_1s"] <= summary["max_abs_error_after_T_plus_1s"] < 0.02
    # The surface starts at the origin by construction of l(t) (Assumption 1).
    assert summary["s0"] == 0.0 and summary["sigma0"] == 0.0
    # A force of a few newtons moves a 1 kg cart along a 0.5 rad swing (Fig. 4).
    assert 1.0 < summary["max_abs_u"] < 50.0
    assert summary["total_variation_u"] >= 2 * summary["max_abs_u"] - 1e-9  # it goes to +-max and back
    assert summary["final_chi_hat"] > 0.0  # chi^' = psi |sigma| >= 0 from chi^(0) = 0 (Fig. 5)
    assert summary["fixed_by_the_paper"]["gains"]["kp"] == 4.0


def test_paper_options_reach_the_summary(tmp_path):
    args = ["paper", "--out", str(tmp_path), "-T", "2", "--horizon", "4", "--dt", "2e-3", "--mode", "sampled"]
    args += ["--acceleration", "nominal", "--plant-substeps", "2", "--u0", "0.5", "--chi-hat0", "0.1", "--dpi", "50"]
    cli(*args)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["settings"] == {
        "terminal_time": 2.0, "horizon": 4.0, "dt": 2e-3, "mode": "sampled", "acceleration": "nominal",
        "plant_substeps": 2, "u0": 0.5, "chi_hat0": 0.1,
    }
    assert summary["samples"] == 2001 and summary["error_window_start_s"] == 3.0
    assert summary["final_chi_hat"] > 0.1
    assert png_size(tmp_path / "fig2_angle.png") == (320, 180)


def test_help_shows_the_choices_the_paper_leaves_open():
    text = cli("paper", "--help").stdout
    for option in ("--terminal-time", "--horizon", "--dt", "--mode", "--acceleration", "--u0", "--chi-hat0"):
        assert option in text
    assert "not given in the paper" in text and "continuous" in text and "nominal" in text
    assert "(default: 1.0)" in text and "(default: 0.001)" in text


def test_invalid_settings_fail_with_the_core_message(tmp_path):
    result = cli("paper", "--out", str(tmp_path), "--dt", "0", check=False)
    assert result.returncode == 1 and "dt must be > 0" in result.stderr
    assert not (tmp_path / "summary.json").exists()
    result = cli("paper", "--out", str(tmp_path), "--mode", "discrete", check=False)
    assert result.returncode == 2 and "invalid choice" in result.stderr
    result = cli("paper", "--out", str(tmp_path), "--plant-substeps", "4", check=False)
    assert result.returncode == 1 and "plant_substeps applies only to mode sampled" in result.stderr


def test_a_horizon_shorter_than_the_error_window_gives_null_errors(tmp_path):
    cli("paper", "--out", str(tmp_path), "--horizon", "1.5", "--dpi", "40")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["max_abs_error_after_T_plus_1s"] is None and summary["rms_error_after_T_plus_1s"] is None
    assert summary["samples"] == 1501 and summary["max_abs_u"] > 0.0


def test_paper_runs_the_papers_law_exactly():
    """The study's controller is Controller.paper(T) (chi^ unbounded), not Controller()'s default;
    its run is the one simulate gives that controller, and its summary reproduces the paper's."""
    settings = paper.PaperSettings()
    assert paper.controller(settings) == dsmc.Controller.paper(1.0)
    assert paper.controller(paper.PaperSettings(terminal_time=2.0)) == dsmc.Controller.paper(2.0)
    sim = paper.run(settings)
    direct = dsmc.simulate(dsmc.Controller.paper(1.0), dsmc.InvertedPendulum.paper(), dsmc.Sine.paper(), paper.PAPER_X0,
                           horizon=10.0, dt=1e-3)
    assert sim.controller == direct.controller
    summary = paper.summarize(sim, settings)
    assert summary["max_abs_error_after_T_plus_1s"] == pytest.approx(4.2e-3, rel=0.01)  # docs/studies.md: 4.2e-3 rad
    assert sim.controller.chi_hat_max is None and sim.controller.leakage == 0.0


def test_the_program_name_and_version():
    """`python -m dsmc` and the console script `dsmc` each call themselves by their own name."""
    result = cli("--help")
    assert result.stdout.startswith("usage: python -m dsmc ")
    assert cli("paper", "--help").stdout.startswith("usage: python -m dsmc paper ")
    failed = cli("paper", "--out", "/nonexistent/x", "--dt", "0", check=False)
    assert failed.returncode == 1 and failed.stderr.startswith("python -m dsmc paper: dt must be > 0")
    assert cli("--version").stdout == f"dsmc {dsmc.__version__}\n"
    script = Path(sys.executable).with_name("dsmc")
    if not script.exists():
        pytest.skip("the console script is not installed next to this Python")
    run = lambda *args: subprocess.run([str(script), *args], capture_output=True, text=True, timeout=120)  # noqa: E731
    assert run("--help").stdout.startswith("usage: dsmc ")
    assert run("arm", "--help").stdout.startswith("usage: dsmc arm ")
    assert run("--version").stdout == f"dsmc {dsmc.__version__}\n"
    bad = run("compare", "--out", "/nonexistent/x", "--dt", "-1")
    assert bad.returncode == 1 and bad.stderr.startswith("dsmc compare: dt must be > 0")


def parsers():
    """The top-level parser and each study's, by name."""
    parser = dsmc_cli.build_parser("dsmc")
    (commands,) = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    return {"": parser, **commands.choices}, commands


def test_every_option_named_in_a_help_text_exists():
    """Each --option a description or a help string mentions is an option of that command (the
    top level's may name any command's), and no option states its default twice."""
    all_parsers, commands = parsers()
    every = {o for p in all_parsers.values() for a in p._actions for o in a.option_strings}
    texts = {"": [all_parsers[""].description, *(a.help for a in commands._choices_actions)]}
    for name, parser in all_parsers.items():
        options = {o for a in parser._actions for o in a.option_strings}
        own = [parser.description or ""] + [a.help or "" for a in parser._actions]
        for text in own + (texts[""] if name == "" else []):
            for option in re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", text or ""):
                known = every if name == "" else options
                assert option in known, f"{name or 'dsmc'}: the help names {option}, which does not exist"
        formatter = parser._get_formatter()
        for action in parser._actions:
            if action.help:
                rendered = formatter._expand_help(action) if action.help is not argparse.SUPPRESS else ""
                assert rendered.count("(default") <= 1, f"{name} {action.option_strings}: {rendered}"


def test_every_study_has_the_common_options():
    all_parsers, _ = parsers()
    for name, parser in all_parsers.items():
        if not name or name == "tuner":  # the tuner is a server, not a study: it writes no files
            continue
        by_option = {o: a for a in parser._actions for o in a.option_strings}
        assert by_option["--out"].required and by_option["--format"].choices == ("png", "pdf", "svg")
        assert by_option["--format"].default == "png" and by_option["--dpi"].default == 150, name
    for name in ("paper", "arm", "compare", "robustness"):  # the studies that run the paper's controller
        options = {o for a in all_parsers[name]._actions for o in a.option_strings}
        assert {"--gains", "--set"} <= options, name


def test_format_and_dpi_reach_the_files(tmp_path):
    cli("paper", "--out", str(tmp_path / "pdf"), "--format", "pdf", "--horizon", "2.5")
    cli("paper", "--out", str(tmp_path / "svg"), "--format", "svg", "--horizon", "2.5")
    for stem in (name[: -len(".png")] for name in FIGURES):
        assert (tmp_path / "pdf" / f"{stem}.pdf").read_bytes()[:5] == b"%PDF-"
        assert b"<svg" in (tmp_path / "svg" / f"{stem}.svg").read_bytes()[:1000]
    assert not list((tmp_path / "pdf").glob("*.png"))
    result = cli("paper", "--out", str(tmp_path), "--format", "jpg", check=False)
    assert result.returncode == 2 and "invalid choice: 'jpg'" in result.stderr
    result = cli("paper", "--out", str(tmp_path), "--dpi", "0", check=False)
    assert result.returncode == 2 and "--dpi must be > 0" in result.stderr


def test_gains_and_settings_reach_the_controller(tmp_path):
    cli("paper", "--out", str(tmp_path), "--horizon", "2.5", "--dpi", "40", "--gains", "kp=20,ki=100",
        "--set", "psi=50,chi_hat_max=10,adaptation=paper")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert list(summary) == SUMMARY_KEYS
    assert summary["settings"]["gains"] == {"kp": 20.0, "ki": 100.0}
    assert summary["settings"]["controller"] == {"psi": 50.0, "chi_hat_max": 10.0, "adaptation": "paper"}
    assert summary["fixed_by_the_paper"]["gains"]["kp"] == 4.0  # what the paper fixes, for comparison
    settings = paper.PaperSettings(horizon=2.5, gains={"kp": 20.0, "ki": 100.0},
                                   controller={"psi": 50.0, "chi_hat_max": 10.0, "adaptation": "paper"})
    c = paper.controller(settings)
    assert (c.gains.kp, c.gains.ki, c.gains.kd, c.psi, c.chi_hat_max) == (20.0, 100.0, 1.0, 50.0, 10.0)
    assert summary["final_chi_hat"] == paper.run(settings).chi_hat[-1] <= 10.0
    # The recommended adaptation on the paper's study, sized for another disturbance.
    c = paper.controller(paper.PaperSettings(controller={"adaptation": "recommended", "d_max": 2.0}))
    assert c.chi_hat_max == pytest.approx(2 * dsmc.Gains.paper().lambda_bound(2.0, 1.6))
    # The arm and compare take them too.
    arm = cli("arm", "--out", str(tmp_path / "arm"), "--horizon", "1.5", "--dpi", "40", "--gains", "kd=2",
              "--set", "output_limit=40")
    assert arm.returncode == 0
    arm_summary = json.loads((tmp_path / "arm" / "summary.json").read_text())
    assert arm_summary["settings"]["gains"] == {"kd": 2.0} and arm_summary["settings"]["controller"] == {"output_limit": 40.0}


@pytest.mark.parametrize(
    "args, message",
    [
        (["--gains", "kp=20,zz=1"], "--gains: unknown name 'zz'; the names are kp, ki, kd, g1, g2, gamma, kappa, eta"),
        (["--gains", "kp=fast"], "--gains: kp must be a number, not 'fast'"),
        (["--gains", "kp"], "--gains takes name=value pairs separated by commas, not 'kp'"),
        (["--set", "psi=1,psi=2"], "--set: psi given twice"),
        (["--set", "terminal_time=2"], "--set: terminal_time has its own option, --terminal-time"),
        (["--set", "bogus=2"], "--set: unknown name 'bogus'"),
    ],
)
def test_bad_gains_and_settings_are_usage_errors(tmp_path, args, message):
    result = cli("paper", "--out", str(tmp_path), *args, check=False)
    assert result.returncode == 2 and message in result.stderr


def test_settings_the_controller_refuses_fail_with_its_message(tmp_path):
    result = cli("paper", "--out", str(tmp_path), "--set", "d_max=2", check=False)
    assert result.returncode == 1
    assert 'd_max sizes the recommended adaptation, not the paper\'s (adaptation="paper")' in result.stderr
    result = cli("paper", "--out", str(tmp_path), "--gains", "kp=0", check=False)
    assert result.returncode == 1 and "kp must be > 0" in result.stderr
    assert not (tmp_path / "summary.json").exists()


def test_the_paper_s_figures_carry_the_paper_s_labels():
    """Passed explicitly by the study: angle in rad, force in N, x1d = 0.5 sin t."""
    matplotlib = pytest.importorskip("matplotlib")  # noqa: F841
    sim = paper.run(paper.PaperSettings(horizon=2.5))
    specs = {spec.stem: spec for spec in paper._paper_figures()}
    fig2 = specs["fig2_angle"].draw(sim, 1.0)
    ax = fig2.axes[0]
    assert ax.get_ylabel() == "angle $x_1$ (rad)" and ax.get_title().startswith("Fig. 2")
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["$x_1$", "$x_{1d} = 0.5\\,\\sin t$", "$T$ = 1 s"]
    assert specs["fig4_control"].draw(sim, 1.0).axes[0].get_ylabel() == "force $u$ (N)"
    error = specs["fig2e_error"].draw(sim, 1.0).axes[0]
    assert error.get_yscale() == "log" and error.get_ylabel() == "tracking error (rad)"
