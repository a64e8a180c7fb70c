"""The N-channel Controller from Python: N = 1 is the scalar controller exactly, decoupled channels
are independent scalar runs, the solve with a coupled B is right, and the API's shapes, defaults
and hand-over of arrays."""

from __future__ import annotations

import ast
import threading
import time

import numpy as np
import pytest

import dsmc
from conftest import X0

PENDULUM = dsmc.InvertedPendulum()
SINE = dsmc.Sine.paper()

#: Signals of Simulation, each with a channel axis in an N-channel run.
SIGNALS = ("u", "u_dot", "u_dot_equivalent", "u_dot_reaching", "u_dot_switching", "e", "e_dot", "acceleration",
           "s", "s_dot", "sigma", "chi_hat", "chi_hat_dot", "saturated")


class DelegatingPendulums:
    """A Python N-channel plant that asks the built-in pendulum channel by channel: the scalar
    numbers through the Python multi-plant path."""

    def __init__(self, n: int):
        self.n, self.calls = n, 0

    def model(self, t, x):
        self.calls += 1
        models = [PENDULUM.model(t, (x[0][i], x[1][i])) for i in range(self.n)]
        diagonal = lambda name: np.diag([getattr(m, name) for m in models])  # noqa: E731
        slices = lambda name: [np.diag([getattr(m, name) if i == k else 0.0 for i, m in enumerate(models)])  # noqa: E731
                               for k in range(self.n)]
        return dsmc.MultiModel(
            f=[m.f for m in models], b=diagonal("b"), df_dx1=diagonal("df_dx1"), df_dx2=diagonal("df_dx2"),
            df_dt=[m.df_dt for m in models], db_dx1=slices("db_dx1"), db_dx2=slices("db_dx2"), db_dt=diagonal("db_dt"),
        )

    def acceleration(self, t, x, u):
        return [PENDULUM.acceleration(t, (x[0][i], x[1][i]), u[i]) for i in range(self.n)]


def assert_channel_is_scalar_run(multi: dsmc.Simulation, j: int, scalar: dsmc.Simulation) -> None:
    """Channel j of `multi` equals the scalar run bit for bit, in every signal."""
    np.testing.assert_array_equal(multi.t, scalar.t)
    np.testing.assert_array_equal(multi.x1[:, j], scalar.x[:, 0], err_msg="x1")
    np.testing.assert_array_equal(multi.x2[:, j], scalar.x[:, 1], err_msg="x2")
    for name in SIGNALS:
        np.testing.assert_array_equal(getattr(multi, name)[:, j], getattr(scalar, name), err_msg=name)
    np.testing.assert_array_equal(multi.reference[:, j, :], scalar.reference, err_msg="reference")
    np.testing.assert_array_equal(multi.terminal[:, j, :], scalar.terminal, err_msg="terminal")


def scalar_run(x0=X0, controller=None, **kwargs) -> dsmc.Simulation:
    return dsmc.simulate(controller or dsmc.Controller(), PENDULUM, SINE, x0, horizon=10.0, dt=1e-3, **kwargs)


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
@pytest.mark.parametrize("acceleration", ["measured", "nominal"])
@pytest.mark.parametrize("plant", ["built-in", "python"])
def test_one_channel_is_the_scalar_pendulum_run_exactly(mode, acceleration, plant):
    pendulums = dsmc.DecoupledPendulums([PENDULUM]) if plant == "built-in" else DelegatingPendulums(1)
    controller = dsmc.Controller(dsmc.Gains.paper(), channels=1)
    multi = dsmc.simulate(controller, pendulums, [SINE], [[X0[0]], [X0[1]]], horizon=10.0, dt=1e-3,
                                mode=mode, acceleration=acceleration)
    scalar_controller = dsmc.Controller()
    scalar = scalar_run(controller=scalar_controller, mode=mode, acceleration=acceleration)
    assert multi.channels == 1 and len(multi) == len(scalar) == 10001
    assert_channel_is_scalar_run(multi, 0, scalar)
    # Both runs end in the same state, the controllers passed in left as they were.
    assert multi.controller.state == [scalar.controller.state]
    assert multi.controller.elapsed == scalar.controller.elapsed == 1.0  # held at T
    assert controller.state == [dsmc.Controller().state] and controller.elapsed is None
    assert scalar_controller == dsmc.Controller()
    assert multi.channels == multi.controller.channels == 1


