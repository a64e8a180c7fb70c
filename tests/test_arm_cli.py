"""`python -m dsmc arm --out DIR` writes the arm's figures and a sane summary.json."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

from conftest import REPO
from dsmc.studies.arm import ARM_FIGURES
from test_cli import cli, png_size


@pytest.fixture(scope="module")
def arm_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("arm") / "figures"
    return out, cli("arm", "--out", str(out))


def test_arm_writes_its_figures(arm_run):
    out, result = arm_run
    for stem in ARM_FIGURES:
        name = f"{stem}.png"
        width, height = png_size(out / name)
        assert width == 960 and height in (540, 780), name  # 6.4 in wide at 150 dpi; one or two panels
        assert (out / name).stat().st_size > 20_000, name  # a drawn plot, not an empty canvas
        assert str(out / name) in result.stdout
    assert "max |e| for t >= T + 1 s (shoulder, elbow)" in result.stdout


def test_arm_summary_is_sane(arm_run):
    out, _ = arm_run
    summary = json.loads((out / "summary.json").read_text())
    assert summary["joints"] == ["shoulder", "elbow"]
    assert summary["settings"] == {
        "terminal_time": 1.0, "horizon": 15.0, "dt": 1e-3, "mode": "continuous", "acceleration": "measured",
        "plant_substeps": 1, "psi": 50.0, "chi_hat0": 0.0, "tau0": "zero",
    }
    assert summary["samples"] == 15001 and summary["error_window_start_s"] == 2.0
    # From T + 1 s the errors still carry the adaptation transient (chi^ catches up with Lambda at
    # about 3 and 5 s, see test_arm.py), but they are small against the 0.5 and 0.3 rad swings ...
    for rms, peak in zip(summary["rms_error_after_T_plus_1s"], summary["max_abs_error_after_T_plus_1s"]):
        assert 0.0 < rms <= peak < 0.05
    # ... and over the final third (t >= 10 s), once adapted, within the 8.3e-3 and 1.8e-2 rad
    # that test_arm.py derives for t >= 8.1 and 5.9 s.
    assert summary["final_third_start_s"] == 10.0
    shoulder, elbow = summary["max_abs_error_final_third"]
    assert 0.0 < shoulder < 8.3e-3 and 0.0 < elbow < 1.8e-2
    # The surfaces start at the origin by construction of l(t).
    assert summary["s0"] == [0.0, 0.0] and summary["sigma0"] == [0.0, 0.0]
    # Holding 1 kg, 1 m links up takes about 20 N m at the shoulder and 5 N m at the elbow.
    shoulder_tau, elbow_tau = summary["max_abs_tau"]
    assert 19.62 < shoulder_tau < 50.0 and 4.0 < elbow_tau < 20.0
    assert all(v > 0.0 for v in summary["final_chi_hat"])  # chi^' = psi |sigma| >= 0 from 0
    assert summary["tau0"] == [0.0, 0.0] and summary["fixed"]["gains"]["kp"] == 4.0
    assert summary["fixed"]["arm"]["mass"] == [1.0, 1.0]


def test_arm_options_reach_the_summary(tmp_path):
    args = ["arm", "--out", str(tmp_path), "-T", "0.5", "--horizon", "3", "--dt", "2e-3", "--mode", "sampled"]
    args += ["--acceleration", "nominal", "--plant-substeps", "2", "--psi", "30", "--chi-hat0", "1", "--tau0",
             "gravity", "--dpi", "50"]
    cli(*args)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["settings"] == {
        "terminal_time": 0.5, "horizon": 3.0, "dt": 2e-3, "mode": "sampled", "acceleration": "nominal",
        "plant_substeps": 2, "psi": 30.0, "chi_hat0": 1.0, "tau0": "gravity",
    }
    assert summary["samples"] == 1501 and summary["error_window_start_s"] == 1.5
    assert all(v > 1.0 for v in summary["final_chi_hat"])
    # tau(0) = g(q(0)): the shoulder holds both links, the elbow link 2.
    assert summary["tau0"][0] > summary["tau0"][1] > 0.0
    assert png_size(tmp_path / "arm_tracking.png")[0] == 320


def test_arm_help_and_invalid_settings(tmp_path):
    text = " ".join(cli("arm", "--help").stdout.split())  # argparse wraps lines at the terminal width
    for option in ("--terminal-time", "--horizon", "--dt", "--mode", "--acceleration", "--psi", "--tau0"):
        assert option in text
    assert "(default: 50.0)" in text and "two-link" in text
    result = cli("arm", "--out", str(tmp_path), "--dt", "0", check=False)
    assert result.returncode == 1 and "dt must be > 0" in result.stderr
    assert not (tmp_path / "summary.json").exists()
    result = cli("arm", "--out", str(tmp_path), "--psi", "0", check=False)
    assert result.returncode == 1 and "psi must be > 0" in result.stderr
    result = cli("arm", "--out", str(tmp_path), "--plant-substeps", "3", check=False)
    assert result.returncode == 1 and "plant_substeps applies only to mode sampled" in result.stderr


def test_a_short_horizon_gives_null_errors(tmp_path):
    cli("arm", "--out", str(tmp_path), "--horizon", "1.5", "--dpi", "40")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["max_abs_error_after_T_plus_1s"] is None and summary["rms_error_after_T_plus_1s"] is None
    assert summary["samples"] == 1501 and summary["max_abs_tau"][0] > 0.0


def test_docs_arm_section_runs_as_shown():
    readme = (REPO / "docs" / "studies.md").read_text()
    section = readme.split("## N channels: a two-link arm\n", 1)[1].split("\n## ", 1)[0]
    assert ".venv/bin/python -m dsmc arm --out arm" in section
    (block,) = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    result = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True, check=True, timeout=120)
    (line,) = result.stdout.splitlines()
    assert line.startswith("max |e| for t >= 10 s (rad): [")
    shoulder, elbow = (float(v) for v in line.split("[", 1)[1].rstrip("]").split())
    assert 0.0 < shoulder < 8.3e-3 and 0.0 < elbow < 1.8e-2  # the bounds of test_arm.py
