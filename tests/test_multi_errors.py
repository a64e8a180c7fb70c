"""Every error path of the N-channel API: the right exception, a message naming the culprit, and
afterwards the controller exactly as it was and still working."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dsmc

ARM = dsmc.TwoLinkArm()
REFERENCE = [dsmc.Sine(0.5), dsmc.Sine(0.3, omega=1.5, offset=0.4)]
X0 = [[0.2, 0.6], [0.0, 0.0]]
DT = 1e-3
X = [[0.21, 0.59], [0.1, -0.1]]


def started_controller(steps: int = 50) -> dsmc.Controller:
    """An arm controller part-way through the loop (sampled), so its state is not initial: the
    one the run leaves (simulate_multi does not change the controller passed in)."""
    controller = dsmc.Controller(channels=2, psi=50.0)
    return dsmc.simulate(controller, ARM, REFERENCE, X0, horizon=steps * DT, dt=DT, mode="sampled").controller


def snapshot(controller: dsmc.Controller):
    return controller.state, controller.elapsed


def next_step(controller: dsmc.Controller):
    """A valid step after the started controller's last sample (t = 50 dt)."""
    return {k: v.tolist() for k, v in controller.step(51 * DT, X, REFERENCE, ARM, DT).as_dict().items()}


def assert_unchanged_and_working(controller: dsmc.MultiController, before) -> None:
    assert snapshot(controller) == before
    twin = started_controller()
    assert snapshot(twin) == before
    assert next_step(controller) == next_step(twin)


def model(b, f=(0.0, 0.0)):
    return dsmc.MultiModel(f=f, b=b)


BAD_STEPS = {
    "NaN x1": (dict(x=[[math.nan, 0.6], [0.0, 0.0]]), dsmc.DsmcError, "x1 is not finite"),
    "inf x2": (dict(x=[[0.2, 0.6], [0.0, math.inf]]), dsmc.DsmcError, "x2 is not finite"),
    "NaN acceleration": (dict(acceleration=[0.0, math.nan]), dsmc.DsmcError, "acceleration is not finite"),
    "NaN reference": (dict(reference=[[math.nan, 0, 0, 0], REFERENCE[1]]), dsmc.DsmcError, "reference is not finite"),
    "NaN model": (dict(plant=model(np.eye(2), f=(math.nan, 0.0))), dsmc.DsmcError, "model"),
    "dt = 0": (dict(dt=0.0), dsmc.DsmcError, "dt must be > 0"),
    "NaN dt": (dict(dt=math.nan), dsmc.DsmcError, "dt is not finite"),
    "singular B": (dict(plant=model([[1.0, 2.0], [2.0, 4.0]])), dsmc.DsmcError, "singular"),
    "zero B": (dict(plant=model(np.zeros((2, 2)))), dsmc.DsmcError, "singular"),
    "nearly singular B": (dict(plant=model([[1.0, 1.0], [1.0, 1.0 + 1e-12]])), dsmc.DsmcError, "singular"),
    "ill-conditioned B": (dict(plant=model([[1e3, 0.0], [0.0, 1e-5]])), dsmc.DsmcError, "ill-conditioned"),
    "x with 3 rows": (dict(x=[[0.2, 0.6], [0.0, 0.0], [0.0, 0.0]]), dsmc.DsmcError, r"x must have shape \(2, 2\): the positions x1, then the velocities x2, got 3 entries"),
    "x1 with 3 entries": (dict(x=[[0.2, 0.6, 0.1], [0.0, 0.0]]), dsmc.DsmcError, r"x\[0\] must have shape \(2, 2\).*got 3 entries"),
    "x2 with 1 entry": (dict(x=[[0.2, 0.6], [0.0]]), dsmc.DsmcError, r"x\[1\] must have shape \(2, 2\).*got 1 entries"),
    "x of shape (4,)": (dict(x=np.zeros(4)), dsmc.DsmcError, r"x must have shape \(2, 2\).*got an array of shape \[4\]"),
    "x of shape (2, 2, 1)": (dict(x=np.zeros((2, 2, 1))), dsmc.DsmcError, r"got an array of shape \[2, 2, 1\]"),
    "x a number": (dict(x=0.5), dsmc.DsmcTypeError, r"x must be a list, tuple or array of shape \(2, 2\).*not float"),
    "x of strings": (dict(x=[["a", "b"], [0.0, 0.0]]), dsmc.DsmcTypeError, r"x\[0\]\[0\] must be a number, not str"),
    "x of bools": (dict(x=[[True, 0.6], [0.0, 0.0]]), dsmc.DsmcTypeError, r"x\[0\]\[0\] must be a number, not bool"),
    "reference with 3 channels": (dict(reference=[0.0, 0.0, 0.0]), ValueError, "reference must have 2 entries"),
    "reference of 3 values": (dict(reference=[[0.0, 0.0, 0.0], 0.4]), ValueError, r"reference\[0\] must have 4"),
    "reference a string": (dict(reference="sine"), TypeError, "reference"),
    "acceleration with 3 entries": (dict(acceleration=[0.0, 0.0, 0.0]), ValueError, "acceleration must have 2"),
    "plant without a model": (dict(plant=object()), TypeError, "plant must be"),
    "plant.model returning a Model": (
        dict(plant=type("P", (), {"model": lambda self, t, x: dsmc.Model(f=0.0, b=1.0)})()),
        TypeError,
        r"plant.model\(t, x\) must be a dsmc.MultiModel",
    ),
    "a 1-channel model": (dict(plant=dsmc.MultiModel(f=[0.0], b=[[1.0]])), ValueError, "plant has 1 channel"),
    "3 pendulums": (dict(plant=dsmc.DecoupledPendulums([dsmc.InvertedPendulum()] * 3)), ValueError, "has 3 channel"),
}


