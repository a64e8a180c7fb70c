"""dsmc.mujoco: MuJoCo's f and B against the closed-form two-link arm, the partials against
independent differences, the plant against an independent integrator, computed torque against
its closed-form error, the study's claims from its JSON, and the Gymnasium example."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from importlib import metadata

import numpy as np
import pytest

import dsmc

mujoco = pytest.importorskip("mujoco")
dm = pytest.importorskip("dsmc.mujoco")

from conftest import REPO  # noqa: E402
from test_cli import cli, png_size  # noqa: E402

EPS = float(np.finfo(np.float64).eps)

#: Roundings in one entry of M, of C q' + g or of a passive force, in either code: each is a sum
#: of at most a few products of the parameters and sin/cos (the closed form: up to 8 terms; MuJoCo:
#: a composite-rigid-body and a recursive Newton-Euler pass over two bodies, each entry gathering
#: at most 16 rounded operations). A stated count, not a fitted one.
ROUNDINGS = 16


def frictionless_arm(**options) -> mujoco.MjModel:
    """The shipped arm without damping and dry friction: TwoLinkArm.standard()'s dynamics."""
    model = dm.scaled(dm.arm(), damping=0.0, frictionloss=0.0)
    for name, value in options.items():
        setattr(model.opt, name, value)
    return model


def closed_form_arm() -> dsmc.TwoLinkArm:
    """TwoLinkArm.standard() without its disturbance torque."""
    return dsmc.TwoLinkArm(disturbance=dsmc.ArmDisturbance(amplitude1=0.0, amplitude2=0.0))


def states(count: int, seed: int = 7) -> np.ndarray:
    """Random states (q, q') of shape (count, 2, 2): angles in [-pi, pi], rates in [-3, 3] rad/s."""
    rng = np.random.default_rng(seed)
    return np.stack([rng.uniform(-math.pi, math.pi, (count, 2)), rng.uniform(-3.0, 3.0, (count, 2))], axis=1)


def f_and_b_tolerance(arm: dsmc.TwoLinkArm, x: np.ndarray, damping=(0.0, 0.0)) -> tuple[float, float]:
    """The largest |f_a - f_b| and |B_a - B_b| (max norm) two correct codes may differ by at x.

    f solves M f = -(C q' + g + D q') and B = M^-1. With M and the right-hand side n each good to
    ROUNDINGS eps of the size of their terms in each code, the perturbation bound of a linear
    solve gives |df| <= |M^-1| (|dM| |f| + |dn|) and |dB| <= |M^-1| |dM| |M^-1| (2-norms), twice
    (one per code), plus the solve's own backward error (of the same order, in the count).
    """
    q, qd = x
    mass = arm.mass_matrix(q)
    inverse_norm = np.linalg.norm(np.linalg.inv(mass), 2)
    terms = np.abs(arm.gravity_torque(q)) + np.abs(arm.coriolis_matrix(q, qd)) @ np.abs(qd) + np.abs(damping) * np.abs(qd)
    f = -np.linalg.solve(mass, arm.coriolis_matrix(q, qd) @ qd + arm.gravity_torque(q) + np.asarray(damping) * qd)
    d_mass = ROUNDINGS * EPS * np.linalg.norm(np.abs(mass), 2)
    d_rhs = ROUNDINGS * EPS * np.linalg.norm(terms)
    return 2 * inverse_norm * (d_mass * np.linalg.norm(f) + d_rhs), 2 * inverse_norm * d_mass * inverse_norm


# --- f and B: MuJoCo's against the closed form --------------------------------------------------


def test_f_and_b_are_the_closed_form_arm():
    arm, model = closed_form_arm(), dm.Model(frictionless_arm())
    worst = []
    for x in states(200):
        f, b = model.f_and_b(x[0], x[1])
        expected = arm.model(0.0, x)
        f_tol, b_tol = f_and_b_tolerance(arm, x)
        assert np.max(np.abs(f - expected.f)) <= f_tol, x
        assert np.max(np.abs(b - expected.b)) <= b_tol, x
        worst.append(np.max(np.abs(f - expected.f)) / f_tol)
    assert max(worst) < 1.0


