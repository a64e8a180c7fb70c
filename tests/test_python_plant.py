"""Plants and references written in Python work with Controller.step and simulate."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dsmc
import numpy_reference as ref
from conftest import X0

PENDULUM = dsmc.InvertedPendulum()
SIGNALS = ("t", "x", "u", "u_dot", "s", "s_dot", "sigma", "chi_hat", "reference", "terminal")


class Delegating:
    """A Python plant that asks the built-in pendulum: the same numbers through the Python path."""

    def __init__(self):
        self.calls = 0

    def model(self, t, x):
        self.calls += 1
        return PENDULUM.model(t, x)

    def acceleration(self, t, x, u):
        return PENDULUM.acceleration(t, x, u)


class Cartpole:
    """Eq. (29) written anew in Python (math module), partials by complex steps."""

    plain = ref.Pendulum()

    def model(self, t, x):
        f, b, fx1, fx2, ft, bx1, bx2, bt = self.plain.model(*x)
        return dsmc.Model(f=f, b=b, df_dx1=fx1, df_dx2=fx2, df_dt=ft, db_dx1=bx1, db_dx2=bx2, db_dt=bt)

    def acceleration(self, t, x, u):
        return self.plain.acceleration(t, x[0], x[1], u)


def run(plant, reference=dsmc.Sine.paper(), **kwargs):
    return dsmc.simulate(dsmc.Controller(), plant, reference, X0, horizon=10.0, dt=1e-3, **kwargs)


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
@pytest.mark.parametrize("acceleration", ["measured", "nominal"])
def test_a_python_plant_delegating_to_the_pendulum_gives_the_same_bits(mode, acceleration):
    plant = Delegating()
    python, native = run(plant, mode=mode, acceleration=acceleration), run(PENDULUM, mode=mode, acceleration=acceleration)
    assert plant.calls > 0
    for signal in SIGNALS:
        np.testing.assert_array_equal(getattr(python, signal), getattr(native, signal), err_msg=signal)


def test_a_python_cartpole_agrees_with_the_pendulum():
    """Same equations, different rounding (see test_numpy_reference.py): 1e-9 of each scale."""
    python, native = run(Cartpole()), run(PENDULUM)
    for signal in ("x", "u", "s", "sigma", "chi_hat"):
        values = getattr(native, signal)
        atol = 1e-9 * max(1.0, float(np.max(np.abs(values))))
        np.testing.assert_allclose(getattr(python, signal), values, rtol=0, atol=atol, err_msg=signal)


def test_a_callable_reference_equals_the_sine():
    sine = dsmc.Sine.paper()
    python = run(PENDULUM, reference=lambda t: sine.at(t))
    native = run(PENDULUM, reference=sine)
    for signal in SIGNALS:
        np.testing.assert_array_equal(getattr(python, signal), getattr(native, signal), err_msg=signal)


def test_a_constant_reference_is_a_set_point():
    sim = dsmc.simulate(dsmc.Controller(), PENDULUM, 0.2, X0, horizon=6.0, dt=1e-3)
    np.testing.assert_array_equal(sim.reference, np.tile([0.2, 0.0, 0.0, 0.0], (len(sim), 1)))
    assert abs(sim.x[-1, 0] - 0.2) < 1e-2


def test_controller_step_takes_a_python_plant_a_model_or_the_pendulum():
    reference = (0.0, 0.5, 0.0, -0.5)
    outputs = []
    for plant in (PENDULUM, Delegating(), PENDULUM.model(0.0, X0)):
        controller = dsmc.Controller()
        outputs.append(controller.step(0.0, X0, reference, plant, 1e-3).as_dict())
    assert outputs[0] == outputs[1] == outputs[2]


class Failing(Delegating):
    """Raises from `method` once t passes 0.5 s."""

    def __init__(self, method):
        super().__init__()
        self.method = method

    def model(self, t, x):
        if self.method == "model" and t > 0.5:
            raise RuntimeError(f"model failed at t = {t}")
        return super().model(t, x)

    def acceleration(self, t, x, u):
        if self.method == "acceleration" and t > 0.5:
            raise RuntimeError(f"acceleration failed at t = {t}")
        if self.method == "wrong type" and t > 0.5:
            return "fast"
        return super().acceleration(t, x, u)


@pytest.mark.parametrize("mode", ["continuous", "sampled"])
@pytest.mark.parametrize(
    "method, exception, message",
    [
        ("model", RuntimeError, "model failed at t = 0.5"),
        ("acceleration", RuntimeError, "acceleration failed at t = 0.5"),
        ("wrong type", TypeError, r"plant.acceleration\(t, x, u\) must be a number, not str"),
    ],
)
def test_a_python_plant_exception_is_raised_again(mode, method, exception, message):
    controller = dsmc.Controller()
    with pytest.raises(exception, match=message):
        dsmc.simulate(controller, Failing(method), dsmc.Sine.paper(), X0, horizon=2.0, dt=1e-3, mode=mode)
    assert controller.elapsed is None and controller == dsmc.Controller()


def test_simulate_checks_a_python_plants_model_once(monkeypatch):
    """simulate hands a Python plant to dsmc.modeling.check_model at (t0, x0) before each run,
    and after its first run with that plant object at states along the run and beside the
    reference (the check warns where the partials disagree with finite differences);
    check_model=False skips both, and the built-in pendulum is never checked."""
    calls = []
    monkeypatch.setattr(dsmc.modeling, "check_model", lambda plant, t, states: calls.append((plant, t, states)))
    plant = Delegating()
    dsmc.simulate(dsmc.Controller(), plant, dsmc.Sine.paper(), X0, horizon=0.01, dt=1e-3, t0=0.25)
    assert len(calls) == 2 and calls[0][0] is plant and calls[1][0] is plant
    assert list(calls[0][1]) == [0.25] and [tuple(x) for x in calls[0][2]] == [X0]
    # Along the run: its 11 samples (fewer than 16) and 8 states beside the reference.
    assert len(calls[1][2]) == 11 + 8 and tuple(calls[1][2][0]) == X0
    dsmc.simulate(dsmc.Controller(), plant, dsmc.Sine.paper(), X0, horizon=0.01, dt=1e-3)
    assert len(calls) == 3  # x0 again, the run not again
    dsmc.simulate(dsmc.Controller(), plant, dsmc.Sine.paper(), X0, horizon=0.01, dt=1e-3, check_model=False)
    dsmc.simulate(dsmc.Controller(), PENDULUM, dsmc.Sine.paper(), X0, horizon=0.01, dt=1e-3)
    assert len(calls) == 3

    def refuse(plant, t, states):
        raise ValueError("df_dx1 disagrees")

    monkeypatch.setattr(dsmc.modeling, "check_model", refuse)
    with pytest.raises(ValueError, match="df_dx1 disagrees"):  # what the check raises, raised again
        dsmc.simulate(dsmc.Controller(), plant, dsmc.Sine.paper(), X0, horizon=0.01, dt=1e-3)


def test_a_python_reference_exception_is_raised_again():
    def reference(t):
        if t > 1.0:
            raise KeyError("no reference after 1 s")
        return (0.0, 0.0, 0.0, 0.0)

    with pytest.raises(KeyError, match="no reference after 1 s"):
        dsmc.simulate(dsmc.Controller(), PENDULUM, reference, X0, horizon=2.0, dt=1e-3)
    with pytest.raises(ValueError, match=r"reference\(t\) must have 4 entries"):
        dsmc.simulate(dsmc.Controller(), PENDULUM, lambda t: (0.0, 0.0), X0, horizon=2.0, dt=1e-3)


def test_a_plant_returning_nan_stops_with_the_core_error():
    class NanPlant(Delegating):
        def acceleration(self, t, x, u):
            return math.nan if t > 0.3 else super().acceleration(t, x, u)

    with pytest.raises(dsmc.DsmcError, match="simulation stopped at step 30[01]"):
        dsmc.simulate(dsmc.Controller(), NanPlant(), dsmc.Sine.paper(), X0, horizon=1.0, dt=1e-3)


def test_the_plant_protocol_describes_the_pendulum_and_python_plants():
    assert isinstance(PENDULUM, dsmc.Plant)
    assert isinstance(Cartpole(), dsmc.Plant)
    assert not isinstance(object(), dsmc.Plant)
    assert dsmc.Plant.__module__ == dsmc.MultiPlant.__module__ == "dsmc.plant"
