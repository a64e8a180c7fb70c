"""dsmc.design: the core's sizing rules checked against an independent NumPy transcription on the
five plants of the design study, its errors, the saturation warning, and check_model along the
run."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import dsmc
from dsmc.design import POINTS, reference_values
from dsmc.studies.plants import CASES
from dsmc.studies.design_study import disturbance_bounds, StudySettings

#: The quintic of eq. (7): c3, c4, c5 = (a_i0 e0 + a_i1 T e0' + a_i2 T^2 e0'') / T^(3+i).
QUINTIC = np.array([[-10.0, -6.0, -1.5], [15.0, 8.0, 1.5], [-6.0, -3.0, -0.5]])


def peak_l2(e0: float, e1: float, e2: float, T: float) -> float:
    """max |l''| over 65 samples of [0, T], as the rules say, written anew."""
    c3, c4, c5 = (QUINTIC @ np.array([e0, e1 * T, e2 * T * T])) / T ** np.array([3.0, 4.0, 5.0])
    tau = np.arange(65) * (T / 64.0)
    return float(np.max(np.abs(e2 + 6 * c3 * tau + 12 * c4 * tau**2 + 20 * c5 * tau**3)))


def rules(case, sensors: str, d_max: float, d_rate_max: float, dt: float = 1e-3) -> dict[str, float]:
    """The rules of dsmc-core's config/sizing.rs, transcribed: what design must return."""
    period = 2 * math.pi / case.reference.omega
    t = np.linspace(0.0, period, POINTS, endpoint=False)
    need, headroom = [], []
    for tk in t:
        r = reference_values(case.reference, float(tk))
        m = case.model.model(float(tk), (r[0], r[1]))
        need.append((abs(r[2] - m.f) + d_max) / abs(m.b))
        headroom.append(0.9 * case.output_limit * abs(m.b) - abs(r[2] - m.f) - d_max)
    start = case.model.model(0.0, case.x0)
    r0 = reference_values(case.reference, 0.0)
    u0 = float(np.clip((r0[2] - start.f) / start.b, -0.9 * case.output_limit, 0.9 * case.output_limit))
    stiffness = [start.df_dx1 + start.db_dx1 * u0]
    for tk in t:
        r = reference_values(case.reference, float(tk))
        m = case.model.model(float(tk), (r[0], r[1]))
        stiffness.append(m.df_dx1 + m.db_dx1 * (r[2] - m.f) / m.b)
    unstable = math.sqrt(max(0.0, max(stiffness)))
    rate_bound = max(d_rate_max, 1e-3 * d_max)
    noise = case.quantum / math.sqrt(12.0) if sensors == "position" else None
    if noise:
        fastest = 0.04 / dt
        natural = np.cbrt(rate_bound / noise) / 6.0
        pole = min(max(natural, min(unstable, fastest)), fastest)
        lipschitz = noise * (6 * pole) ** 3 if pole > natural else rate_bound
    else:
        pole, lipschitz = 0.1 / dt, rate_bound
    gamma = min(2.5 * pole, 0.2 / dt)
    e = (case.x0[0] - r0[0], case.x0[1] - r0[1], start.f + start.b * u0 - r0[2])
    lam = (2 * pole * 1.0 + pole) * d_max + d_rate_max
    chi_hat_max = 2 * lam
    shortest = 5.0 / pole
    low, high = shortest, shortest
    if peak_l2(*e, shortest) > min(headroom):
        high = 2 * shortest
        while peak_l2(*e, high) > min(headroom):
            low, high = high, 2 * high
        for _ in range(30):
            mid = 0.5 * (low + high)
            low, high = (low, mid) if peak_l2(*e, mid) <= min(headroom) else (mid, high)
    return {
        "pole": pole, "kp": 2 * pole, "ki": pole * pole, "g1": pole, "gamma": gamma,
        "required_input": max(need), "required_at": int(np.argmax(need)), "transient_headroom": min(headroom),
        "u0": u0, "terminal_time": high, "lambda_bound": lam, "chi_hat_max": chi_hat_max,
        "phi": max(1.5 * chi_hat_max * dt / (2 - gamma * dt), 4 * chi_hat_max / gamma if noise else 0.0),
        "leakage": 1 / (5 * period),
        "psi": gamma / max(min(1.0, period / 4), 5 / gamma), "lipschitz": lipschitz, "unstable_rate": unstable,
    }


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
@pytest.mark.parametrize("sensors", ["state", "position"])
def test_design_is_the_rules_to_rounding_on_the_five_plants(case, sensors):
    d_max, d_rate_max = disturbance_bounds(case, StudySettings())
    keywords = {"noise": case.noise()} if sensors == "position" else {}
    got = dsmc.design(case.model, dt=1e-3, output_limit=case.output_limit, reference=case.reference, x0=case.x0,
                      d_max=d_max, d_rate_max=d_rate_max, sensors=sensors, check=False, **keywords)
    want = rules(case, sensors, d_max, d_rate_max)
    c, g = got.controller, got.controller.gains
    values = {
        "pole": got.choices["pole"], "kp": g.kp, "ki": g.ki, "g1": g.g1, "gamma": g.gamma,
        "required_input": got.choices["required_input"], "transient_headroom": got.choices["transient_headroom"],
        "u0": c.u0, "lambda_bound": got.choices["lambda_bound"], "chi_hat_max": c.chi_hat_max, "phi": c.phi,
        "leakage": c.leakage, "psi": c.psi, "unstable_rate": got.choices["unstable_rate"],
    }
    for name, value in values.items():
        assert value == pytest.approx(want[name], rel=1e-12, abs=1e-300), name
    assert got.choices["required_at"] == want["required_at"]
    # T comes out of a bisection: a last-bit difference in one comparison moves it by the bracket's
    # last step, 2^-30 of it.
    assert c.terminal_time == pytest.approx(want["terminal_time"], rel=2e-9)
    assert c.output_limit == case.output_limit
    if sensors == "position":
        assert got.estimator is not None and got.warmup is not None
        assert got.choices["observer"]["lipschitz"] == pytest.approx(want["lipschitz"], rel=1e-12)
    else:
        assert got.estimator is None and got.warmup is None


