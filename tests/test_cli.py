"""The main job: `python -m dsmc paper --out DIR` writes Figs. 2-7 and a sane summary.json."""

from __future__ import annotations

import json
import struct
import subprocess
import sys

import pytest

FIGURES = ("fig2_angle.png", "fig3_velocity.png", "fig4_control.png", "fig5_chi_hat.png", "fig6_s.png", "fig7_sigma.png")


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


def test_paper_writes_the_six_figures(paper_run):
    out, result = paper_run
    for name in FIGURES:
        width, height = png_size(out / name)
        assert (width, height) == (960, 540), name  # 6.4 x 3.6 in at 150 dpi
        assert (out / name).stat().st_size > 20_000, name  # a drawn plot, not an empty canvas
        assert str(out / name) in result.stdout


def test_paper_summary_is_sane(paper_run):
    out, _ = paper_run
    summary = json.loads((out / "summary.json").read_text())
    assert summary["settings"] == {
        "terminal_time": 1.0, "horizon": 10.0, "dt": 1e-3, "mode": "continuous", "acceleration": "measured",
        "plant_substeps": 1, "u0": 0.0, "chi_hat0": 0.0,
    }
    assert summary["error_window_start_s"] == 2.0 and summary["samples"] == 10001
    # Tracking after T + 1 s: small against the 0.5 rad amplitude (Figs. 2, 3).
    assert 0.0 < summary["rms_error_after_T"] <= summary["max_abs_error_after_T"] < 0.02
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
    assert summary["max_abs_error_after_T"] is None and summary["rms_error_after_T"] is None
    assert summary["samples"] == 1501 and summary["max_abs_u"] > 0.0
