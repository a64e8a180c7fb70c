"""Pickling and copying: every public class of dsmc, found from its namespace (a class added
without pickling fails here), survives pickle (protocols 2 to 5), copy.copy and copy.deepcopy
bit for bit; a stateful one (controllers, estimators) saved mid-run steps on exactly as the
original, also in another process; a tampered state raises DsmcError."""

from __future__ import annotations

import copy
import math
import multiprocessing
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

import dsmc
from dsmc import _dsmc
from dsmc.tuning import space

DT = 1e-3
SINE = dsmc.Sine.paper()
PENDULUM = dsmc.InvertedPendulum()
ARM = dsmc.TwoLinkArm()


def measured(k):
    """A state to feed controllers that visits every part of the law (no closed loop needed)."""
    t = k * DT
    return t, [0.5 * math.cos(3 * t), -1.5 * math.sin(3 * t)]


def step_scalar(controller, first, steps):
    """`steps` steps from sample `first`: every output's fields as bits."""
    return [bits(controller.step(*measured(k), SINE, PENDULUM, DT).as_dict()) for k in range(first, first + steps)]


def step_estimated(controller, estimator, first, steps):
    """Position-only steps: the estimator stepped with the controller."""
    out = []
    for k in range(first, first + steps):
        t, x = measured(k)
        out.append(bits(controller.step(t, x[0], SINE, PENDULUM, DT, estimator=estimator).as_dict()))
    return out


def step_estimator(estimator, first, steps):
    out = []
    for k in range(first, first + steps):
        estimator.update(measured(k)[1][0], DT)
        out.append(bits(estimator.velocity))
    return out


def step_multi(controller, first, steps):
    out = []
    for k in range(first, first + steps):
        t, (x1, x2) = measured(k)
        x = np.array([[x1, -x1], [x2, -x2]])
        out.append(bits(controller.step(t, x, [SINE, SINE], ARM, DT).u))
    return out


