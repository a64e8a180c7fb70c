"""dsmc.tune: CMA-ES over Monte Carlo plant sets. Reproducible with a seed, a default cost that
chattering cannot win, better than a bad start, every controller kind, the study's command line,
and bad arguments named."""

from __future__ import annotations

import io
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import dsmc
from dsmc.studies.robustness import RobustnessSettings, plants, sample
from dsmc.studies.tune import TuneSettings, _conditions
from dsmc.sweep import METRICS
from dsmc.tuning import FAILED, KINDS, Evaluation, Parameter, RobustCost, TuneProgress, pareto_front, space

X0 = (0.5, -1.0)
PLANTS = plants(sample(RobustnessSettings(runs=4, seed=0)))
NOISE = dsmc.MeasurementNoise(x1=1e-3, x2=1e-2, acceleration=0.1, seed=0)
#: A small problem: four pendulums of the robustness study, compare (b)'s noise, 4 s at 1 kHz.
SETTINGS = dict(horizon=4.0, dt=1e-3, model=dsmc.InvertedPendulum.paper(), mode="sampled", noise=NOISE, after=2.0)


def small_tune(kind="smc", **keywords):
    return dsmc.tune(kind, PLANTS, dsmc.Sine.paper(), X0, **{**SETTINGS, "budget": 15, **keywords})


def runs_of(controllers, reference=dsmc.Sine.paper(), x0=X0, **overrides):
    """Each controller's runs on PLANTS, as tune hands them to a cost."""
    result = dsmc.sweep(controllers, PLANTS, reference, x0, **{**SETTINGS, **overrides})
    return [{**{m: getattr(result, m)[i] for m in METRICS}, "completed": result.completed[i]}
            for i in range(len(controllers))]


def history(result):
    return [(e.values, e.cost, e.error, e.total_variation_u) for e in result.history]


def test_the_same_seed_gives_the_same_result_and_another_seed_another():
    first = small_tune(seed=3)
    np.random.seed(12345)  # CMA-ES must not depend on NumPy's global generator
    np.random.rand(7)
    again = small_tune(seed=3, threads=1)
    assert history(first) == history(again)
    assert first.best == again.best and first.evaluations == 15
    other = small_tune(seed=4)
    assert history(other)[0] == history(first)[0]  # the same start
    assert history(other)[1:] != history(first)[1:]


def test_a_search_that_converges_stops_before_its_budget_and_says_why():
    """A flat cost gives CMA-ES nothing to follow: it ends on its own criteria (the range of the
    costs below tolfun) after the first generation."""
    result = small_tune(budget=500, horizon=2.5, cost=lambda runs: 1.0)
    assert result.evaluations == 1 + result.popsize and result.stopped.startswith("CMA-ES converged: ")
    assert "tolfun" in result.stopped and result.stopped in result.report()
    assert small_tune(budget=8).stopped == "budget"


def test_stop_ends_the_search_at_a_generation_with_what_it_evaluated():
    calls = []

    def stop():
        calls.append(len(calls))
        return len(calls) >= 2  # asked before generations 2 and 3: stop before the third

    result = small_tune(budget=200, popsize=6, stop=stop)
    assert result.stopped == "stopped by the caller" and calls == [0, 1]
    assert result.evaluations == 1 + 6 + 6 and [e.generation for e in result.history][-1] == 2
    same = small_tune(budget=13, popsize=6)  # stopping changes nothing of what was evaluated
    assert [e.cost for e in same.history] == [e.cost for e in result.history] and same.stopped == "budget"
    with pytest.raises(dsmc.DsmcTypeError, match="stop must be None or a callable"):
        small_tune(stop=True)


def test_an_executor_gives_the_same_result_as_the_local_run():
    with ThreadPoolExecutor(2) as pool:
        distributed = small_tune(seed=1, budget=8, executor=pool, chunks=2)
    assert history(distributed) == history(small_tune(seed=1, budget=8))


def test_every_reference_and_initial_state_is_a_set_of_runs():
    """Two references x two initial states x four plants: 16 runs per candidate, in the order of
    the sweeps, each sweep's metrics as they are."""
    references, states = [dsmc.Sine.paper(), dsmc.Sine(0.2, omega=2.0)], [[0.5, -1.0], [0.0, 0.0]]
    seen = []
    result = dsmc.tune("pid", PLANTS, references, states, **{**SETTINGS, "horizon": 3.0}, budget=2,
                       cost=lambda runs: seen.append(runs) or float(np.mean(runs["max_after"])))
    assert result.runs_per_candidate == 16 and len(seen) == 2
    start = seen[0]
    parts = [runs_of([dsmc.Pid()], horizon=3.0, reference=r, x0=x)[0] for r in references for x in states]
    for name in ("max_after", "total_variation_u", "completed"):
        assert np.array_equal(start[name], np.concatenate([p[name] for p in parts]))