@pytest.mark.parametrize("case", BAD_STEPS)
def test_bad_step_raises_and_leaves_the_controller_unchanged(case):
    """(A time before the first step is no longer an error: the controller counts its time from
    dt, and t only evaluates the references and the model.)"""
    change, exception, message = BAD_STEPS[case]
    controller = started_controller()
    before = snapshot(controller)
    args = dict(t=51 * DT, x=X, reference=REFERENCE, plant=ARM, dt=DT)
    args.update(change)
    with pytest.raises(exception, match=message):
        controller.step(**args)
    assert_unchanged_and_working(controller, before)


def test_a_nan_time_is_named():
    controller = started_controller()
    before = snapshot(controller)
    with pytest.raises(dsmc.DsmcError, match="t is not finite"):
        controller.step(math.nan, X, REFERENCE, ARM, DT)
    assert_unchanged_and_working(controller, before)


def test_a_well_conditioned_coupled_b_steps():
    controller = started_controller()
    out = controller.step(51 * DT, X, REFERENCE, model([[1.4, 0.3], [-0.2, 1.1]]), DT)
    assert np.all(np.isfinite(out.u))


BAD_CONTROLLERS = {
    "lengths disagree": (dict(psi=[1.0, 2.0], terminal_time=[1.0, 2.0, 3.0]), ValueError, "terminal_time has 3"),
    "channels disagrees": (dict(channels=3, psi=[1.0, 2.0]), ValueError, "psi has 2 entries .* channels = 3"),
    "no channel count": (dict(psi=4.5), TypeError, "give channels=N"),
    "4 channels": (dict(channels=4), ValueError, "dsmc supports 1, 2 or 3 channels"),
    "0 channels": (dict(gains=[]), ValueError, "gains: 0 channels"),
    "psi <= 0 in channel 1": (dict(psi=[4.5, 0.0]), dsmc.DsmcError, r"psi must be > 0 \(channel 1\)"),
    "shared psi <= 0": (dict(channels=2, psi=-1.0), dsmc.DsmcError, r"^psi must be > 0$"),
    "chi with psi": (dict(channels=2, chi=1.0, psi=2.0), dsmc.DsmcTypeError, r"psi applies to an adaptive chi\^, not to a fixed chi"),
    "gain out of range": (dict(channels=2, psi=[4.5, 1e10]), dsmc.DsmcError, r"psi must lie in \[1e-9, 1e9\].*\(channel 1\)"),
    "unknown switching": (dict(channels=2, switching=["saturation", "tanh"]), ValueError, "switching must be one of"),
    "gains not a Gains": (dict(gains=[dsmc.Gains(), "paper"]), TypeError, r"gains\[1\] must be a Gains, not str"),
}


