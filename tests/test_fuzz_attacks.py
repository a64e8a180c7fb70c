"""The second attack's classes as fuzz properties (issue 24): tampered pickles of every public
class, integer overflows in every size parameter, and odd NumPy layouts. Each input is either
refused with a DsmcError (a ValueError) saying what, or accepted with a correct result: never a
crash, a wrap-around, another exception type, or an object that cannot be pickled again."""

from __future__ import annotations

import math
import pickle
from concurrent.futures import Executor, Future

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dsmc
from test_pickle import EXAMPLES, tampered

#: Values an attacker writes into a state: integer overflows of every width, signs, non-finite and
#: huge numbers, and other types.
ATTACKS = [
    2**64 - 1, 2**64, 2**63, 2**63 - 1, 2**32 - 1, 2**32, 2**31, -1, -(2**63), -(2**64), 0, 255, 256, 7, 8,
    math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, -0.0, 1e-320, True, None, "1.5", b"x", (), [], {},
    (1.0,) * 40, np.float64(2.0), np.int64(-1), np.array([1.0, 2.0]), complex(1, 1),
]


def leaves(state, path=()):
    """Every position in a nested state (tuples, lists, dicts) and what is there."""
    yield path, state
    if isinstance(state, dict):
        for key, value in state.items():
            yield from leaves(value, (*path, key))
    elif isinstance(state, (tuple, list)):
        for k, value in enumerate(state):
            yield from leaves(value, (*path, k))


def replaced(state, path, value):
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(state, dict):
        return {**state, head: replaced(state[head], rest, value)}
    items = list(state)
    items[head] = replaced(items[head], rest, value)
    return type(state)(items)


OBJECTS = [obj for objs in EXAMPLES.values() for obj in objs if hasattr(obj, "__reduce__") and not isinstance(obj, type)]


def state_of(obj):
    reduced = obj.__reduce__()
    return reduced[1][1] if isinstance(reduced, tuple) and len(reduced) == 2 and len(reduced[1]) == 2 else None


CASES = [(obj, path) for obj in OBJECTS if state_of(obj) is not None for path, _ in leaves(state_of(obj))]


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=st.sampled_from(CASES), value=st.sampled_from(ATTACKS))
def test_a_tampered_pickle_of_any_class_is_refused_or_sound(case, value):
    obj, path = case
    try:
        restored = tampered(obj, lambda state: replaced(state, path, value))
    except dsmc.DsmcError as error:
        assert str(error), "an error must say what"
        return
    # Accepted: it must be an object of the class that pickles again to a state that restores.
    assert type(restored) is type(obj)
    again = pickle.loads(pickle.dumps(restored))
    assert type(again) is type(obj)


#: Every size parameter of the Python API: a call taking the size n.
SIZES = {
    "Differentiator order": lambda n: dsmc.Differentiator(n, 1.0),
    "Differentiator filtering": lambda n: dsmc.Differentiator(2, 1.0, filtering=n),
    "Observer order": lambda n: dsmc.Observer(n, 1.0),
    "Observer filtering": lambda n: dsmc.Observer(2, 1.0, filtering=n),
    "Controller channels": lambda n: dsmc.Controller(channels=n),
    "simulate plant_substeps": lambda n: dsmc.simulate(
        dsmc.Controller(), dsmc.InvertedPendulum(), 0.0, [0.1, 0.0], horizon=0.002, dt=1e-3, mode="sampled", plant_substeps=n
    ),
    "simulate record_every": lambda n: dsmc.simulate(
        dsmc.Controller(), dsmc.InvertedPendulum(), 0.0, [0.1, 0.0], horizon=0.002, dt=1e-3, record_every=n
    ),
    "sweep threads": lambda n: dsmc.sweep([dsmc.Controller()], [dsmc.InvertedPendulum()], 0.0, [0.1, 0.0], horizon=0.002, dt=1e-3, threads=n),
    "sweep chunks": lambda n: dsmc.sweep(
        [dsmc.Controller()], [dsmc.InvertedPendulum()], 0.0, [0.1, 0.0], horizon=0.002, dt=1e-3, chunks=n,
        executor=_EXECUTOR,
    ),
    "MeasurementNoise counts": lambda n: dsmc.MeasurementNoise(x1=1e-3, counts=n),
    "MeasurementNoise seed": lambda n: dsmc.MeasurementNoise(x1=1e-3, seed=n),
}


