"""Actuators as they are (issue 22): the slew limit, the applied u, gain schedules, implicit
discretization and the actuator model through the Python API, and the two studies' claims read
from their JSON."""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest

import dsmc
from dsmc import cli

PLANT, REFERENCE, X0 = dsmc.InvertedPendulum.paper(), dsmc.Sine.paper(), [0.5, -1.0]


def sampled(controller, **options):
    return dsmc.simulate(controller, PLANT, REFERENCE, X0, horizon=5.0, dt=1e-3, mode="sampled", **options)


def test_rate_limit_bounds_each_step_and_survives_pickle():
    c = dsmc.Controller(rate_limit=12.0)
    assert c.rate_limit == 12.0 and c.discretization == "explicit"
    sim = sampled(c)
    assert np.max(np.abs(np.diff(sim.u))) <= 12.0 * 1e-3 * (1 + 1e-12)
    assert sim.saturated.any(), "the limit binds at the start"
    assert pickle.loads(pickle.dumps(c)) == c
    c.reconfigure(rate_limit=20.0)
    assert c.rate_limit == 20.0
    with pytest.raises(dsmc.DsmcError, match="rate_limit"):
        dsmc.Controller(rate_limit=0.0)
    with pytest.raises(dsmc.DsmcError, match="discretization"):
        dsmc.Controller(discretization="backward")


def test_applied_equal_to_its_own_u_is_the_plain_step():
    told, plain = dsmc.Controller(), dsmc.Controller()
    x = np.array(X0)
    for k in range(50):
        t = k * 1e-3
        a = told.step(t, x, REFERENCE, PLANT, 1e-3, applied=told.u)
        b = plain.step(t, x, REFERENCE, PLANT, 1e-3)
        assert repr(a) == repr(b)  # every field, printed exactly
        x = PLANT.step(x, b.u, t, 1e-3)
    assert told == plain


def test_applied_short_of_u_continues_from_it_and_holds_int_s():
    c = dsmc.Controller(adaptation="fixed", chi=1.0)
    x = np.array(X0)
    for k in range(200):
        out = c.step(k * 1e-3, x, REFERENCE, PLANT, 1e-3)
        x = PLANT.step(x, out.u, k * 1e-3, 1e-3)
    before = c.integral_s
    t = 0.2
    first = c.step(t, x, REFERENCE, PLANT, 1e-3, applied=c.u - np.sign(c.state.u) * 0.5)
    short = first.u - first.u_dot * 1e-3 - 0.5 * np.sign(first.u_dot)  # applied against the push
    out = c.step(t, x, REFERENCE, PLANT, 1e-3, applied=short)
    assert out.saturated and out.u == pytest.approx(short + 1e-3 * out.u_dot, abs=1e-12)
    assert c.integral_s == pytest.approx(before + 1e-3 * first.s * (not first.saturated), abs=1e-15)


def test_applied_conflicts_and_bad_values_change_nothing():
    c = dsmc.Controller()
    before = c.copy()
    with pytest.raises(dsmc.DsmcTypeError, match="not both"):
        c.step(0.0, X0, REFERENCE, PLANT, 1e-3, applied=1.0, saturated=True)
    with pytest.raises(dsmc.DsmcError, match="applied"):
        c.step(0.0, X0, REFERENCE, PLANT, 1e-3, applied=float("nan"))
    with pytest.raises(dsmc.DsmcTypeError, match="estimator"):
        c.step(0.0, 0.5, REFERENCE, PLANT, 1e-3, estimator=dsmc.FilteredDifference(50.0, 1e-3), applied=0.0)
    assert c == before


