"""``python -m dsmc design-study`` writes design.json, and every designed row meets its target:
state rows <= 2 % of the reference's amplitude and <= 3 times the TV of the true plant's
inverse-dynamics input, position rows (x1 alone, quantized) <= 5 % and <= 10 times, every row <= 5 %
of its samples at the output limit, all from t = 2 s on."""

from __future__ import annotations

import json

import pytest

from dsmc.cli import main
from dsmc.studies.design_study import TARGETS


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("design-study")
    assert main(["design-study", "--out", str(out)]) == 0
    return json.loads((out / "design.json").read_text())


def test_five_plants_each_with_designed_and_default_rows(study):
    assert set(study["plants"]) == {"motor", "maglev", "spring", "arm", "stage"}
    for plant in study["plants"].values():
        assert set(plant["rows"]) == {"design_state", "design_position", "default_state", "default_position"}
        assert plant["designs"]["position"]["estimator"]["order"] == 2


@pytest.mark.parametrize("sensors", ["state", "position"])
def test_every_designed_row_meets_its_target(study, sensors):
    error, tv, saturated = TARGETS[sensors]
    for name, plant in study["plants"].items():
        row = plant["rows"][f"design_{sensors}"]
        assert row["completed"], (name, row)
        assert row["max_abs_error_after_2s_relative"] <= error, (name, row)
        assert row["total_variation_ratio"] <= tv, (name, row)
        assert row["saturated_share"] <= saturated, (name, row)
        assert study["verdict"][f"{name}/{sensors}"]["met"]


def test_the_default_controller_is_the_comparison(study):
    # The pendulum's default gains track these plants far worse: at least ten times the design's error.
    for name, plant in study["plants"].items():
        default = plant["rows"]["default_state"]["max_abs_error_after_2s_relative"]
        designed = plant["rows"]["design_state"]["max_abs_error_after_2s_relative"]
        assert not default <= 10 * designed, name  # NaN (a run that failed) counts as worse