def test_damping_enters_f_as_minus_m_inverse_d_qdot():
    """The shipped arm's damping D = diag(0.5, 0.3) N m s/rad is a passive force: f = f_arm - M^-1 D q'."""
    arm, model = closed_form_arm(), dm.Model(dm.scaled(dm.arm(), frictionloss=0.0))
    damping = np.array([0.5, 0.3])
    for x in states(50, seed=3):
        f, b = model.f_and_b(x[0], x[1])
        expected = arm.model(0.0, x)
        f_tol, b_tol = f_and_b_tolerance(arm, x, damping)
        assert np.max(np.abs(f - (expected.f - expected.b @ (damping * x[1])))) <= f_tol
        assert np.max(np.abs(b - expected.b)) <= b_tol


def test_f_and_b_are_the_callers_to_change():
    """f_and_b caches its last points: an answer changed in place must not change the next one."""
    model = dm.Model(dm.arm())
    q, qd = [0.3, -0.4], [0.5, 0.1]
    f, b = model.f_and_b(q, qd)
    expected = f.copy(), b.copy()
    f += 1.0
    b[:] = 0.0
    for _ in range(2):  # the point cached, asked again
        again = model.f_and_b(q, qd)
        assert np.array_equal(again[0], expected[0]) and np.array_equal(again[1], expected[1])
        again[0][:] = np.nan
    assert np.array_equal(model.model(0.0, [q, qd]).f, expected[0])


def test_nominal_model_scales_with_mass():
    """Every mass and inertia times 1.25: M times 1.25, gravity and Coriolis torques too, so f is
    unchanged and B = M^-1 is divided by 1.25."""
    x = states(1, seed=11)[0]
    f, b = dm.Model(frictionless_arm()).f_and_b(x[0], x[1])
    f_heavy, b_heavy = dm.Model(dm.scaled(frictionless_arm(), mass=1.25)).f_and_b(x[0], x[1])
    assert np.allclose(f_heavy, f, rtol=1e-13, atol=1e-13)
    assert np.allclose(b_heavy, b / 1.25, rtol=1e-13, atol=1e-13)


def test_acceleration_is_f_plus_b_u():
    model = dm.Model(dm.arm())
    x, u = states(1, seed=5)[0], np.array([3.0, -1.5])
    f, b = model.f_and_b(x[0], x[1])
    assert np.allclose(model.acceleration(0.0, x, u), f + b @ u, rtol=1e-14, atol=1e-14)


# --- the partials -------------------------------------------------------------------------------


def second_difference(fn, x: np.ndarray, row: int, k: int, step: float) -> np.ndarray:
    """|J(x + H e_k) - 2 J(x) + J(x - H e_k)| / H^2 of the closed-form partial ``fn``: its second
    derivative, i.e. the third derivative of f or B that the central difference truncates."""
    plus, minus = x.copy(), x.copy()
    plus[row, k] += step
    minus[row, k] -= step
    return np.abs(fn(plus) - 2 * fn(x) + fn(minus)) / step**2


def test_partials_match_the_closed_form_within_the_central_difference_error():
    """Each partial of the MuJoCo model is a central difference D(h) with h = cbrt(eps) max(1, |v|).
    Its error is h^2 |g'''| / 6 (g''' from the closed form's own partials, differenced) plus
    |dg| / h, dg the evaluation error of f or B bounded above; the test allows twice that sum
    for the two estimates."""
    arm, model = closed_form_arm(), dm.Model(frictionless_arm())
    h_rel = dsmc.modeling.CENTRAL_STEP
    ratios = []
    for x in states(40, seed=13):
        got, expected = model.model(0.0, x), arm.model(0.0, x)
        f_tol, b_tol = f_and_b_tolerance(arm, x)
        for row, name, value_tol in ((0, "df_dx1", f_tol), (1, "df_dx2", f_tol)):
            for k in range(2):
                h = h_rel * max(1.0, abs(x[row, k]))
                third = second_difference(lambda y: getattr(arm.model(0.0, y), name)[:, k], x, row, k, 1e-3)
                tol = 2 * (h * h * third / 6 + value_tol / h)
                error = np.abs(getattr(got, name)[:, k] - getattr(expected, name)[:, k])
                assert np.all(error <= tol), (name, k, x, error, tol)
                ratios.append(np.max(error / tol))
        for k in range(2):
            h = h_rel * max(1.0, abs(x[0, k]))
            third = second_difference(lambda y: np.asarray(arm.model(0.0, y).db_dx1)[k], x, 0, k, 1e-3)
            tol = 2 * (h * h * third / 6 + b_tol / h)
            error = np.abs(np.asarray(got.db_dx1)[k] - np.asarray(expected.db_dx1)[k])
            assert np.all(error <= tol), ("db_dx1", k, x, error, tol)
        # B depends on q only and MuJoCo is time-invariant: these differences vanish exactly.
        assert np.all(np.asarray(got.db_dx2) == 0.0) and np.all(np.asarray(got.db_dt) == 0.0)
        assert np.all(np.asarray(got.df_dt) == 0.0)
    assert max(ratios) < 1.0