def test_one_channel_steps_are_the_scalar_steps():
    multi, scalar = dsmc.Controller(channels=1), dsmc.Controller()
    x, dt = np.array(X0), 1e-3
    for k in range(300):
        t = k * dt
        a = PENDULUM.acceleration(t, x, scalar.u)
        one = multi.step(t, x.reshape(2, 1), SINE, dsmc.DecoupledPendulums([PENDULUM]), dt, acceleration=[a])
        ref = scalar.step(t, x, SINE, PENDULUM, dt, acceleration=a)
        assert one[0].as_dict() == ref.as_dict(), t
        assert {k: v[0] for k, v in one.as_dict().items()} == ref.as_dict()
        x = PENDULUM.step(x, ref.u, t, dt)
    assert multi.state == [scalar.state]


def test_two_identical_decoupled_channels_are_two_scalar_runs():
    pendulums = dsmc.DecoupledPendulums([PENDULUM, PENDULUM])
    x0 = [[X0[0], 0.2], [X0[1], 0.3]]  # channel 1 starts elsewhere
    multi = dsmc.simulate(dsmc.Controller(channels=2), pendulums, SINE, x0, horizon=10.0, dt=1e-3)
    assert_channel_is_scalar_run(multi, 0, scalar_run())
    assert_channel_is_scalar_run(multi, 1, scalar_run((0.2, 0.3)))
    same = dsmc.simulate(dsmc.Controller(channels=2), pendulums, SINE, [[0.5, 0.5], [-1.0, -1.0]],
                               horizon=10.0, dt=1e-3)
    np.testing.assert_array_equal(same.x1[:, 0], same.x1[:, 1])
    np.testing.assert_array_equal(same.u[:, 0], same.u[:, 1])


def test_per_channel_settings_are_each_channels_scalar_run():
    """Gains, T and psi per channel (lists), sampled mode: each channel is its own scalar run."""
    other = dsmc.Gains(kd=2.0, g2=1.2)
    controller = dsmc.Controller([dsmc.Gains.paper(), other], terminal_time=[1.0, 2.0], psi=(4.5, 3.0))
    assert controller.channels == 2 and controller.gains == [dsmc.Gains.paper(), other]
    assert controller.terminal_time == [1.0, 2.0] and controller.channel(1).psi == 3.0
    multi = dsmc.simulate(controller, dsmc.DecoupledPendulums([PENDULUM] * 2), [SINE, SINE],
                                np.array([[0.5, 0.2], [-1.0, 0.3]]), horizon=10.0, dt=1e-3, mode="sampled")
    assert_channel_is_scalar_run(multi, 0, scalar_run(mode="sampled"))
    second = dsmc.Controller(other, terminal_time=2.0, psi=3.0)
    assert_channel_is_scalar_run(multi, 1, scalar_run((0.2, 0.3), controller=second, mode="sampled"))


def test_shared_and_per_channel_arguments_give_the_same_controller():
    shared = dsmc.Controller(dsmc.Gains.paper(), channels=3, psi=2.0, output_limit=50.0)
    listed = dsmc.Controller([dsmc.Gains.paper()] * 3, psi=[2.0, 2.0, 2.0], output_limit=np.array([50.0] * 3))
    for c in (shared, listed):
        assert c.channels == 3 and [c.channel(i).psi for i in range(3)] == [2.0] * 3
        assert c.channel(-1).output_limit == 50.0
    pendulums = dsmc.DecoupledPendulums([PENDULUM] * 3)
    x0 = [[0.5, 0.1, -0.2], [-1.0, 0.0, 0.4]]
    runs = [dsmc.simulate(c, pendulums, SINE, x0, horizon=2.0, dt=1e-3) for c in (shared, listed)]
    np.testing.assert_array_equal(runs[0].u, runs[1].u)
    # An entry None is Controller's default for that channel (the recommended bound, 19.68).
    mixed = dsmc.Controller(channels=2, chi_hat_max=[None, 5.0], switching=["saturation", "sign"])
    assert (mixed.channel(0).chi_hat_max, mixed.channel(1).chi_hat_max) == (dsmc.Controller().chi_hat_max, 5.0)
    assert mixed.channel(0) == dsmc.Controller()
    assert (mixed.channel(0).switching, mixed.channel(1).switching) == ("saturation", "sign")