def test_report_and_dict_say_every_choice():
    case = CASES[0]
    got = dsmc.design(case.model, dt=1e-3, output_limit=2.0, reference=case.reference, x0=case.x0, d_max=40.0,
                      d_rate_max=300.0, sensors="position", noise=case.noise())
    text = got.report()
    for phrase in ("poles", "reaching rate", "u0 =", "terminal_time T", "chi_hat_max", "phi =", "psi =",
                   "Observer(order=2", "warmup", "check (nominal model"):
        assert phrase in text, phrase
    as_dict = json.loads(json.dumps(got.as_dict()))
    assert as_dict["controller"]["output_limit"] == 2.0
    # The check is the nominal model with d = d_max sin((d_rate_max / d_max) t), simulated anew here.
    class Nominal:
        def model(self, t, x):
            return case.model.model(t, x)

        def acceleration(self, t, x, u):
            m = case.model.model(t, x)
            return m.f + m.b * u + 40.0 * math.sin(300.0 / 40.0 * t)

    sim = dsmc.simulate(got.controller, Nominal(), case.reference, case.x0, horizon=got.check["horizon"], dt=1e-3,
                        mode="sampled", noise=case.noise(), estimator=got.estimator, warmup=got.warmup)
    late = sim.t >= 2.0
    assert got.check["max_abs_error"] == np.abs(sim.x[late, 0] - sim.reference[late, 0]).max()
    assert got.check["total_variation_u"] == np.abs(np.diff(sim.u[late])).sum()
    assert f"max |e| = {got.check['max_abs_error']:.3g}" in text


def readme_motor(J=2.5e-2, B_f=1e-2, K_t=0.1, T_c=0.4):
    """The README's motor, copied with a motor whose inertia and friction need about 5.5 A."""
    f = lambda t, x1, x2: (-B_f * x2 - T_c * np.tanh(x2 / 0.05)) / J  # noqa: E731
    b = lambda t, x1, x2: K_t / J + 0.0 * x1  # noqa: E731
    load = lambda t: 0.05 if t >= 2.0 else 0.0  # noqa: E731
    needs = max(abs(J * -4 * math.sin(2 * t) + B_f * 2 * math.cos(2 * t) + T_c * math.tanh(2 * math.cos(2 * t) / 0.05)
                    + load(t)) / K_t for t in np.linspace(0.0, 4.0, 4001))
    return dsmc.model_from(f, b, d=lambda t, x1, x2, u: -load(t) / J), needs


