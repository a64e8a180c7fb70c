"""Every error path: the right exception with a message naming the culprit, and afterwards the
controller is exactly as it was and still works."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import dsmc
from conftest import X0

PENDULUM = dsmc.InvertedPendulum()
SINE = dsmc.Sine.paper()
DT = 1e-3


def started_controller(steps: int = 50) -> dsmc.Controller:
    """A controller part-way through the paper's loop (sampled), so its state is not initial."""
    controller = dsmc.Controller()
    dsmc.simulate(controller, PENDULUM, SINE, X0, horizon=steps * DT, dt=DT, mode="sampled")
    return controller


def snapshot(controller: dsmc.Controller):
    return controller.state, controller.t0


def next_step(controller: dsmc.Controller):
    """A valid step after the started controller's last sample (t = 50 dt)."""
    return controller.step(51 * DT, [0.45, -0.9], SINE, PENDULUM, DT).as_dict()


def assert_unchanged_and_working(controller: dsmc.Controller, before) -> None:
    assert snapshot(controller) == before
    twin = started_controller()
    assert snapshot(twin) == before
    assert next_step(controller) == next_step(twin)


BAD_STEPS = {
    "NaN x1": (dict(x=[math.nan, -1.0]), dsmc.DsmcError, "x1 is not finite"),
    "inf x2": (dict(x=[0.5, math.inf]), dsmc.DsmcError, "x2 is not finite"),
    "NaN t": (dict(t=math.nan), dsmc.DsmcError, "t is not finite"),
    "NaN acceleration": (dict(acceleration=math.nan), dsmc.DsmcError, "acceleration is not finite"),
    "NaN reference": (dict(reference=[math.nan, 0.0, 0.0, 0.0]), dsmc.DsmcError, "reference is not finite"),
    "NaN model": (dict(plant=dsmc.Model(f=math.nan, b=1.0)), dsmc.DsmcError, "model"),
    "dt = 0": (dict(dt=0.0), dsmc.DsmcError, "dt must be > 0"),
    "dt < 0": (dict(dt=-1e-3), dsmc.DsmcError, "dt must be > 0"),
    "NaN dt": (dict(dt=math.nan), dsmc.DsmcError, "dt is not finite"),
    "singular b at x1 = pi/2": (dict(x=[math.pi / 2, 0.0]), dsmc.DsmcError, "singular"),
    "singular b at x1 = -pi/2": (dict(x=[-math.pi / 2, 0.3]), dsmc.DsmcError, "singular"),
    "b = 0 in a Model": (dict(plant=dsmc.Model(f=1.0, b=0.0)), dsmc.DsmcError, "singular"),
    "time before the start": (dict(t=-1.0), dsmc.DsmcError, "before the controller's first step"),
    "x with 3 entries": (dict(x=[0.5, -1.0, 0.0]), ValueError, "x must have 2 entries"),
    "x with 1 entry": (dict(x=np.array([0.5])), ValueError, "x must have 2 entries"),
    "x of shape (1, 2)": (dict(x=np.zeros((1, 2))), ValueError, "x must be 1-D"),
    "x a number": (dict(x=0.5), TypeError, "x must be a sequence"),
    "x of strings": (dict(x=["a", "b"]), TypeError, "x[0] must be a number"),
    "reference with 3 entries": (dict(reference=[0.0, 0.0, 0.0]), ValueError, "reference must have 4 entries"),
    "reference a string": (dict(reference="sine"), TypeError, "reference"),
    "plant without a model": (dict(plant=object()), TypeError, "plant must be"),
    "plant.model returning a tuple": (
        dict(plant=type("P", (), {"model": lambda self, t, x: (1.0, 1.0)})()),
        TypeError,
        "plant.model(t, x) must be a dsmc.Model",
    ),
    "t a string": (dict(t="0"), TypeError, "t"),
}


@pytest.mark.parametrize("case", BAD_STEPS)
def test_bad_step_raises_and_leaves_the_controller_unchanged(case):
    change, exception, message = BAD_STEPS[case]
    controller = started_controller()
    before = snapshot(controller)
    args = dict(t=51 * DT, x=[0.45, -0.9], reference=SINE, plant=PENDULUM, dt=DT)
    args.update(change)
    with pytest.raises(exception, match=re.escape(message)):
        controller.step(**args)
    assert_unchanged_and_working(controller, before)