def five_point(fn, x: np.ndarray, row: int, k: int, step: float) -> np.ndarray:
    """The fourth-order difference (-g(2H) + 8 g(H) - 8 g(-H) + g(-2H)) / (12 H): independent of
    the Model's stencil (another step, another formula); error H^4 |g^(5)| / 30 + 3 |dg| / (2 H)."""
    def at(offset: float) -> np.ndarray:
        y = x.copy()
        y[row, k] += offset
        return fn(y)

    return (-at(2 * step) + 8 * at(step) - 8 * at(-step) + at(-2 * step)) / (12 * step)


def test_partials_of_the_shipped_arm_match_an_independent_difference():
    """With damping (so df/dq' has a passive part), against a five-point difference of f and B at
    H = 1e-3: its own error is about 1e-12 (H^4 g^(5) / 30 ~ 3e-14 |g|, rounding 3 eps |g| / 2 H ~
    3e-13 |g|), so a difference above 1e-8 (1 + |partial|) would be the Model's. The stated
    accuracy of the Model's partials is that: 1e-8 relative, on a scale of 1."""
    model = dm.Model(dm.scaled(dm.arm(), frictionloss=0.0))
    worst = 0.0
    for x in states(20, seed=17):
        got = model.model(0.0, x)
        for k in range(2):
            checks = (
                (got.df_dx1[:, k], five_point(lambda y: model.f_and_b(y[0], y[1])[0], x, 0, k, 1e-3)),
                (got.df_dx2[:, k], five_point(lambda y: model.f_and_b(y[0], y[1])[0], x, 1, k, 1e-3)),
                (np.asarray(got.db_dx1)[k], five_point(lambda y: model.f_and_b(y[0], y[1])[1], x, 0, k, 1e-3)),
            )
            for value, reference in checks:
                worst = max(worst, float(np.max(np.abs(value - reference) / (1.0 + np.abs(reference)))))
    assert worst < 1e-8, worst


def test_the_controller_steps_on_the_mujoco_model():
    model = dm.Model(dm.arm())
    controller = dsmc.Controller(channels=2)
    x = states(1, seed=19)[0]
    out = controller.step(0.0, x, [dsmc.Sine(0.5), dsmc.Sine(0.3)], model, 1e-3)
    assert np.all(np.isfinite(out.u)) and out.u.shape == (2,)


# --- the plant ----------------------------------------------------------------------------------


def test_plant_matches_an_independent_rk4_of_the_closed_form():
    """MuJoCo's RK4 at 0.5 ms and the closed-form arm's RK4 (TwoLinkArm.step) at the same step,
    torques held: the same scheme on the same dynamics, so they differ by rounding only, grown
    over the 2,000 steps of 1 s (the arm is not chaotic at these energies on this horizon)."""
    plant = dm.Plant(frictionless_arm(integrator=mujoco.mjtIntegrator.mjINT_RK4))
    arm = closed_form_arm()
    x = np.array([[0.3, -0.4], [0.5, 1.0]])
    u = np.array([12.0, 2.0])
    plant.reset(x[0], x[1])
    plant.hold(u)
    for _ in range(100):
        plant.advance(0.01)  # 20 MuJoCo steps each
        for _ in range(20):
            x = arm.step(x, u, 0.0, 0.0005)
    assert plant.time == pytest.approx(1.0, abs=1e-12)
    assert np.max(np.abs(plant.state - x)) < 1e-9