def test_coupled_solve_satisfies_b_u_dot_equals_minus_w():
    """With the acceleration measured, sigma and so the braces w of the reaching and switching
    terms do not depend on B; with B = I the law gives u' = -w, so a coupled B must give
    B u' = -w (with and without row pivoting)."""
    f = [0.3, -0.2]
    x, a, reference = [[0.5, 0.1], [-1.0, 0.0]], [0.3, -0.2], [SINE.at(0.0)] * 2

    def second_step(b):
        c = dsmc.Controller(channels=2)
        c.step(0.0, x, reference, dsmc.MultiModel(f=f, b=np.eye(2)), 1e-3, acceleration=a)
        return c.step(1e-3, x, reference, dsmc.MultiModel(f=f, b=b), 1e-3, acceleration=a)

    identity = second_step(np.eye(2))
    minus_w = identity.u_dot_reaching + identity.u_dot_switching
    assert np.linalg.norm(minus_w) > 1e-3
    for b in (np.array([[1.4, 0.3], [-0.2, 1.1]]), np.array([[0.1, 0.9], [1.3, -0.4]])):
        out = second_step(b)
        u_dot = out.u_dot_reaching + out.u_dot_switching
        assert np.linalg.norm(b @ u_dot - minus_w) < 1e-12 * np.linalg.norm(minus_w)
        np.testing.assert_allclose(u_dot, np.linalg.solve(b, minus_w), rtol=1e-12)


def test_a_python_arm_plant_gives_the_built_in_arms_bits():
    arm = dsmc.TwoLinkArm()

    class PythonArm:
        def model(self, t, x):
            return arm.model(t, x)

        def acceleration(self, t, x, u):
            return arm.acceleration(t, x, u)

    reference = [dsmc.Sine(0.5), dsmc.Sine(0.3, omega=1.5, offset=0.4)]
    x0 = [[0.2, 0.6], [0.0, 0.0]]
    runs = [dsmc.simulate(dsmc.Controller(channels=2, psi=50.0), plant, reference, x0, horizon=2.0,
                                dt=1e-3) for plant in (arm, PythonArm())]
    for name in ("x1", "x2", *SIGNALS, "reference", "terminal"):
        np.testing.assert_array_equal(getattr(runs[0], name), getattr(runs[1], name), err_msg=name)
    assert isinstance(arm, dsmc.MultiPlant) and isinstance(PythonArm(), dsmc.MultiPlant)


def test_callable_and_constant_references():
    pendulums = dsmc.DecoupledPendulums([PENDULUM, PENDULUM])
    x0 = [[0.5, 0.1], [-1.0, 0.0]]
    native = dsmc.simulate(dsmc.Controller(channels=2), pendulums, [SINE, 0.1], x0, horizon=3.0, dt=1e-3)
    python = dsmc.simulate(dsmc.Controller(channels=2), pendulums, [SINE.at, lambda t: (0.1, 0, 0, 0)], x0,
                                 horizon=3.0, dt=1e-3)
    np.testing.assert_array_equal(native.u, python.u)
    np.testing.assert_array_equal(native.reference[:, 1, :], np.tile([0.1, 0.0, 0.0, 0.0], (len(native), 1)))


def test_multi_simulation_arrays_are_handed_over():
    arm = dsmc.TwoLinkArm()
    sim = dsmc.simulate(dsmc.Controller(channels=2), arm, 0.3, [[0.3, 0.3], [0.0, 0.0]], horizon=1.0,
                              dt=1e-3)
    n = 1001
    assert len(sim) == n and sim.channels == 2 and repr(sim) == f"Simulation({n} samples, 2 channels)"
    assert sim.t.shape == (n,)
    for name in SIGNALS:
        array = getattr(sim, name)
        assert array.shape == (n, 2) and array.flags.c_contiguous, name
        assert array.dtype == (np.bool_ if name == "saturated" else np.float64), name
    assert sim.reference.shape == sim.terminal.shape == (n, 2, 4) and sim.x.shape == (n, 2, 2)
    assert sim.x.flags.c_contiguous and sim.x1.base is sim.x and sim.x2.base is sim.x  # views, no copy
    np.testing.assert_array_equal(np.stack([sim.x1, sim.x2], axis=1), sim.x)
    assert sim.x is sim.x and sim.u is sim.u  # handed over once, not copied per access
    np.testing.assert_array_equal(sim.e, sim.x1 - sim.reference[:, :, 0])
    np.testing.assert_array_equal(sim.sigma[0], [0.0, 0.0])  # l(t) starts at the initial errors