def test_actuator_model_in_simulate_and_sweep():
    a = dsmc.Actuator(delay_samples=2, limit=3.0)
    assert pickle.loads(pickle.dumps(a)) == a and "delay_samples=2" in repr(a)
    sim = sampled(dsmc.Controller(), actuator=a)
    assert np.array_equal(sim.u_applied[2:], np.clip(sim.u[:-2], -3.0, 3.0))
    assert sim.settings["actuator"] == repr(a)
    ideal = sampled(dsmc.Controller())
    assert np.array_equal(ideal.u_applied, ideal.u)
    swept = dsmc.sweep([dsmc.Controller()], [PLANT], REFERENCE, X0, horizon=2.0, dt=1e-3, mode="sampled", actuator=a)
    assert swept.completed.all()
    with pytest.raises(dsmc.DsmcError, match="sampled mode"):
        dsmc.simulate(dsmc.Controller(), PLANT, REFERENCE, X0, horizon=1.0, dt=1e-3, actuator=a)
    with pytest.raises(dsmc.DsmcError, match="lag"):
        dsmc.Actuator(lag=0.0)
    with pytest.raises(ValueError, match="delay_samples"):
        dsmc.Actuator(delay_samples=17)
    with pytest.raises(dsmc.DsmcError, match="does not support"):
        sampled(dsmc.Smc(), actuator=dsmc.Actuator(limit=1.0, report_applied=True))


def test_applied_reaches_the_controller_behind_noise_and_in_a_sweep():
    # The controller behind the noise gets the actuator's report (it was refused as unsupported):
    # behind zero noise the run is the clean one to the bit, and a sweep's is the same run.
    a = dsmc.Actuator(limit=3.0, report_applied=True)
    clean = sampled(dsmc.Controller(), actuator=a)
    quiet = sampled(dsmc.Controller(), actuator=a, noise=dsmc.MeasurementNoise(seed=3))
    assert clean.saturated.any(), "the limit binds"
    for name in ("x", "u", "u_applied", "chi_hat", "saturated"):
        assert np.array_equal(getattr(clean, name), getattr(quiet, name)), name
    swept = dsmc.sweep([dsmc.Controller()], [PLANT], REFERENCE, X0, horizon=5.0, dt=1e-3, mode="sampled", actuator=a)
    assert swept.completed.all()
    assert swept.final_chi_hat[0, 0] == clean.chi_hat[-1]


def test_implicit_baselines_pickle_and_remove_smc_chattering():
    smc = dsmc.Smc(discretization="implicit")
    assert smc.discretization == "implicit" and pickle.loads(pickle.dumps(smc)) == smc
    st = dsmc.SuperTwisting(discretization="implicit")
    assert pickle.loads(pickle.dumps(st)).discretization == "implicit"
    explicit, implicit = sampled(dsmc.Smc()), sampled(smc)
    assert np.sum(np.abs(np.diff(implicit.u))) < 0.05 * np.sum(np.abs(np.diff(explicit.u)))


def test_schedule_interpolates_and_set_gains_keeps_the_fit():
    heavy = dsmc.Gains(kp=8.0, ki=4.0, kappa=30.0, gamma=6.0)
    s = dsmc.Schedule([1.0, 2.0], [dsmc.Gains.paper(), heavy])
    assert s.gains_at(1.5).kappa == pytest.approx(22.5) and s.gains_at(5.0) == heavy
    assert pickle.loads(pickle.dumps(s)).gains_at(1.25) == s.gains_at(1.25)
    c = dsmc.Controller()
    c.step(0.0, X0, REFERENCE, PLANT, 1e-3)
    elapsed, integral = c.elapsed, c.integral_s
    c.set_gains(s.gains_at(1.5))
    assert c.gains == s.gains_at(1.5) and c.elapsed == elapsed and c.integral_s == integral
    with pytest.raises(dsmc.DsmcError):
        dsmc.Schedule([2.0, 1.0], [dsmc.Gains.paper(), heavy])
    with pytest.raises(dsmc.DsmcError):
        dsmc.Schedule([1.0], [dsmc.Gains.paper(), heavy])


@pytest.fixture(scope="module")
def actuators(tmp_path_factory):
    out = tmp_path_factory.mktemp("actuators")
    assert cli.main(["actuators", "--out", str(out)]) == 0
    return json.loads((out / "actuators.json").read_text())


@pytest.fixture(scope="module")
def sample_time(tmp_path_factory):
    out = tmp_path_factory.mktemp("sample_time")
    assert cli.main(["sample-time", "--out", str(out)]) == 0
    return json.loads((out / "sample_time.json").read_text())