def test_plant_holds_still_under_the_gravity_torque():
    plant = dm.Plant(dm.arm())
    q = np.array([0.4, -0.9])
    plant.reset(q)
    plant.hold(closed_form_arm().gravity_torque(q))
    plant.advance(0.5)
    assert np.max(np.abs(plant.state[0] - q)) < 1e-10
    assert np.max(np.abs(plant.acceleration)) < 1e-8


def test_plant_applies_the_torque_limits():
    plant = dm.Plant(dm.arm())
    assert np.array_equal(plant.limits, [[-60.0, 60.0], [-30.0, 30.0]])
    plant.reset([0.0, 0.0])
    plant.hold([1e3, -1e3])
    plant.advance(1e-3)
    assert np.array_equal(plant.applied, [60.0, -30.0])


def test_plant_advances_in_whole_mujoco_steps():
    plant = dm.Plant(dm.arm())
    plant.reset([0.1, 0.2])
    assert plant.substeps(2e-3) == 4
    plant.advance(2e-3)
    assert plant.time == pytest.approx(2e-3, abs=1e-15)
    before = plant.state
    with pytest.raises(dsmc.DsmcError, match="whole number of MuJoCo's timestep"):
        plant.advance(7e-4)
    with pytest.raises(dsmc.DsmcError, match="shape"):
        plant.hold([1.0, 2.0, 3.0])
    with pytest.raises(dsmc.DsmcError, match="finite"):
        plant.reset([math.nan, 0.0])
    assert np.array_equal(plant.state, before) and plant.time == pytest.approx(2e-3, abs=1e-15)


def test_bad_selections_are_refused():
    arm = dm.arm()
    with pytest.raises(dsmc.DsmcError, match="no joint named 'wrist'"):
        dm.Model(arm, joints=["shoulder", "wrist"])
    with pytest.raises(dsmc.DsmcError, match="one actuator per joint"):
        dm.Plant(arm, joints=["shoulder", "elbow"], actuators=["shoulder"])
    with pytest.raises(dsmc.DsmcError, match="given twice"):
        dm.Model(arm, joints=["elbow", "elbow"], actuators=[0, 1])
    with pytest.raises(dsmc.DsmcTypeError):
        dm.Model(42)
    with pytest.raises(dsmc.DsmcError, match="cannot load"):
        dm.Model(REPO / "no-such-arm.xml")
    servo = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><joint name="j" type="hinge"/><geom size="0.1" mass="1"/></body></worldbody>'
        '<actuator><position joint="j" kp="10"/></actuator></mujoco>'
    )
    with pytest.raises(dsmc.DsmcError, match="bias force"):
        dm.Model(servo)
    with pytest.raises(dsmc.DsmcTypeError, match=r"not the string 'elbow': \['elbow'\]"):
        dm.Model(arm, joints="elbow", actuators=["elbow"])  # not the joints 'e', 'l', 'b', ...


def test_a_subset_of_joints():
    """One channel, the elbow: the shoulder is at qpos0 (angle 0) and rest, free and unactuated
    by u, so f and B are the elbow's entries of the two-joint arm's f and M^-1 there."""
    arm = closed_form_arm()
    elbow = dm.Model(frictionless_arm(), joints=["elbow"], actuators=["elbow"])
    f, b = elbow.f_and_b([0.7], [1.2])
    full = arm.model(0.0, [[0.0, 0.7], [0.0, 1.2]])
    assert b.shape == (1, 1) and np.allclose(f, [full.f[1]], rtol=1e-12) and np.allclose(b, [[full.b[1, 1]]], rtol=1e-12)


# --- computed torque ------------------------------------------------------------------------------