def bits(value):
    """`value` with every float as its bit pattern (so NaN == NaN and -0.0 != 0.0)."""
    if isinstance(value, float):
        return value.hex()
    if isinstance(value, np.ndarray):
        return (value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, dict):
        return {k: bits(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [bits(v) for v in value]
    return value


def public_attributes(obj):
    """Every public data attribute of `obj` (not methods), by name, as bits; dsmc objects among
    them compared the same way, recursively."""
    out = {}
    for name in dir(obj):
        if name.startswith("_"):
            continue
        value = getattr(obj, name)
        if callable(value) and not isinstance(value, type):
            continue
        out[name] = described(value)
    return out


def described(value):
    if isinstance(value, (list, tuple)):
        return [described(v) for v in value]
    if isinstance(value, dict):
        return {k: described(v) for k, v in value.items()}
    if type(value).__module__ == "dsmc":
        return (type(value).__name__, public_attributes(value))
    return bits(value)


def assert_same(a, b):
    """b is a: the same type, equal where the class defines ==, and every public attribute the same
    bits (an independent check of what the state holds)."""
    assert type(a) is type(b)
    if isinstance(a, BaseException):
        assert a.args == b.args
        return
    if type(a).__eq__ is not object.__eq__:
        assert a == b
    assert public_attributes(a) == public_attributes(b)


def run_controller(c, steps=500):
    step_scalar(c, 0, steps)
    return c


def run_estimated(c, e, steps=300):
    step_estimated(c, e, 0, steps)
    return c, e


def examples():
    """Instances of every public class: fresh, and mid-run for the stateful ones."""
    short = dict(horizon=0.3, dt=DT)
    sim = dsmc.simulate(dsmc.Controller(), PENDULUM, SINE, (0.5, -1.0), **short, windows=0.1)
    sparse = dsmc.simulate(dsmc.Pid(), PENDULUM, SINE, (0.5, -1.0), **short, record=["u", "e"])
    multi_sim = dsmc.simulate(dsmc.Controller(channels=2), ARM, [SINE, SINE], [[0.1, 0.0], [0.0, 0.0]], **short)
    observer = dsmc.Observer(3, 10.0)
    run_estimated(dsmc.Controller(), observer)
    differentiator = dsmc.Differentiator(2, 100.0, filtering=1)
    step_estimator(differentiator, 0, 300)
    filtered = dsmc.FilteredDifference(40.0, DT)
    step_estimator(filtered, 0, 300)
    multi = dsmc.Controller([dsmc.Gains.paper()] * 2, terminal_time=[1.0, 0.4], output_limit=[None, 80.0])
    step_multi(multi, 0, 500)
    controller = run_controller(dsmc.Controller())
    plants = [dsmc.InvertedPendulum(cart_mass=m) for m in (0.9, 1.1)]
    swept = dsmc.sweep([dsmc.Controller(), dsmc.Smc()], plants, SINE, (0.5, -1.0), **short)
    tuned = dsmc.tune("pid", plants, SINE, (0.5, -1.0), horizon=0.5, dt=DT, mode="sampled", budget=4, seed=0)
    return {
        dsmc.Space: [space("paper"), space("super_twisting").with_bounds(alpha=(1.0, 50.0)).with_fixed(output_limit=20.0)],
        dsmc.RobustCost: [dsmc.RobustCost(), dsmc.RobustCost(quantile=0.95, tolerance=5e-3, chattering_weight=1.0)],
        dsmc.TuneResult: [tuned],
        dsmc.Design: [
            dsmc.design(PENDULUM, dt=DT, output_limit=50.0, reference=SINE, x0=(0.5, -1.0), d_max=1.2, d_rate_max=1.6,
                        check=False),
        ],
        dsmc.Controller: [
            dsmc.Controller(),
            controller,
            run_controller(dsmc.Controller.paper(0.3)),  # past T: the clock held at T
            run_controller(dsmc.Controller(chi=3.0, switching="sign", output_limit=8.0)),
            run_controller(dsmc.Controller(dead_zone=1e-3, leakage=0.1, chi_hat_max=5.0, u0=0.2)),
            dsmc.Controller(channels=3, adaptation="paper"),
            multi,  # N channels mid-run: last, as MULTI below
        ],
        dsmc.ControllerState: [controller.state],
        dsmc.StepOutput: [
            controller.step(0.5, [0.1, 0.2], SINE, PENDULUM, DT),
            multi.step(0.5, [[0.1, 0.0], [0.0, 0.1]], [SINE, SINE], ARM, DT),
        ],
        dsmc.Gains: [dsmc.Gains.paper(), dsmc.Gains(kp=20.0, ki=100.0, kappa=0.0)],
        dsmc.Smc: [dsmc.Smc(), run_controller(dsmc.Smc(switching="saturation", phi=0.1, output_limit=9.0))],
        dsmc.SuperTwisting: [run_controller(dsmc.SuperTwisting(output_limit=20.0))],
        dsmc.Pid: [run_controller(dsmc.Pid(kp=50.0))],
        dsmc.Estimator: [dsmc.Differentiator(), observer, differentiator, filtered],
        dsmc.Sine: [SINE, dsmc.Sine(0.2, omega=3.0, phase=0.1, offset=-0.4)],
        dsmc.Disturbance: [dsmc.Disturbance.paper(), dsmc.Disturbance.none()],
        dsmc.InvertedPendulum: [PENDULUM, dsmc.InvertedPendulum(pole_mass=0.2, disturbance=dsmc.Disturbance.none())],
        dsmc.Model: [PENDULUM.model(0.3, (0.2, -0.1))],
        dsmc.MeasurementNoise: [dsmc.MeasurementNoise(), dsmc.MeasurementNoise(x1=1e-3, x2=2e-2, counts=4096, seed=7)],
        dsmc.Actuator: [dsmc.Actuator(), dsmc.Actuator(rate_limit=5.0, lag=0.02, delay_samples=3, quantization=0.1, limit=4.0), dsmc.Actuator(rate_limit=5.0, limit=4.0, report_applied=True)],
        dsmc.Schedule: [dsmc.Schedule([1.0], [dsmc.Gains.paper()]), dsmc.Schedule([0.0, 2.0], [dsmc.Gains.paper(), dsmc.Gains(kp=8.0)])],
        dsmc.Metrics: [dsmc.metrics(sim.t, sim.e, sim.u, after=0.1)],
        dsmc.Simulation: [sim, sparse, multi_sim],
        dsmc.Sweep: [swept],
        dsmc.ArmDisturbance: [dsmc.ArmDisturbance(viscous1=0.3, coulomb2=0.1)],
        dsmc.TwoLinkArm: [ARM, dsmc.TwoLinkArm(mass2=2.0, com1=0.4, disturbance=dsmc.ArmDisturbance())],
        dsmc.DecoupledPendulums: [dsmc.DecoupledPendulums(plants)],
        dsmc.MultiModel: [ARM.model(0.0, [[0.1, 0.2], [0.0, -0.3]])],
        dsmc.DsmcError: [dsmc.DsmcError("dt must be positive")],
        dsmc.DsmcTypeError: [dsmc.DsmcTypeError("gains must be a Gains")],
    }


#: Classes with no instances of their own: the protocols a Python plant implements.
PROTOCOLS = {dsmc.Plant, dsmc.MultiPlant}

EXAMPLES = examples()
#: The N-channel examples: a controller mid-run, a step's output, a run.
MULTI, MULTI_OUTPUT, MULTI_SIMULATION = EXAMPLES[dsmc.Controller][-1], EXAMPLES[dsmc.StepOutput][1], EXAMPLES[dsmc.Simulation][-1]
CASES = [pytest.param(obj, id=f"{cls.__name__}-{i}") for cls, objs in EXAMPLES.items() for i, obj in enumerate(objs)]


def public_classes():
    return {obj for name in dsmc.__all__ if isinstance(obj := getattr(dsmc, name), type)}


def test_every_public_class_has_examples_here():
    """A class added to dsmc's namespace must be added here, and so must pickle."""
    assert public_classes() == set(EXAMPLES) | PROTOCOLS
    for cls in (c for c in vars(_dsmc).values() if isinstance(c, type)):
        assert getattr(dsmc, cls.__name__) is cls, f"{cls.__name__} is not exported by dsmc"


@pytest.mark.parametrize("obj", CASES)
def test_pickle_and_copies_give_the_same_object(obj):
    for protocol in range(2, pickle.HIGHEST_PROTOCOL + 1):
        assert_same(obj, pickle.loads(pickle.dumps(obj, protocol=protocol)))
    assert_same(obj, copy.copy(obj))
    assert_same(obj, copy.deepcopy(obj))


def test_protocols_pickle_by_reference():
    for cls in PROTOCOLS:
        assert pickle.loads(pickle.dumps(cls)) is cls


def test_a_deep_copy_is_independent():
    sim = EXAMPLES[dsmc.Simulation][0]
    clone = copy.deepcopy(sim)
    clone.u[0] = 1e9
    assert sim.u[0] != 1e9
    c = EXAMPLES[dsmc.Controller][1]
    other = copy.deepcopy(c)
    step_scalar(other, 500, 10)
    assert other != c


def restored(obj):
    return pickle.loads(pickle.dumps(obj))


@pytest.mark.parametrize("index", range(5))
def test_a_controller_pickled_mid_run_steps_on_bit_for_bit(index):
    original = copy.deepcopy(EXAMPLES[dsmc.Controller][index])
    clone = restored(original)
    assert step_scalar(clone, 500, 800) == step_scalar(original, 500, 800)
    assert clone == original


@pytest.mark.parametrize("cls", [dsmc.Smc, dsmc.SuperTwisting, dsmc.Pid])
def test_a_baseline_pickled_mid_run_steps_on_bit_for_bit(cls):
    original = copy.deepcopy(EXAMPLES[cls][-1])
    clone = restored(original)
    assert step_scalar(clone, 500, 800) == step_scalar(original, 500, 800)
    # reset goes back to the settings' initial state, as the original's does.
    clone.reset(), original.reset()
    assert clone == original and step_scalar(clone, 0, 50) == step_scalar(original, 0, 50)


@pytest.mark.parametrize("index", range(4))
def test_an_estimator_pickled_mid_run_estimates_on_bit_for_bit(index):
    original = copy.deepcopy(EXAMPLES[dsmc.Estimator][index])
    clone = restored(original)
    assert step_estimator(clone, 300, 500) == step_estimator(original, 300, 500)


def test_a_controller_and_estimator_pickled_together_step_on_bit_for_bit():
    controller, estimator = run_estimated(dsmc.Controller(), dsmc.Observer(2, 5.0))
    c2, e2 = restored((controller, estimator))
    assert step_estimated(c2, e2, 300, 500) == step_estimated(controller, estimator, 300, 500)


def test_a_multi_controller_pickled_mid_run_steps_on_bit_for_bit():
    original = copy.deepcopy(MULTI)
    clone = restored(original)
    assert clone == original and clone.elapsed == original.elapsed
    assert step_multi(clone, 500, 800) == step_multi(original, 500, 800)


def tampered(obj, change):
    """Unpickles `obj` with its state changed by `change` (what an edited pickle would hold)."""
    restore, (name, state) = obj.__reduce__()

    class Edited:
        def __reduce__(self):
            return restore, (name, change(state))

    return pickle.loads(pickle.dumps(Edited()))


def replace(state, path, value):
    """`state` (nested tuples, lists, dicts) with the entry at `path` replaced by `value`."""
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(state, dict):
        return {**state, head: replace(state.get(head), rest, value)}
    items = list(state)
    items[head] = replace(items[head], rest, value)
    return type(state)(items)


LIMITED = run_controller(dsmc.Controller(output_limit=8.0, chi_hat_max=5.0))

TAMPERED = [
    # Controller: (config, (u, int(s), chi^), fit); config = (gains, T, phi, adaptation, u0, limit, min |b|).
    (LIMITED, (1, 0), 9.0, "u0|output limit"),
    (LIMITED, (1, 1), math.nan, "integral_s"),
    (LIMITED, (1, 2), 6.0, "chi_hat"),
    (LIMITED, (1, 2), -1.0, "chi_hat"),
    (LIMITED, (0, 0, 0), -4.0, "kp"),
    (LIMITED, (0, 1), 0.0, "terminal"),
    (LIMITED, (2, 0, 3), math.inf, "terminal function"),
    (LIMITED, (2, 0, 3), 1e6, "terminal function coefficients"),  # finite, but not zero at T
    (LIMITED, (2, 1, 0), 2.0, "fit"),
    (LIMITED, (2, 1, 0), -0.1, "tau"),
    (LIMITED, (0, 3, 0), None, "fixed chi has no drift guard"),
    (LIMITED, (1,), (1.0, 2.0), "not the state of a Controller"),
    # Baselines: (gains, output limit, (v, held u)).
    (EXAMPLES[dsmc.Pid][0], (2, 1), math.nan, "held control"),
    (EXAMPLES[dsmc.SuperTwisting][0], (2, 1), 25.0, "output limit"),
    (EXAMPLES[dsmc.Smc][0], (2, 0), 0.5, "v"),
    (EXAMPLES[dsmc.Smc][0], (0, 1), -2.0, "k"),
    # Estimators: (kind, settings, memory).
    (EXAMPLES[dsmc.Estimator][1], (2, 0), math.nan, "estimator state"),
    (EXAMPLES[dsmc.Estimator][1], (2, 7), 1.0, "estimator state"),
    (EXAMPLES[dsmc.Estimator][1], (1, 0), 9, "order"),
    (EXAMPLES[dsmc.Estimator][3], (2, 7), 1.0, "estimator state"),
    (EXAMPLES[dsmc.Estimator][3], (1, 1), -1e-3, "dt"),
    (EXAMPLES[dsmc.Estimator][3], (0,), "kalman", "kind"),
    # N channels: (configs, states, fit).
    (MULTI, (1, 1, 0), 99.0, "u0|output limit"),
    (MULTI, (2, 1, 0), 1.5, "fit"),
    (MULTI, (1,), [(0.0, 0.0, 0.0)], "per channel"),
    # Classes rebuilt by their constructor: its checks apply.
    (dsmc.Gains.paper(), ("kp",), -1.0, "kp"),
    (PENDULUM, ("cart_mass",), 0.0, "cart_mass"),
    (PENDULUM, ("disturbance",), 3.0, "disturbance"),
    (SINE, ("omega",), math.inf, "omega"),
    (dsmc.MeasurementNoise(), ("x1",), -1.0, "x1"),
    (ARM, ("mass1",), -1.0, "mass1"),
    (ARM, ("velocity",), 1.0, "velocity"),
    (dsmc.DecoupledPendulums([PENDULUM]), ("pendulums",), [PENDULUM] * 4, "channels"),
    (EXAMPLES[dsmc.MultiModel][0], ("b",), np.zeros((3, 3)), "b"),
    # Records of results: the types are checked.
    (EXAMPLES[dsmc.Simulation][0], ("t",), "not an array", "not the state of a Simulation"),
    (MULTI_SIMULATION, ("x",), np.zeros(3), "not the state of a Simulation|shape"),
    (EXAMPLES[dsmc.Metrics][0], ("iae",), "a", "not the state of a Metrics"),
    (EXAMPLES[dsmc.StepOutput][0], ("saturated",), None, "not the state of a StepOutput"),
    (MULTI_OUTPUT, (), [SINE], "not the state of a StepOutput"),
    (MULTI_OUTPUT, (), [], "channels"),
    (EXAMPLES[dsmc.ControllerState][0], (), (1.0, 2.0), "not the state of a ControllerState"),
]


@pytest.mark.parametrize("obj, path, value, message", TAMPERED, ids=lambda v: None)
def test_a_tampered_state_raises_dsmc_error(obj, path, value, message):
    with pytest.raises(dsmc.DsmcError, match=f"cannot unpickle a {type(obj).__name__}: .*({message})"):
        tampered(obj, lambda state: replace(state, path, value))


def test_an_unknown_class_or_a_state_of_another_class_raises_dsmc_error():
    restore, (_, state) = SINE.__reduce__()
    with pytest.raises(dsmc.DsmcError, match="not a dsmc class"):
        restore("Kalman", state)
    for name in ("Controller", "Estimator", "Simulation", "MultiController", "MultiSimulation", "Pid"):
        with pytest.raises(dsmc.DsmcError, match=f"cannot unpickle a {name}"):
            restore(name, state)
        with pytest.raises(dsmc.DsmcError, match=f"cannot unpickle a {name}"):
            restore(name, None)


def continue_in_worker(controller, first, steps):
    """In another process: the unpickled controller stepped on."""
    return step_scalar(controller, first, steps)


def test_a_controller_steps_on_in_another_process_as_here():
    """A fresh interpreter (spawn, not fork): nothing shared but the pickle."""
    originals = [copy.deepcopy(EXAMPLES[dsmc.Controller][1]), copy.deepcopy(EXAMPLES[dsmc.Pid][0])]
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        remote = [pool.submit(continue_in_worker, c, 500, 300).result() for c in originals]
    assert remote == [step_scalar(c, 500, 300) for c in originals]