def test_actuators_study_rows_and_rate_limit(actuators):
    rows = actuators["rows"]
    names = ["ideal", "rate_limited", "lag", "delay", "pwm", "external_limit_naive", "external_limit_applied"]
    assert list(rows) == names
    for row in rows.values():
        assert {"max_abs_error_after_2s", "total_variation_u", "max_abs_u_rate"} <= set(row)
    limited = rows["rate_limited"]
    assert rows["ideal"]["max_abs_u_rate"] > limited["rate_limit"], "a slew limit the ideal run exceeds"
    assert limited["max_abs_u_rate"] <= limited["rate_limit"] * (1 + 1e-9)


def test_actuators_study_applied_stops_the_windup(actuators):
    naive, told = actuators["rows"]["external_limit_naive"], actuators["rows"]["external_limit_applied"]
    # Told, the controller's u stays within about one step's u' dt of the applied one; not told,
    # it winds up past it by more than the limit's headroom.
    assert told["max_abs_windup"] < 0.2 < 5.0 < naive["max_abs_windup"]


def test_actuators_study_both_runs_reach_the_lift_in_the_same_state(actuators):
    naive, told = actuators["rows"]["external_limit_naive"], actuators["rows"]["external_limit_applied"]
    # The limit holds u from its first clip to the lift, told or not, so the plant reaches the lift
    # in the same state; no rule that keeps asking for the limit until the lift can then recover
    # below |e(t_lift)| (the recovery window starts there), which is above half the naive
    # recovery: the 0.5x cannot be met in this scenario by such a conditioning rule.
    assert told["error_at_lift"] == naive["error_at_lift"]
    assert actuators["recovery_ratio_lower_bound"] == told["error_at_lift"] / naive["recovery_error"] > 0.5


@pytest.mark.xfail(strict=True, reason="measured: told 0.107 rad, naive 0.0863 (1.24x); both reach the lift "
                   "with |e| = 0.0758 rad (0.88x naive), a bound no rule can beat; the naive windup is the "
                   "force the falling pendulum needs at the lift, told u ramps up from the limit "
                   "(docs/actuators.md)")
def test_actuators_study_applied_recovers_in_half_the_error(actuators):
    naive, told = actuators["rows"]["external_limit_naive"], actuators["rows"]["external_limit_applied"]
    assert told["recovery_error"] <= 0.5 * naive["recovery_error"]


def test_actuators_study_grid(actuators):
    cells = actuators["grid"]
    settings = actuators["settings"]
    assert len(cells) == len(settings["grid_limits"]) * len(settings["grid_windows"])
    fell = [c for c in cells if c["naive_recovery_error"] is None or c["applied_recovery_error"] is None]
    assert fell and all(c["ratio"] is None and c["limit_binds"] for c in fell), "a limit too low for too long"
    for c in cells:
        if not c["limit_binds"]:
            # applied == the controller's own u at every step: the told run is the plain one, bit for bit
            assert c["ratio"] == 1.0 and c["same_state_at_lift"]
        elif c["same_state_at_lift"] and c["ratio"] is not None:
            assert c["applied_error_at_lift"] == c["naive_error_at_lift"]
            # the bound |e(t_lift)| / naive puts 0.5x out of reach in every such cell, not only the default
            assert c["naive_error_at_lift"] > 0.5 * c["naive_recovery_error"]
    assert any(c["limit_binds"] and c["same_state_at_lift"] and c["ratio"] for c in cells)
    ends_by_itself = [c for c in cells if c["limit_binds"] and not c["same_state_at_lift"] and c["ratio"]]
    assert ends_by_itself, "a clip that ends while the limit still acts"
    # Where the clip ends by itself, the naive run's windup overshoots after it and the told one
    # does not: lifted after that overshoot (5.65 N over [4, 7) s, measured 0.46x), told recovers
    # in half the naive error, the 0.5x, which no same-state cell can reach.
    assert min(c["ratio"] for c in ends_by_itself) <= 0.5