def test_the_readme_motor_copied_with_a_bigger_motor_warns_and_design_refuses():
    motor, needs = readme_motor()
    assert 5.0 < needs < 6.0
    gains = dsmc.Gains.design(error_pole=-40.0, sigma_poles=(-40.0, -40.0), reaching_rate=100.0)
    controller = dsmc.Controller(gains, terminal_time=0.5, phi=5.0, psi=100.0, output_limit=2.0,
                                 d_max=32.0, d_rate_max=300.0, disturbance_period=np.pi)
    with pytest.warns(UserWarning, match=r"u sat at the output limit \(\|u\| = 2\) in \d+\.\d %") as caught:
        sim = dsmc.simulate(controller, motor, dsmc.Sine(1.0, omega=2.0), [0.0, 0.0], horizon=4.0, dt=1e-3,
                            mode="sampled")
    share = sim.saturated_share
    late = sim.t >= 1.0
    assert share == pytest.approx(np.mean(sim.saturated[late]), abs=1e-12) and share > 0.5
    assert sum("u sat at the output limit" in str(w.message) for w in caught) == 1
    assert f"{100 * share:.1f} %" in str(next(w.message for w in caught if "u sat" in str(w.message)))
    with pytest.raises(dsmc.DsmcError, match=r"cannot follow the reference at t = .* s .* beyond 90 % of output_limit"):
        dsmc.design(motor, dt=1e-3, output_limit=2.0, reference=dsmc.Sine(1.0, omega=2.0), x0=[0.0, 0.0],
                    d_max=3.0, d_rate_max=10.0)
    # With the drive this motor needs, design sizes a controller that keeps u off the limit.
    fits = dsmc.design(motor, dt=1e-3, output_limit=8.0, reference=dsmc.Sine(1.0, omega=2.0), x0=[0.0, 0.0],
                       d_max=3.0, d_rate_max=10.0)
    assert fits.check["saturated_share"] <= 0.05


def test_a_run_within_the_limit_is_silent_and_counts_zero():
    case = CASES[0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sim = dsmc.simulate(dsmc.Controller(output_limit=50.0), case.plant(), case.reference, case.x0, horizon=2.0,
                            dt=1e-3, mode="sampled")
    assert sim.saturated_share == 0.0


def test_controller_step_warns_once_through_its_counter():
    controller = dsmc.Controller(output_limit=0.01)
    pendulum = dsmc.InvertedPendulum()
    with pytest.warns(UserWarning, match="u sat at the output limit") as caught:
        for k in range(2500):
            controller.step(k * 1e-3, (0.5, -1.0), dsmc.Sine.paper(), pendulum, 1e-3)
    assert sum("u sat" in str(w.message) for w in caught) == 1


class HalfWrong:
    """f = tanh(x1) with df/dx1 written 1/cosh(x1) instead of 1/cosh^2(x1): right at x1 = 0 only."""

    def model(self, t, x):
        return dsmc.Model(f=math.tanh(x[0]), b=1.0, df_dx1=1.0 / math.cosh(x[0]))

    def acceleration(self, t, x, u):
        return math.tanh(x[0]) + u


def test_check_model_along_the_run_catches_a_partial_wrong_away_from_the_start():
    plant = HalfWrong()
    assert dsmc.check_model(plant, 0.0, [(0.0, 0.0)], warn=False).ok  # x(0) alone: passes
    with pytest.warns(UserWarning, match=r"check_model: df_dx1 is off .* over 24 points"):
        dsmc.simulate(dsmc.Controller(), plant, dsmc.Sine(1.0, omega=1.0), [0.0, 0.0], horizon=3.0, dt=1e-3,
                      mode="sampled")
    with warnings.catch_warnings():  # once per plant object
        warnings.simplefilter("error")
        dsmc.simulate(dsmc.Controller(), plant, dsmc.Sine(1.0, omega=1.0), [0.0, 0.0], horizon=1.0, dt=1e-3,
                      mode="sampled")


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_the_study_plants_partials_are_right(case):
    period = 2 * math.pi / case.reference.omega
    t = np.linspace(0.0, period, 16)
    states = [(case.reference.at(tk)[0] * 1.1, case.reference.at(tk)[1] * 0.9) for tk in t]
    assert dsmc.check_model(case.model, t, states).ok
    assert dsmc.check_model(case.true, t, states).ok


def test_a_setting_that_is_not_a_number_is_a_dsmc_type_error():
    """output_limit=None (no actuator limit, as the tuner's page may have it) was float()'s TypeError."""
    for name in ("dt", "output_limit", "d_max"):
        keywords = {"dt": 1e-3, "output_limit": 20.0, "d_max": 1.2, name: None}
        with pytest.raises(dsmc.DsmcTypeError, match=f"{name} must be a number, not None"):
            dsmc.design(dsmc.InvertedPendulum.paper(), reference=dsmc.Sine.paper(), x0=[0.5, -1.0], **keywords)