def test_computed_torque_imposes_its_error_dynamics_on_the_nominal_model():
    """f + B u = r'' - kd e' - kp e: the algebraic identity, at random states."""
    model = dm.Model(dm.arm())
    ct = dm.ComputedTorque((-4.0, -9.0))
    assert (ct.kp, ct.kd) == (36.0, 13.0)
    reference = np.array([[0.2, 0.1, -0.3, 0.0], [0.5, -0.2, 0.4, 0.0]])
    for x in states(20, seed=23):
        u = ct.step(0.0, x, reference, model, 1e-3).u
        e, e_dot = x[0] - reference[:, 0], x[1] - reference[:, 1]
        expected = reference[:, 2] - 13.0 * e_dot - 36.0 * e
        assert np.allclose(model.acceleration(0.0, x, u), expected, rtol=1e-11, atol=1e-11)


def test_computed_torque_tracks_exactly_where_the_model_is_the_truth():
    """Plant and model the same frictionless arm, constant references: e'' + 2 p e' + p^2 e = 0
    with a double pole p = 10 gives e(t) = (e0 + p e0 t) exp(-p t) from rest. Sampling at dt with
    the torque held perturbs that by O(dt), as a delay of dt / 2 would: about p dt / 2 of the
    initial error. Halving dt must halve the deviation (first order: the loop converges to the
    closed form, so nothing but the sampling separates them)."""
    truth = frictionless_arm(integrator=mujoco.mjtIntegrator.mjINT_RK4)
    plant, model = dm.Plant(truth), dm.Model(truth)
    r, q0, p = np.array([0.3, 0.5]), np.array([0.2, 0.6]), 10.0
    deviations = []
    for dt in (2e-3, 1e-3):
        run = dm.simulate(dm.ComputedTorque((-p, -p)), plant, model, list(r), q0, horizon=1.5, dt=dt)
        e0 = q0 - r
        closed = (e0 + p * e0 * run.t[:, None]) * np.exp(-p * run.t[:, None])
        deviations.append(np.max(np.abs(run.e - closed)))
    assert deviations[1] < p * 1e-3 * np.max(np.abs(q0 - r))
    assert 1.7 < deviations[0] / deviations[1] < 2.3, deviations


def test_simulate_leaves_the_controller_passed_in_as_it_was():
    plant, model = dm.Plant(dm.arm()), dm.Model(dm.arm())
    controller = dsmc.Controller(channels=2, u0=[20.0, 5.0])
    run = dm.simulate(controller, plant, model, [0.2, 0.5], [0.2, 0.5], horizon=0.1, dt=1e-3)
    assert np.array_equal(controller.u, [20.0, 5.0]) and np.array_equal(run.controller.u, run.u[-1])
    assert run.controller is not controller


def test_simulate_refuses_bad_settings():
    plant, model = dm.Plant(dm.arm()), dm.Model(dm.arm())
    ct = dm.ComputedTorque((-10.0, -10.0))
    with pytest.raises(dsmc.DsmcError, match="whole number"):
        dm.simulate(ct, plant, model, [0.0, 0.0], [0.0, 0.0], horizon=1.0, dt=1.2e-3)
    with pytest.raises(dsmc.DsmcError, match="horizon"):
        dm.simulate(ct, plant, model, [0.0, 0.0], [0.0, 0.0], horizon=-1.0, dt=1e-3)
    with pytest.raises(dsmc.DsmcTypeError, match="reference"):
        dm.simulate(ct, plant, model, [0.0], [0.0, 0.0], horizon=1.0, dt=1e-3)
    with pytest.raises(dsmc.DsmcError, match="poles"):
        dm.ComputedTorque((-1.0, 2.0))
    for poles in ("ab", None, (-1.0 + 1j, -1.0 - 1j), (-1.0, "x")):  # each a DsmcError, not float()'s
        with pytest.raises(dsmc.DsmcError, match="poles must be two finite numbers"):
            dm.ComputedTorque(poles)
    with pytest.raises(dsmc.DsmcError, match="output_limit"):
        dm.ComputedTorque((-1.0, -2.0), output_limit="x")
    for period in (math.nan, math.inf, -math.inf):
        with pytest.raises(dsmc.DsmcError, match="whole number of MuJoCo's timestep"):
            plant.substeps(period)
    plant.reset([0.3, 0.4])
    before = plant.state
    with pytest.raises(dsmc.DsmcError, match="more than this machine can record"):
        dm.simulate(ct, plant, model, [0.0, 0.0], [0.0, 0.0], horizon=1e15, dt=1e-3)
    assert np.array_equal(plant.state, before)  # refused before the plant was reset
    with pytest.raises(dsmc.DsmcTypeError, match="control period"):
        plant.substeps(None)
    with pytest.raises(dsmc.DsmcError, match="mass must be"):
        dm.scaled(dm.arm(), mass=0.0)
    with pytest.raises(dsmc.DsmcError, match="frictionloss must be"):
        dm.scaled(dm.arm(), frictionloss=math.nan)