class _InlineExecutor(Executor):
    """An Executor that runs each call at once (enough to reach sweep's chunk count)."""

    def submit(self, fn, /, *args, **kwargs):
        future: Future = Future()
        future.set_result(fn(*args, **kwargs))
        return future


_EXECUTOR = _InlineExecutor()

OVERFLOWS = [2**64 - 1, 2**64, 2**63, 2**32 - 1, 2**32, 2**31, -1, -(2**63), 10**30, 0]


@pytest.mark.parametrize("name", sorted(SIZES))
@pytest.mark.parametrize("n", OVERFLOWS)
def test_integer_overflows_in_every_size_parameter(name, n):
    """Each size at and past every integer width: a DsmcError naming the parameter, or a result
    (a seed takes any u64; a chunk count is capped by the plants)."""
    try:
        SIZES[name](n)
    except dsmc.DsmcError as error:
        word = name.split()[-1].rstrip("s")
        assert word in str(error), (name, n, str(error))


def layouts(base):
    """``base`` (float64) in odd NumPy layouts, each equal in value."""
    a = np.asarray(base, dtype=np.float64)
    out = {"c": a.copy(), "fortran": np.asfortranarray(a), "byteswapped": a.astype(a.dtype.newbyteorder(">")),
           "read-only": a.copy()}
    out["read-only"].flags.writeable = False
    wide = np.empty(a.shape + (3,), dtype=np.float64)
    wide[..., 1] = a
    out["strided"] = wide[..., 1]  # non-contiguous
    if a.ndim:
        out["reversed-twice"] = a[::-1][::-1]
    return out


@pytest.mark.parametrize("layout", ["c", "fortran", "byteswapped", "read-only", "strided", "reversed-twice"])
def test_odd_numpy_layouts_give_the_same_results(layout):
    n = 200
    t = np.arange(n) * 1e-3
    e, u = 0.1 * np.cos(7 * t), np.sin(3 * t)
    want = dsmc.metrics(t, e, u)
    got = dsmc.metrics(*(layouts(v)[layout] for v in (t, e, u)))
    assert got.as_dict() == want.as_dict()
    x = np.array([0.5, -1.0])
    controller, expected = dsmc.Controller(), dsmc.Controller()
    out = controller.step(0.0, layouts(x)[layout], 0.0, dsmc.InvertedPendulum(), 1e-3)
    ref = expected.step(0.0, x, 0.0, dsmc.InvertedPendulum(), 1e-3)
    assert out.u == ref.u
    sim = dsmc.simulate(dsmc.Controller(), dsmc.InvertedPendulum(), 0.0, layouts(x)[layout], horizon=0.01, dt=1e-3)
    assert np.array_equal(sim.x, dsmc.simulate(dsmc.Controller(), dsmc.InvertedPendulum(), 0.0, x, horizon=0.01, dt=1e-3).x)


@pytest.mark.parametrize("value", [np.float64(0.5), np.array(0.5), np.array([0.5])[0]])
def test_0d_arrays_are_numbers(value):
    a = dsmc.Controller().step(0.0, (value, 0.0), value, dsmc.InvertedPendulum(), 1e-3)
    b = dsmc.Controller().step(0.0, (0.5, 0.0), 0.5, dsmc.InvertedPendulum(), 1e-3)
    assert a.u == b.u


@pytest.mark.parametrize("x", [np.array(0.5), np.zeros((2, 1)), np.zeros((1, 2)), np.zeros(3), np.array([[0.5, 0.0]]).T])
def test_a_state_of_another_shape_is_a_dsmc_error(x):
    with pytest.raises(dsmc.DsmcError, match="x"):
        dsmc.Controller().step(0.0, x, 0.0, dsmc.InvertedPendulum(), 1e-3)