@pytest.mark.parametrize("case", BAD_CONTROLLERS)
def test_bad_controller_arguments(case):
    kwargs, exception, message = BAD_CONTROLLERS[case]
    with pytest.raises(exception, match=message):
        dsmc.Controller(**kwargs)


BAD_MODELS = {
    "f with 4 entries": (dict(f=[0.0] * 4, b=np.eye(4)), ValueError, "f: 4 channels"),
    "b of the wrong shape": (dict(f=[0.0, 0.0], b=np.eye(3)), dsmc.DsmcError, r"b must have shape \(2, 2\), got an array of shape \[3, 3\]"),
    "b 1-D": (dict(f=[0.0, 0.0], b=[1.0, 1.0]), dsmc.DsmcTypeError, r"b\[0\] must be a list, tuple or array of shape \(2, 2\), not float"),
    "db_dx1 2-D": (dict(f=[0.0, 0.0], b=np.eye(2), db_dx1=np.eye(2)), dsmc.DsmcError, r"db_dx1 must have shape \(2, 2, 2\), got an array of shape \[2, 2\]"),
    "df_dt with 3 entries": (dict(f=[0.0, 0.0], b=np.eye(2), df_dt=[0.0] * 3), ValueError, "df_dt must have 2"),
    "f a number": (dict(f=1.0, b=[[1.0]]), TypeError, "f must be a sequence"),
}


@pytest.mark.parametrize("case", BAD_MODELS)
def test_bad_models(case):
    kwargs, exception, message = BAD_MODELS[case]
    with pytest.raises(exception, match=message):
        dsmc.MultiModel(**kwargs)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(mass1=0.0), "mass1 must be > 0"),
        (dict(length2=-1.0), "length2 must be > 0"),
        (dict(com1=math.nan), "com1 is not finite"),
        (dict(inertia2=-0.1), "inertia2 must be >= 0"),
        (dict(gravity=-9.81), "gravity must be >= 0"),
        # A point mass on the elbow axis: M is singular with the arm straight.
        (dict(com2=0.0, inertia2=0.0), "min_determinant"),
    ],
)
def test_bad_arm_parameters(kwargs, message):
    with pytest.raises(dsmc.DsmcError, match=message):
        dsmc.TwoLinkArm(**kwargs)


@pytest.mark.parametrize(
    "kwargs, message",
    [(dict(viscous1=-1.0), "viscous1 must be >= 0"), (dict(frequency2=math.inf), "frequency2 is not finite"),
     (dict(coulomb_width=-0.1), "coulomb_width must be >= 0")],
)
def test_bad_arm_disturbance(kwargs, message):
    with pytest.raises(dsmc.DsmcError, match=message):
        dsmc.ArmDisturbance(**kwargs)