def test_actuators_study_windup_cases(actuators):
    cases = actuators["windup_cases"]
    assert set(cases) == {"override_hold", "setpoint_step_limited"}
    override, setpoint = cases["override_hold"], cases["setpoint_step_limited"]
    assert override["hold"] == 0.0 and override["limit"] is None and setpoint["step"] == [0.0, 0.3, 2.0]
    for case in cases.values():
        # Both runs are interrupted and get the same u up to the release, so they reach it in the
        # same state (the override does not look at u at all).
        assert case["interrupted"] and case["same_state_at_lift"]
        assert case["applied_error_at_lift"] == case["naive_error_at_lift"] > 0.0
        assert case["ratio"] is not None


def _pair(rows, controller, dt):
    found = {r["discretization"]: r for r in rows if r["controller"] == controller and r["dt"] == dt}
    return found["explicit"], found["implicit"]


def test_sample_time_study_rows(sample_time):
    rows = sample_time["rows"]
    assert len(rows) == 3 * 2 * 5
    assert {r["dt"] for r in rows} == {1e-4, 1e-3, 5e-3, 1e-2, 2e-2}
    assert all(r["max_abs_error_after_2s"] is not None for r in rows)
    explicit, implicit = _pair(rows, "smc", 1e-2)
    assert implicit["total_variation_u"] <= 0.5 * explicit["total_variation_u"]
    assert implicit["max_abs_error_after_2s"] <= 1.1 * explicit["max_abs_error_after_2s"]


def test_sample_time_study_rows_spend_at_least_the_tracking_bound(sample_time):
    # The simulations cannot share the bound's bugs: dsmc's controllers and RK4 plant on one side,
    # numpy on eq. (29)'s formulas on the other.
    tv_feedforward = sample_time["tracking_cost"]["tv_feedforward"]
    assert sample_time["tracking_cost"]["window"] == [2.0, 10.0]
    for r in sample_time["rows"]:
        assert r["total_variation_u"] >= r["total_variation_u_after_2s"] >= r["tv_lower_bound"] > 0.8 * tv_feedforward
        assert r["tv_ratio_to_feedforward"] == pytest.approx(r["total_variation_u_after_2s"] / tv_feedforward)
        if r["discretization"] == "implicit":
            # after the transient the implicit runs spend what exact tracking spends, to 0.5 %
            assert r["tv_ratio_to_feedforward"] == pytest.approx(1.0, abs=5e-3)


def test_sample_time_study_targets_against_the_tracking_bound(sample_time):
    targets = {(t["controller"], t["dt"]): t for t in sample_time["targets"]}
    assert len(targets) == 3 * 5
    for (controller, dt), t in targets.items():
        explicit, _ = _pair(sample_time["rows"], controller, dt)
        assert t["target_total_variation_u"] == 0.5 * explicit["total_variation_u"]
        assert t["error_band"] == 1.1 * explicit["max_abs_error_after_2s"]
        # Classic SMC's chattering leaves room; the u'-switching laws' explicit TV(u) is already
        # below twice what tracking within 1.1x their error must spend after 2 s alone.
        assert t["reachable"] == (controller == "smc")
        if not t["reachable"]:
            # by 6.8 N at the least (dsmc-sign at 20 ms; docs/actuators.md)
            assert t["tv_lower_bound"] - t["target_total_variation_u"] > 6.5


@pytest.mark.parametrize("controller", ["super-twisting", "dsmc-sign"])
@pytest.mark.xfail(strict=True, reason="unreachable: at 10 ms explicit TV(u) is 46.35 N (super-twisting) and "
                   "43.56 N (dsmc-sign), so the target is 23.2 and 21.8 N; any u that tracks within 1.1x their "
                   "max |e| (5.4e-5, 5.5e-3 rad) spends, to first order in e, at least 33.6 and 29.7 N after 2 s (the feedforward u* "
                   "34.4 N); measured implicit 44.50 and 43.53 N (docs/actuators.md)")
def test_sample_time_study_implicit_halves_tv_at_10_ms(sample_time, controller):
    explicit, implicit = _pair(sample_time["rows"], controller, 1e-2)
    assert implicit["total_variation_u"] <= 0.5 * explicit["total_variation_u"]
    assert implicit["max_abs_error_after_2s"] <= 1.1 * explicit["max_abs_error_after_2s"]