def test_the_robust_cost_is_its_formula():
    """J by hand on made-up runs: the 90 % quantile of 10 errors is the 9th smallest (no
    interpolation), TV the median over the completed runs, a stopped run an infinite error."""
    runs = {"max_after": np.arange(1.0, 11.0) * 1e-3, "total_variation_u": np.arange(10.0, 110.0, 10.0),
            "completed": np.ones(10, bool)}
    cost = RobustCost(error_scale=2e-3, tv_scale=50.0)
    assert cost(runs) == pytest.approx(9e-3 / 2e-3 + 0.5 * 55.0 / 50.0)
    assert RobustCost(tolerance=0.02, tv_scale=50.0)(runs) == pytest.approx(1.0 + 0.5 * 55.0 / 50.0)
    runs["completed"][:2] = False  # 2 of 10 stopped: the 90 % quantile is infinite
    assert RobustCost(error_scale=1.0, tv_scale=1.0)(runs) == pytest.approx(FAILED + 0.2)
    start = {**runs, "completed": np.ones(10, bool)}
    calibrated = RobustCost().calibrate([start])
    assert (calibrated.error_scale, calibrated.tv_scale) == (runs["max_after"][8], 55.0)
    assert calibrated(start) == pytest.approx(1.5)
    # No error at all cannot pay for more than (1 + w) / w = 3 times the start's TV.
    perfect = {**start, "max_after": np.zeros(10), "total_variation_u": 3.01 * start["total_variation_u"]}
    assert calibrated(perfect) > calibrated(start)


def test_the_default_cost_cannot_be_won_by_chattering():
    """A sign-switching SMC with a large gain tracks better than a boundary-layer one under the
    noise (so a cost on the error alone picks it), but chatters: the default cost does not."""
    smooth, chattering = runs_of([dsmc.Smc(switching="saturation", phi=0.5, k=2.0), dsmc.Smc(switching="sign", k=20.0)])
    error_only = RobustCost(chattering_weight=0.0).calibrate([smooth, chattering])
    assert error_only(chattering) < error_only(smooth)
    assert np.median(chattering["total_variation_u"]) > 20 * np.median(smooth["total_variation_u"])
    default = RobustCost().calibrate([smooth, chattering])
    assert default(smooth) < default(chattering)


def test_tune_improves_on_a_deliberately_bad_start():
    """An SMC with a shallow surface, a tiny gain and a wide boundary layer nearly lets the
    pendulums fall; 30 candidates find one with a far smaller error quantile. (The scales are
    given: the start's, the default, would make its near-zero effort the yardstick.)"""
    bad = space("smc").with_start(c=0.6, k=0.02, phi=20.0)
    result = small_tune(bad, budget=30, seed=0, cost=RobustCost(error_scale=0.01, tv_scale=100.0))
    assert result.start.values == {"c": 0.6, "k": 0.02, "phi": 20.0}
    assert result.cost < 0.5 * result.start.cost
    assert result.best_evaluation.error < 0.2 * result.start.error
    assert result.best_evaluation.completed == 1.0
    assert result.costs().min() == result.cost and result.best_evaluation.index > 0


@pytest.mark.parametrize("kind", KINDS)
def test_every_controller_kind_is_tuned_the_same_way(kind):
    result = small_tune(kind, budget=9, seed=0, horizon=3.0)
    expected = {"paper": dsmc.Controller, "smc": dsmc.Smc, "super_twisting": dsmc.SuperTwisting, "pid": dsmc.Pid}
    controller = result.controller()
    assert type(controller) is expected[kind]
    assert result.evaluations == 9 and [e.index for e in result.history] == list(range(9))
    assert result.cost == min(e.cost for e in result.history)
    assert set(result.best) == set(space(kind).names)
    # The best controller runs as the search measured it.
    again = runs_of([controller], horizon=3.0)[0]
    assert result.cost_function(again) == result.cost
    assert result.space.build(result.best) == controller
    report = result.report()
    assert f"tune {kind}: 9 evaluations of 4 runs" in report and "best values" in report
    data = result.as_dict()
    assert data["evaluations"] == 9 and len(data["history"]) == 9 and data["best"]["cost"] == result.cost