def test_bad_arm_step_and_arrays():
    with pytest.raises(dsmc.DsmcError, match="dt must be > 0"):
        ARM.step(X0, [0.0, 0.0], 0.0, 0.0)
    with pytest.raises(dsmc.DsmcError, match="u is not finite"):
        ARM.step(X0, [math.nan, 0.0], 0.0, DT)
    with pytest.raises(ValueError, match="q must have 2 entries"):
        ARM.mass_matrix([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="u must have 2 entries"):
        ARM.acceleration(0.0, X0, [0.0])


class Failing:
    """The arm from Python, raising from `method` once t passes 0.5 s."""

    def __init__(self, method):
        self.method = method

    def model(self, t, x):
        if self.method == "model" and t > 0.5:
            raise RuntimeError(f"model failed at t = {t}")
        if self.method == "wrong model" and t > 0.5:
            return dsmc.MultiModel(f=[0.0], b=[[1.0]])
        return ARM.model(t, x)

    def acceleration(self, t, x, u):
        if self.method == "acceleration" and t > 0.5:
            raise RuntimeError(f"acceleration failed at t = {t}")
        if self.method == "short" and t > 0.5:
            return [0.0]
        if self.method == "nan" and t > 0.3:
            return [math.nan, 0.0]
        return ARM.acceleration(t, x, u)


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
@pytest.mark.parametrize(
    "method, exception, message",
    [
        ("model", RuntimeError, "model failed at t = 0.5"),
        ("acceleration", RuntimeError, "acceleration failed at t = 0.5"),
        ("wrong model", ValueError, r"plant.model\(t, x\) has 1 channel"),
        ("short", ValueError, r"plant.acceleration\(t, x, u\) must have 2 entries"),
        ("nan", dsmc.DsmcError, "simulation stopped at step 2(49|50)"),  # t > 0.3 s from t0 = 0.051 s
    ],
)
def test_a_python_plant_error_is_raised_again_and_the_controller_kept(mode, method, exception, message):
    controller = started_controller()
    before = snapshot(controller)
    with pytest.raises(exception, match=message):
        dsmc.simulate(controller, Failing(method), REFERENCE, X, horizon=2.0, dt=DT, mode=mode, t0=51 * DT)
    assert_unchanged_and_working(controller, before)


def test_a_python_reference_error_is_raised_again():
    def reference(t):
        if t > 1.0:
            raise KeyError("no reference after 1 s")
        return (0.4, 0.0, 0.0, 0.0)

    controller = dsmc.Controller(channels=2)
    with pytest.raises(KeyError, match="no reference after 1 s"):
        dsmc.simulate(controller, ARM, [REFERENCE[0], reference], X0, horizon=2.0, dt=DT)
    assert controller.elapsed is None and controller.state == dsmc.Controller(channels=2).state
    with pytest.raises(ValueError, match=r"reference\(t\) must have 4 entries"):
        dsmc.simulate(controller, ARM, [REFERENCE[0], lambda t: (0.0,)], X0, horizon=2.0, dt=DT)


BAD_SIMULATIONS = {
    "the arm for 1 channel": (dict(controller=1), ValueError, r"plant \(a TwoLinkArm\) has 2 channel\(s\), the controller 1"),
    "x0 of 3 channels": (dict(x0=[[0.2, 0.6, 0.0], [0.0, 0.0, 0.0]]), dsmc.DsmcError, r"x0\[0\] must have shape \(2, 2\).*got 3 entries"),
    "reference of 1 channel": (dict(reference=[REFERENCE[0]]), ValueError, "reference must have 2 entries"),
    "reference of strings": (dict(reference=["a", "b"]), TypeError, r"reference\[0\] must be a Sine"),
    "unknown mode": (dict(mode="discrete"), ValueError, "mode must be one of"),
    "unknown acceleration": (dict(acceleration="estimated"), ValueError, "acceleration must be one of"),
    "plant_substeps in continuous mode": (dict(plant_substeps=2), TypeError, "plant_substeps applies only"),
    "dt = 0": (dict(dt=0.0), dsmc.DsmcError, "dt must be > 0"),
    "NaN x0": (dict(x0=[[math.nan, 0.6], [0.0, 0.0]]), dsmc.DsmcError, "x0 is not finite"),
    "plant of the wrong kind": (dict(plant=dsmc.InvertedPendulum()), TypeError, "plant must be"),
}


@pytest.mark.parametrize("case", list(BAD_SIMULATIONS))
def test_bad_simulations_leave_the_controller_unchanged(case):
    change, exception, message = BAD_SIMULATIONS[case]
    channels = change.pop("controller", 2)
    controller = dsmc.Controller(channels=channels)
    args = dict(plant=ARM, reference=REFERENCE, x0=X0, horizon=1.0, dt=DT)
    args.update(change)
    with pytest.raises(exception, match=message):
        dsmc.simulate(controller, **args)
    assert controller.elapsed is None and controller.state == dsmc.Controller(channels=channels).state


@pytest.mark.parametrize(
    "kwargs, exception",
    [
        (dict(psi=[1.0, 2.0], terminal_time=[1.0, 2.0, 3.0]), dsmc.DsmcError),
        (dict(psi=4.5), dsmc.DsmcTypeError),
        (dict(channels=True), dsmc.DsmcTypeError),
        (dict(channels=2.0), dsmc.DsmcTypeError),
        (dict(channels=-1), dsmc.DsmcError),
    ],
    ids=["lengths disagree", "no count", "bool", "float", "negative"],
)
def test_the_channel_count_errors_are_dsmc_errors(kwargs, exception):
    with pytest.raises(exception):
        dsmc.Controller(**kwargs)