def test_dsmc_error_is_a_value_error_of_the_package():
    assert issubclass(dsmc.DsmcError, ValueError)
    assert dsmc.DsmcError.__module__ == "dsmc"
    with pytest.raises(ValueError):
        dsmc.Gains(kp=-1.0)


def test_first_step_errors_leave_a_fresh_controller_fresh():
    controller = dsmc.Controller()
    with pytest.raises(dsmc.DsmcError, match="singular"):
        controller.step(0.0, [math.pi / 2, 0.0], SINE, PENDULUM, DT)
    assert controller.t0 is None and controller.state == dsmc.Controller().state
    out = controller.step(0.0, list(X0), SINE, PENDULUM, DT)
    assert out.s == 0.0 and controller.t0 == 0.0


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("kp", 0.0, "kp must be > 0"),
        ("ki", -1.0, "ki must be > 0"),
        ("kd", 0.0, "kd must be > 0"),
        ("g1", -0.5, "g1 must be > 0"),
        ("g2", 0.0, "g2 must be > 0"),
        ("gamma", -1.0, "gamma must be >= 0"),
        ("kappa", -1.0, "kappa must be >= 0"),
        ("eta", 0.0, "eta must lie in"),
        ("eta", 1.0, "eta must lie in"),
        ("kp", math.nan, "kp is not finite"),
        ("ki", math.inf, "ki is not finite"),
    ],
)
def test_invalid_gains_raise(field, value, message):
    with pytest.raises(dsmc.DsmcError, match=message):
        dsmc.Gains(**{field: value})


@pytest.mark.parametrize(
    "kwargs, exception, message",
    [
        (dict(terminal_time=0.0), dsmc.DsmcError, "terminal_time must be > 0"),
        (dict(terminal_time=math.nan), dsmc.DsmcError, "terminal_time is not finite"),
        (dict(phi=0.0), dsmc.DsmcError, "phi must be > 0"),
        (dict(psi=0.0), dsmc.DsmcError, "psi must be > 0"),
        (dict(chi_hat0=-1.0), dsmc.DsmcError, "chi_hat0 must be >= 0"),
        (dict(chi=-1.0), dsmc.DsmcError, "chi must be >= 0"),
        (dict(u0=math.inf), dsmc.DsmcError, "u0 is not finite"),
        (dict(output_limit=0.0), dsmc.DsmcError, "output_limit must be > 0"),
        (dict(u0=2.0, output_limit=1.0), dsmc.DsmcError, "u0"),
        (dict(min_input_gain=0.0), dsmc.DsmcError, "min_input_gain must be > 0"),
        (dict(dead_zone=-0.1), dsmc.DsmcError, "dead_zone must be >= 0"),
        (dict(leakage=-1.0), dsmc.DsmcError, "leakage must be >= 0"),
        (dict(chi_hat_max=0.0), dsmc.DsmcError, "chi_hat_max must be > 0"),
        (dict(chi_hat0=2.0, chi_hat_max=1.0), dsmc.DsmcError, "chi_hat_max - chi_hat0 must be >= 0"),
        (dict(chi=1.0, leakage=0.1), TypeError, "chi .* excludes .*leakage"),
        (dict(switching="bang-bang"), ValueError, "switching must be one of"),
        (dict(switching="sign", phi=0.1), TypeError, "phi applies only"),
        (dict(chi=1.0, psi=2.0), TypeError, "chi .* excludes psi"),
        (dict(chi=1.0, chi_hat0=0.0), TypeError, "chi .* excludes"),
        (dict(gains="paper"), TypeError, "gains"),
    ],
)
def test_invalid_controller_parameters_raise(kwargs, exception, message):
    with pytest.raises(exception, match=message):
        dsmc.Controller(**kwargs)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(cart_mass=0.0), "cart_mass must be > 0"),
        (dict(pole_mass=-0.1), "pole_mass must be >= 0"),
        (dict(half_length=-1.0), "half_length must be > 0"),
        (dict(gravity=math.nan), "gravity is not finite"),
    ],
)
def test_invalid_pendulum_parameters_raise(kwargs, message):
    with pytest.raises(dsmc.DsmcError, match=message):
        dsmc.InvertedPendulum(**kwargs)