# --- the study ------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("mujoco")
    result = cli("mujoco", "--out", str(out))
    return out, result, json.loads((out / "mujoco.json").read_text())


def test_study_dsmc_beats_computed_torque(study):
    """The issue's claim: on each joint dsmc's error after 2 s at most 0.25 x computed torque's,
    at no more than 2 x its total variation of u."""
    _, _, summary = study
    dsmc_row, ct_row = summary["dsmc"], summary["computed_torque"]
    for j in range(2):
        assert dsmc_row["max_abs_error_after_2s"][j] <= 0.25 * ct_row["max_abs_error_after_2s"][j]
        assert dsmc_row["total_variation_u"][j] <= 2.0 * ct_row["total_variation_u"][j]
    # Computed torque's error is the model error's, not a failure: below 0.1 rad, above 1 mrad.
    assert all(1e-3 < e < 0.1 for e in ct_row["max_abs_error_after_2s"])


def test_study_writes_its_figure_and_settings(study):
    out, result, summary = study
    assert summary["joints"] == ["shoulder", "elbow"]
    assert summary["settings"] == {"horizon": 10.0, "dt": 1e-3, "pole": -10.0, "mass_scale": 1.25, "acceleration": "measured",
        "friction_scale": 1.0,
    }
    assert summary["samples"] == 10001
    assert summary["fixed"]["torque_limits"] == [[-60.0, 60.0], [-30.0, 30.0]]
    width, height = png_size(out / "mujoco.png")
    assert (width, height) == (1650, 975) and (out / "mujoco.png").stat().st_size > 50_000
    assert str(out / "mujoco.json") in result.stdout and "computed_torque: max |e| after 2 s" in result.stdout


def test_study_refuses_a_short_horizon(tmp_path):
    result = cli("mujoco", "--out", str(tmp_path), "--horizon", "1.5", check=False)
    assert result.returncode == 1 and "horizon must be" in result.stderr and "Traceback" not in result.stderr


# --- shipping -------------------------------------------------------------------------------------


def test_the_arm_ships_with_the_package():
    assert dm.arm_path().is_file() and dm.arm_path().name == "arm.xml"
    if os.environ.get("DSMC_EXPECT_WHEEL"):
        files = {str(f) for f in metadata.distribution("dsmc").files or ()}
        assert "dsmc/mujoco/arm.xml" in files


# --- the Gymnasium example --------------------------------------------------------------------------


def test_the_gymnasium_example_tracks():
    pytest.importorskip("gymnasium.envs.mujoco")  # gymnasium[mujoco], in the test extra
    result = subprocess.run(
        [sys.executable, str(REPO / "examples" / "gymnasium_reacher.py"), "--seconds", "4"],
        capture_output=True, text=True, timeout=300, check=True,
    )
    errors = [float(v) for v in result.stdout.split("max |e| after 2 s:")[1].split("rad")[0].split(",")]
    assert len(errors) == 2 and max(errors) < 2e-3, result.stdout


def test_a_model_is_a_plant_simulate_integrates():
    """Model.acceleration is f + B u, so the nominal model is also a plant for dsmc's own RK4
    loop; with model = truth the controller tracks to the integrator's accuracy."""
    model = dm.Model(dm.arm())
    reference = [dsmc.Sine(0.5), dsmc.Sine(0.3, offset=0.4)]
    sim = dsmc.simulate(dsmc.Controller(channels=2), model, reference, [[0.0, 0.4], [0.0, 0.0]], horizon=3.0, dt=1e-3)
    assert np.max(np.abs(sim.e[-1])) < 1e-6