def test_the_pareto_front_is_the_non_dominated_set():
    rng = np.random.default_rng(0)
    points = [Evaluation(i, 1, {}, 0.0, float(e), float(t), float(t), 1.0)
              for i, (e, t) in enumerate(rng.uniform(0, 1, (200, 2)))]
    points.append(Evaluation(200, 1, {}, FAILED, np.inf, 1.0, 1.0, 0.5))
    front = pareto_front(points)
    finite = points[:200]
    brute = [p for p in finite if not any(q.error <= p.error and q.total_variation_u <= p.total_variation_u
                                          and (q.error, q.total_variation_u) != (p.error, p.total_variation_u)
                                          for q in finite)]
    assert sorted(p.index for p in front) == sorted(p.index for p in brute)
    assert [p.error for p in front] == sorted(p.error for p in front)


def test_the_progress_bar_does_not_flood_a_log():
    log = io.StringIO()
    bar = TuneProgress("tune", stream=log)
    for done in range(1, 1001):
        bar(done, 1000, 1.0 / done)
    lines = log.getvalue().splitlines()
    assert len(lines) == 11 and lines[-1].startswith("tune: 1000/1000 evaluations, best cost 0.001")
    calls = []
    result = small_tune(budget=12, progress=lambda done, budget, best: calls.append((done, budget, best)))
    # Once per generation: the start and the first 7 (4 + 3 ln 3 for three parameters), then the last 4.
    assert [c[:2] for c in calls] == [(8, 12), (12, 12)]
    assert calls[0][2] == min(result.costs()[:8]) and calls[1][2] == result.cost


def test_the_study_writes_tune_json(tmp_path):
    out = tmp_path / "tune"
    result = subprocess.run(
        [sys.executable, "-m", "dsmc", "tune", "--out", str(out), "--budget", "3", "--runs", "2", "--holdout-runs", "3",
         "--no-progress", "--format", "svg"],
        capture_output=True, text=True, timeout=300,
    )
    assert result.returncode == 0, result.stderr
    data = json.loads((out / "tune.json").read_text())
    assert data["tolerance"] == 5e-3 and data["evaluations"] == 3 and data["seconds"] > 0
    for key in ("tuned", "paper", "super_twisting"):
        assert 0.0 <= data[key]["share_within_tolerance"] <= 1.0
        assert data[key]["median_total_variation_u"] > 0
        assert len(data["held_out_runs"][key]["max_after"]) == 3
    assert data["pareto_front"] and set(data["pareto_front"][0]) == {"error", "total_variation_u", "values"}
    assert set(data["target"]) >= {"met", "share_met", "total_variation_met"}
    assert data["settings"]["holdout_seed"] == 1
    assert (out / "tune_pareto.svg").exists() and (out / "tune_held_out.svg").exists()
    assert "target (>= 90 %" in result.stdout and result.stderr == ""