def test_invalid_disturbance_and_sine_raise():
    with pytest.raises(dsmc.DsmcError, match="time_freq is not finite"):
        dsmc.Disturbance(time_freq=math.inf)
    with pytest.raises(dsmc.DsmcError, match="omega is not finite"):
        dsmc.Sine(0.5, omega=math.nan)


@pytest.mark.parametrize(
    "x, u, dt, exception, message",
    [
        ([0.5, -1.0], 0.0, 0.0, dsmc.DsmcError, "dt must be > 0"),
        ([math.nan, -1.0], 0.0, 1e-3, dsmc.DsmcError, "x1 is not finite"),
        ([0.5, -1.0], math.inf, 1e-3, dsmc.DsmcError, "u is not finite"),
        ([0.5, -1.0, 2.0], 0.0, 1e-3, ValueError, "x must have 2 entries"),
    ],
)
def test_invalid_pendulum_steps_raise(x, u, dt, exception, message):
    with pytest.raises(exception, match=message):
        PENDULUM.step(x, u, 0.0, dt)


SIMULATE_ERRORS = {
    "dt = 0": (dict(dt=0.0), dsmc.DsmcError, "dt must be > 0"),
    "horizon < 0": (dict(horizon=-1.0), dsmc.DsmcError, "t_final must be > 0"),
    "NaN x0": (dict(x0=[math.nan, 0.0]), dsmc.DsmcError, r"simulation stopped at step 0 \(t = 0.051\d*\): x1 is not finite"),
    "singular start": (dict(x0=[math.pi / 2, 0.0]), dsmc.DsmcError, "singular"),
    "x0 of shape (2, 1)": (dict(x0=np.zeros((2, 1))), ValueError, "x0 must be 1-D"),
    "mode": (dict(mode="discrete"), ValueError, "mode must be one of"),
    "acceleration": (dict(acceleration="estimated"), ValueError, "acceleration must be one of"),
    "substeps in continuous mode": (dict(plant_substeps=2), TypeError, "plant_substeps applies only"),
    "zero substeps": (dict(mode="sampled", plant_substeps=0), dsmc.DsmcError, "plant_substeps must be > 0"),
    "plant": (dict(plant=dsmc.Model(f=0.0, b=1.0)), TypeError, "plant must be an InvertedPendulum or"),
    "reference": (dict(reference=[0.0, 0.0, 0.0, 0.0]), TypeError, "reference must be a Sine"),
}


@pytest.mark.parametrize("case", SIMULATE_ERRORS)
def test_bad_simulation_raises_and_leaves_the_controller_unchanged(case):
    change, exception, message = SIMULATE_ERRORS[case]
    controller = started_controller()
    before = snapshot(controller)
    args = dict(controller=controller, plant=PENDULUM, reference=SINE, x0=[0.45, -0.9], horizon=1.0, dt=DT, t0=51 * DT)
    args.update(change)
    with pytest.raises(exception, match=message):
        dsmc.simulate(**args)
    assert_unchanged_and_working(controller, before)


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
def test_simulation_that_fails_midway_leaves_the_controller_unchanged(mode):
    """Pushed over by a huge constant disturbance, the pendulum passes x1 = pi/2 where b = 0: the
    core stops there, names the step, and the controller keeps its state from before the call."""
    controller = started_controller()
    before = snapshot(controller)
    shove = dsmc.InvertedPendulum(disturbance=dsmc.Disturbance(state_amp=0.0, time_amp=400.0, time_freq=0.0))
    with pytest.raises(dsmc.DsmcError, match=r"simulation stopped at step [1-9]\d* \(t = "):
        dsmc.simulate(controller, shove, SINE, [0.45, -0.9], horizon=2.0, dt=DT, mode=mode, t0=51 * DT)
    assert_unchanged_and_working(controller, before)