def test_multi_step_output_and_controller_state():
    c = dsmc.Controller(channels=2, u0=[1.0, -2.0])
    assert (c.channels, c.elapsed) == (2, None)
    np.testing.assert_array_equal(c.u, [1.0, -2.0])
    arm = dsmc.TwoLinkArm()
    out = c.step(0.0, [[0.2, 0.6], [0.0, 0.0]], [dsmc.Sine(0.5), [0.4, 0.0, 0.0, 0.0]], arm, 1e-3)
    assert len(out) == 2 and out.u.shape == (2,) and out.saturated.dtype == np.bool_
    np.testing.assert_array_equal(out.e, [0.2 - 0.0, 0.6 - 0.4])
    assert set(out.as_dict()) == set(out[0].as_dict())
    assert out[1].e == out[-1].e == 0.6 - 0.4 and isinstance(out[0], dsmc.StepOutput)
    with pytest.raises(IndexError):
        out[2]
    np.testing.assert_array_equal(c.u, out.u)
    assert c.elapsed == 1e-3 and [s.u for s in c.state] == list(out.u)
    twin = c.copy()
    c.step(1e-3, [[0.2, 0.6], [0.0, 0.0]], [dsmc.Sine(0.5), 0.4], arm, 1e-3)
    assert twin.state != c.state and (twin.elapsed, c.elapsed) == (1e-3, 2e-3)
    # retarget and start_from: the next step fits new terminal functions (sigma = 0 there).
    retargeted = c.copy()
    retargeted.retarget()
    assert retargeted.elapsed is None and retargeted.state == c.state
    assert np.all(retargeted.step(2e-3, [[0.25, 0.5], [0.1, 0.0]], [0.3, 0.5], arm, 1e-3).sigma == 0.0)
    started = c.copy()
    started.start_from([3.0, -1.0])
    assert started.elapsed is None and list(started.u) == [3.0, -1.0] and list(started.chi_hat) == [0.0, 0.0]
    with pytest.raises(dsmc.DsmcError, match="u"):
        started.start_from([np.nan, 0.0])
    assert list(started.u) == [3.0, -1.0]
    c.reset()
    assert c.elapsed is None and c.state == dsmc.Controller(channels=2, u0=[1.0, -2.0]).state
    assert "Controller(channels=2" in repr(c) and "elapsed=None" in repr(c) and "StepOutput(u=" in repr(out)


def test_simulate_multi_leaves_the_controller_and_returns_the_run_s():
    arm = dsmc.TwoLinkArm()
    reference = [dsmc.Sine(0.5), dsmc.Sine(0.3, omega=1.5, offset=0.4)]
    controller = dsmc.Controller(channels=2, psi=50.0)
    sim = dsmc.simulate(controller, arm, reference, [[0.2, 0.6], [0.0, 0.0]], horizon=0.5, dt=1e-3)
    assert controller.elapsed is None and controller.state == dsmc.Controller(channels=2, psi=50.0).state
    assert isinstance(sim.controller, dsmc.Controller) and sim.controller.elapsed == pytest.approx(0.5)
    np.testing.assert_array_equal(sim.controller.u, sim.u[-1])
    assert sim.settings == {
        "mode": "continuous", "plant_substeps": None, "dt": 1e-3, "horizon": 0.5, "t0": 0.0, "acceleration": "measured",
        "plant": repr(arm), "reference": repr(reference), "controller": repr(controller), "noise": None,
        "estimator": None, "actuator": None,
    }