def test_the_study_refuses_a_budget_below_two(tmp_path):
    result = subprocess.run([sys.executable, "-m", "dsmc", "tune", "--out", str(tmp_path), "--budget", "1"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 1 and "budget must be an integer >= 2" in result.stderr


@pytest.mark.parametrize(
    "keywords, match",
    [
        ({"runs": 0}, "runs must be an integer >= 1 and <= 1000000"),
        ({"holdout_runs": 10**6 + 1}, "holdout_runs must be an integer >= 1 and <= 1000000"),
        ({"seed": -1}, "seed must be an integer >= 0"),
        ({"holdout_seed": 0}, "holdout_seed must differ from seed"),
    ],
)
def test_the_study_s_bad_settings_raise_dsmc_error_naming_them(keywords, match):
    with pytest.raises(dsmc.DsmcError, match=match):
        TuneSettings(**keywords)


def test_the_study_s_two_sets_share_no_noise_sequence():
    """A sweep gives pendulum j the noise seed + j: the tuning set's seeds (from seed 0) and the
    held-out set's (from seed 1) must not meet, nor their pendulums."""
    settings = TuneSettings()
    (tuning, tuning_noise), (held, held_noise) = (
        _conditions(s, n) for s, n in ((settings.seed, settings.runs), (settings.held_out_seed, settings.holdout_runs))
    )
    seeds = [set(range(noise.seed, noise.seed + n)) for noise, n in ((tuning_noise, len(tuning)), (held_noise, len(held)))]
    assert len(tuning) == 60 and len(held) == 200 and not seeds[0] & seeds[1]
    assert (tuning_noise.x1, tuning_noise.x2, tuning_noise.acceleration) == (1e-3, 1e-2, 0.1)  # compare (b)'s
    assert tuning[0].cart_mass != held[0].cart_mass


@pytest.mark.parametrize(
    "keywords, match",
    [
        ({"budget": 1}, "budget must be an integer >= 2"),
        ({"budget": 10.0}, "budget must be an integer"),
        ({"seed": -1}, "seed must be an integer >= 0"),
        ({"popsize": 1}, "popsize must be an integer >= 2"),
        ({"sigma0": 0.0}, "sigma0 must be a number in"),
        ({"sigma0": 1.5}, "sigma0 must be a number in"),
        ({"cost": "median"}, "cost must be a callable"),
        ({"progress": "yes"}, "progress must be True"),
        ({"plants": []}, "plants: give at least one plant"),
        ({"x0": [[[0.5, -1.0]]]}, "x0 must be a state"),
        ({"reference": []}, "reference: give at least one"),
        ({"kind": "lqr"}, "kind must be one of paper, smc, super_twisting, pid"),
        ({"kind": 3}, "space must be a dsmc.tuning.Space or a kind name, not int"),
        ({"cost": lambda runs: float("nan")}, "the cost returned nan"),
        ({"cost": lambda runs: -float("inf")}, "the cost returned -inf"),
    ],
)
def test_bad_arguments_raise_dsmc_error_naming_them(keywords, match):
    arguments = {"kind": "smc", "plants": PLANTS[:1], "reference": dsmc.Sine.paper(), "x0": X0, **keywords}
    kind, chosen, reference, x0 = (arguments.pop(k) for k in ("kind", "plants", "reference", "x0"))
    with pytest.raises(dsmc.DsmcError, match=match):
        dsmc.tune(kind, chosen, reference, x0, **{**SETTINGS, "horizon": 0.5, "after": 0.1, "budget": 3, **arguments})


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: Parameter("k", 2.0, 1.0, 1.5), "parameter k: low must be < high"),
        (lambda: Parameter("k", 0.0, 1.0, 0.5), "parameter k: a log-space bound must be > 0"),
        (lambda: Parameter("k", 1.0, 2.0, 3.0), "parameter k: start 3.0 lies outside"),
        (lambda: Parameter("k", 1.0, float("inf"), 1.5), "parameter k: high must be a finite number"),
        (lambda: space("smc").with_bounds(kp=(1.0, 2.0)), "not parameters of this space: kp"),
        (lambda: space("smc").with_start(k=1e6), "parameter k: start 1000000.0 lies outside"),
        (lambda: space("paper").with_fixed(kp=-1.0), "kp"),
        (lambda: RobustCost(quantile=1.0), "quantile must be a finite number > 0 and < 1"),
        (lambda: RobustCost(chattering_weight=-1.0), "chattering_weight must be a finite number >= 0"),
        (lambda: RobustCost(tolerance=-1e-3), "tolerance must be a finite number >= 0"),
        (lambda: RobustCost(tv_scale=float("nan")), "tv_scale must be a finite number >= 0"),
        (lambda: RobustCost()({"max_after": np.ones(2), "total_variation_u": np.ones(2), "completed": np.ones(2, bool)}),
         "needs error_scale and tv_scale"),
    ],
)
def test_bad_spaces_and_costs_raise_dsmc_error_naming_them(make, match):
    with pytest.raises(dsmc.DsmcError, match=match):
        make()


def test_importing_dsmc_does_not_need_cma_and_tune_says_how_to_get_it():
    code = (
        "import sys; sys.modules['cma'] = None\n"  # as if cma were not installed
        "import dsmc\n"
        "try:\n"
        "    dsmc.tune('pid', [dsmc.InvertedPendulum()], 0.0, [0.1, 0.0], horizon=0.1, dt=1e-3)\n"
        "except ImportError as error:\n"
        "    print(error)\n"
        "import dsmc.cli\n"
        "print('exit', dsmc.cli.main(['tune', '--out', 'unused', '--budget', '2']))\n"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60)
    assert "pip install 'dsmc[tune]'" in result.stdout
    assert result.stdout.endswith("exit 1\n")  # the study says so before it runs anything
    assert "dsmc tune: the tune study needs the optional package cma: pip install 'dsmc[tune]'" in result.stderr
    loaded = subprocess.run([sys.executable, "-c", "import sys, dsmc; print('cma' in sys.modules)"],
                            capture_output=True, text=True, check=True, timeout=60)
    assert loaded.stdout.strip() == "False"
