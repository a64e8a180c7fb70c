"""The robustness study built on dsmc.sweep, and the commands `python -m dsmc compare` and
`python -m dsmc robustness` (kept short: few runs, short horizons)."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO
from dsmc.studies import robustness
from dsmc.studies.compare import CONTROLLERS, SCENARIOS


def test_robustness_draws_are_seeded_and_within_their_ranges():
    settings = robustness.RobustnessSettings(runs=50, seed=4)
    a, b = robustness.sample(settings), robustness.sample(settings)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])
    other = robustness.sample(robustness.RobustnessSettings(runs=50, seed=5))
    assert not np.array_equal(a["cart_mass"], other["cart_mass"])
    assert np.all((0.7 <= a["cart_mass"]) & (a["cart_mass"] <= 1.3))
    assert np.all((0.07 <= a["pole_mass"]) & (a["pole_mass"] <= 0.13))
    assert np.all((0.35 <= a["half_length"]) & (a["half_length"] <= 0.65))
    assert np.all((0.0 <= a["disturbance_scale"]) & (a["disturbance_scale"] <= 3.0))
    plant = robustness.plants(a)[0]
    assert plant.cart_mass == a["cart_mass"][0]
    assert plant.disturbance.time_amp == pytest.approx(0.2 * a["disturbance_scale"][0], rel=1e-15)


def test_robustness_is_reproducible_and_its_summary_counts_the_tolerance():
    settings = robustness.RobustnessSettings(runs=6, seed=2, horizon=3.0, tolerance=0.02)
    first, again = robustness.run(settings), robustness.run(settings, threads=1)
    assert robustness.to_json(first) == robustness.to_json(again)
    summary = robustness.summary(first)
    for i, key in enumerate(first.controllers):
        worst = first.sweep.max_after[i]
        assert summary[key]["within_tolerance"] == np.mean(first.sweep.completed[i] & (worst <= 0.02))
        assert summary[key]["percentiles"]["max_after"]["p50"] == np.median(worst)
    with pytest.raises(ValueError, match="spread"):
        robustness.RobustnessSettings(spread=1.5)


def test_progress_bar_lines_off_a_terminal(tmp_path):
    path = tmp_path / "log"
    with path.open("w") as stream:
        bar = robustness.ProgressBar("runs", stream)
        for done in range(0, 101):
            bar(done, 100)
    lines = path.read_text().splitlines()
    assert lines[0] == "runs: 0/100 runs" and lines[-1] == "runs: 100/100 runs" and len(lines) == 11


def cli(*args, check=True):
    return subprocess.run([sys.executable, "-m", "dsmc", *args], capture_output=True, text=True, check=check,
                          timeout=300)


def test_compare_writes_its_tables_and_figures(tmp_path):
    result = cli("compare", "--out", str(tmp_path), "--horizon", "3", "--drift-horizon", "6", "--dpi", "40")
    names = [f"control_{s.key}.png" for s in SCENARIOS] + ["error.png", "chi_hat.png", "drift.png"]
    for name in names:
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert str(tmp_path / name) in result.stdout
    table = json.loads((tmp_path / "comparison.json").read_text())
    keys = [c.key for c in CONTROLLERS]
    assert list(table["metrics"]) == [s.key for s in SCENARIOS]
    for row in table["metrics"].values():
        assert list(row) == keys
    assert table["settings"]["horizon"] == 3.0 and table["scenarios"]["noise"]["noise"]["seed"] == 0
    sampled = table["metrics"]["sampled"]
    assert sampled["smc_sign"]["total_variation_u"] > 100 * sampled["smc_boundary_layer"]["total_variation_u"]
    assert table["controllers"]["smc_boundary_layer"]["phi"] == 0.05
    assert set(table["drift"]["variants"]) == {"paper", "dead_zone", "leakage", "bound", "recommended"}
    assert table["drift"]["variants"]["bound"]["chi_hat_at"]["6"] <= 3.0
    # The library's default adaptation is bounded at 2 Lambda_max = 19.68 (the paper's grows without end).
    assert table["drift"]["variants"]["recommended"]["chi_hat_at"]["6"] <= 19.68
    assert table["controllers"]["paper"]["chi_hat_max"] is None and table["controllers"]["paper"]["leakage"] == 0.0
    markdown = (tmp_path / "comparison.md").read_text()
    assert markdown.count("| --- |") == 3 and markdown.count("| SMC, sgn |") == 3
    # Another seed changes only the noisy runs.
    other = tmp_path / "seed1"
    cli("compare", "--out", str(other), "--horizon", "3", "--drift-horizon", "6", "--dpi", "40", "--seed", "1")
    second = json.loads((other / "comparison.json").read_text())
    assert second["metrics"]["sampled"] == table["metrics"]["sampled"]
    assert second["metrics"]["noise"] != table["metrics"]["noise"]


def test_robustness_writes_its_figure_and_json_reproducibly(tmp_path):
    args = ["robustness", "--runs", "4", "--horizon", "3", "--dpi", "40", "--seed", "9"]
    result = cli(*args, "--out", str(tmp_path / "a"))
    cli(*args, "--out", str(tmp_path / "b"), "--threads", "1")
    assert (tmp_path / "a" / "robustness.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads((tmp_path / "a" / "robustness.json").read_text())
    assert data == json.loads((tmp_path / "b" / "robustness.json").read_text())
    assert data["settings"]["runs"] == 4 and len(data["parameters"]["cart_mass"]) == 4
    assert set(data["summary"]) == {c.key for c in CONTROLLERS}
    assert len(data["runs"]["paper"]["max_after"]) == 4
    assert "robustness: 20/20 runs" in result.stderr and "share of runs" in result.stdout


def test_study_commands_reject_bad_settings(tmp_path):
    result = cli("robustness", "--out", str(tmp_path), "--runs", "0", check=False)
    assert result.returncode == 2 and "--runs: must be an integer in [1, 1000000], not 0" in result.stderr
    result = cli("robustness", "--out", str(tmp_path), "--runs", "2", "--mode", "continuous", "--noise", check=False)
    assert result.returncode == 1 and "noise needs mode sampled" in result.stderr
    result = cli("compare", "--out", str(tmp_path), "--dt", "-1", check=False)
    assert result.returncode == 1 and "dt must be > 0" in result.stderr
    assert not (tmp_path / "comparison.json").exists()


def test_docs_section_runs_and_shows_its_figure():
    readme = (REPO / "docs" / "studies.md").read_text()
    section = readme.split("## Baselines, chattering, robustness\n", 1)[1].split("\n## ", 1)[0]
    assert "python -m dsmc compare --out" in section and "python -m dsmc robustness --out" in section
    figure = section.split("](", 1)[1].split(")", 1)[0]
    assert (REPO / "docs" / figure).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (block,) = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    lines = subprocess.run([sys.executable, "-c", block], capture_output=True, text=True, check=True,
                           timeout=120).stdout.splitlines()
    assert [line.split()[0] for line in lines[:4]] == ["Controller", "Smc", "SuperTwisting", "Pid"]
    tv = {line.split()[0]: float(line.rsplit("TV(u)", 1)[1].split()[0]) for line in lines[:4]}
    # Under noise the paper's integrated u varies least, sgn switching most.
    assert tv["Controller"] < tv["Pid"] < tv["SuperTwisting"] < tv["Smc"]
    worst = json.loads(lines[4].split(":", 1)[1])
    assert len(worst) == 2 and len(worst[0]) == 3 and max(worst[1]) < 0.01