def test_multi_model_fields():
    m = dsmc.MultiModel(f=[1.0, 2.0], b=[[1.0, 0.5], [0.0, 2.0]], db_dx1=np.ones((2, 2, 2)))
    assert m.channels == 2 and m.f.shape == (2,) and m.b.shape == (2, 2) and m.db_dx1.shape == (2, 2, 2)
    np.testing.assert_array_equal(m.b, [[1.0, 0.5], [0.0, 2.0]])  # row i, column j
    np.testing.assert_array_equal(m.df_dx1, np.zeros((2, 2)))
    np.testing.assert_array_equal(m.nominal_acceleration([1.0, 1.0]), [2.5, 4.0])
    assert m == dsmc.MultiModel(f=(1.0, 2.0), b=np.array([[1.0, 0.5], [0.0, 2.0]]), db_dx1=np.ones((2, 2, 2)))
    assert dsmc.MultiModel(f=[1.0], b=[[2.0]]).channels == 1


def test_the_arm_model_is_its_equations():
    """The model through Python: B = M^-1, f = -M^-1 (C q' + g), and the true acceleration adds
    M^-1 tau_d; a standing arm held by g(q) stays still."""
    arm = dsmc.TwoLinkArm()
    assert arm == dsmc.TwoLinkArm.standard() and arm.channels == 2
    assert (arm.mass1, arm.length1, arm.com1, arm.inertia1, arm.gravity) == (1.0, 1.0, 0.5, 1.0 / 12.0, 9.81)
    assert arm.disturbance == dsmc.ArmDisturbance.standard()
    q, qd, tau, t = np.array([0.3, -0.8]), np.array([0.4, -1.1]), np.array([2.0, -1.0]), 0.7
    m = arm.model(t, [q, qd])
    mass = arm.mass_matrix(q)
    np.testing.assert_allclose(m.b @ mass, np.eye(2), atol=1e-14)
    bias = arm.coriolis_matrix(q, qd) @ qd + arm.gravity_torque(q)
    np.testing.assert_allclose(m.f, -np.linalg.solve(mass, bias), rtol=1e-13)
    tau_d = arm.disturbance.torque(t, qd)
    np.testing.assert_allclose(arm.acceleration(t, [q, qd], tau), m.f + m.b @ (tau + tau_d), rtol=1e-13)
    still = dsmc.TwoLinkArm(disturbance=dsmc.ArmDisturbance.none())
    assert np.abs(still.acceleration(0.0, [q, [0.0, 0.0]], still.gravity_torque(q))).max() < 1e-12
    # A uniform rod by default; the keywords override.
    heavy = dsmc.TwoLinkArm(mass2=2.0, length2=0.5, com1=0.4)
    assert (heavy.com2, heavy.inertia2, heavy.com1, heavy.inertia1) == (0.25, 2.0 * 0.25 / 12.0, 0.4, 1.0 / 12.0)
    assert eval(repr(heavy), {"TwoLinkArm": dsmc.TwoLinkArm, "ArmDisturbance": dsmc.ArmDisturbance}) == heavy


def test_the_arm_step_conserves_energy_without_input():
    """RK4 of the free arm (no torque, no disturbance, no friction): energy drifts by O(dt^4)."""
    arm = dsmc.TwoLinkArm(disturbance=dsmc.ArmDisturbance.none())
    x = np.array([[0.3, -0.8], [0.5, 1.0]])
    e0 = arm.energy(*x)
    for k in range(2000):
        x = arm.step(x, [0.0, 0.0], k * 1e-3, 1e-3)
    assert x.shape == (2, 2) and abs(arm.energy(*x) - e0) < 1e-9 * max(1.0, abs(e0))


def test_simulate_multi_releases_the_gil_on_the_arm():
    """As for simulate: the main thread keeps running Python while the arm's loop runs."""
    result = {}

    def work():
        start = time.perf_counter()
        result["sim"] = dsmc.simulate(dsmc.Controller(channels=2, psi=50.0), dsmc.TwoLinkArm(),
                                            [dsmc.Sine(0.5), dsmc.Sine(0.3, omega=1.5, offset=0.4)],
                                            [[0.2, 0.6], [0.0, 0.0]], horizon=40.0, dt=1e-4)
        result["duration"] = time.perf_counter() - start

    thread = threading.Thread(target=work)
    thread.start()
    longest_pause, last = 0.0, time.perf_counter()
    while thread.is_alive():
        now = time.perf_counter()
        longest_pause, last = max(longest_pause, now - last), now
    thread.join()
    assert len(result["sim"]) == 400001
    assert result["duration"] > 0.05
    assert longest_pause < 0.5 * result["duration"]
