"""A quick hypothesis fuzz of the Python API (issue 13): random valid and invalid Controller
settings and gains, random measurements (NaN, inf, denormals, huge values), references, models and
dt (0, negative, NaN). Every call either returns finite outputs or raises DsmcError, and a call that
raises leaves the controller equal to a copy taken before it.

Quick by default (a few seconds); a long run: HYPOTHESIS_PROFILE=explore DSMC_FUZZ_EXAMPLES=100000 python -m pytest
tests/test_fuzz.py -s (the counts of calls that succeeded and failed are printed at the end)."""

import collections
import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dsmc

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")  # NumPy's own overflow in the inputs

EXAMPLES = int(os.environ.get("DSMC_FUZZ_EXAMPLES", "400"))
FUZZ = settings(
    max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large]
)

#: Calls made, by kind and outcome ("ok" or "error"); printed after the module.
COUNTS = collections.Counter()

SPECIAL = [
    0.0, -0.0, math.nan, -math.nan, math.inf, -math.inf, 5e-324, -5e-324, 2.2250738585072014e-308, 1e-310,
    1e-300, 1e-70, 1e-9, 1e9, 1e17, 1e200, 1e300, 1e308, -1e308, 1.7976931348623157e308,
]

#: Any float, weighted towards the special values and ordinary magnitudes.
ANY = st.one_of(st.sampled_from(SPECIAL), st.floats(-10.0, 10.0), st.floats(allow_nan=True, allow_infinity=True))


def inside(low, high):
    """A value in [low, high], log-uniform for a positive range."""
    if low > 0:
        return st.floats(math.log(low), math.log(high)).map(lambda v: min(max(math.exp(v), low), high))
    return st.floats(low, high)


def mostly(usual, odd, odds=10):
    """`usual` but one draw in `odds` `odd` (hypothesis's one_of would favour the odd one)."""
    return st.integers(1, odds).flatmap(lambda k: odd if k == 1 else usual)


def around(low, high):
    """A value in [low, high] mostly, sometimes any float."""
    return mostly(inside(low, high), ANY)


def maybe(strategy):
    return st.one_of(st.none(), strategy)


#: Mostly the paper's gains (none given) or a few changed.
GAINS = mostly(st.just({}), st.fixed_dictionaries(
    {},
    optional={
        "kp": around(1e-2, 1e2), "ki": around(1e-2, 1e2), "kd": around(1e-2, 1e2), "g1": around(1e-2, 1e2),
        "g2": around(1e-2, 1e2), "gamma": around(0.0, 1e2), "kappa": around(0.0, 1e2), "eta": around(0.01, 0.99),
    },
), odds=3)

@st.composite
def coherent_settings(draw):
    """Settings that go together (each value still sometimes anything): an adaptation with only
    its own keywords, phi only with saturation."""
    kwargs = {}
    adaptation = draw(st.sampled_from(["recommended", "paper", "fixed", None]))
    if adaptation is not None:
        kwargs["adaptation"] = adaptation
    switching = draw(st.sampled_from(["saturation", "sign", None]))
    if switching is not None:
        kwargs["switching"] = switching
    optional = {"terminal_time": (1e-3, 1e3), "u0": (-10.0, 10.0), "output_limit": (10.0, 1e3),
                "min_input_gain": (1e-12, 1e-3)}
    if switching != "sign":
        optional["phi"] = (1e-3, 1.0)
    if adaptation == "fixed":
        kwargs["chi"] = draw(around(0.0, 100.0))
    else:
        optional.update({"psi": (1e-3, 100.0), "chi_hat0": (0.0, 10.0), "dead_zone": (0.0, 0.1),
                         "leakage": (0.0, 1.0)})
        if adaptation != "paper":
            optional.update({"d_max": (0.0, 10.0), "d_rate_max": (0.0, 10.0), "disturbance_period": (0.1, 100.0)})
    for name, (low, high) in optional.items():
        if draw(st.integers(0, 3)) == 0:
            kwargs[name] = draw(around(low, high))
    return kwargs


WILD_SETTINGS = st.fixed_dictionaries(
    {},
    optional={
        "terminal_time": around(1e-6, 1e6),
        "adaptation": st.sampled_from(["recommended", "paper", "fixed", "other"]),
        "switching": st.sampled_from(["saturation", "sign", "other"]),
        "phi": around(1e-9, 1e9),
        "psi": around(1e-9, 1e9),
        "chi_hat0": around(0.0, 1e3),
        "chi": around(0.0, 1e3),
        "dead_zone": around(0.0, 1.0),
        "leakage": around(0.0, 10.0),
        "chi_hat_max": around(1e-3, 1e3),
        "d_max": around(0.0, 10.0),
        "d_rate_max": around(0.0, 10.0),
        "disturbance_period": around(1e-3, 1e3),
        "u0": around(-10.0, 10.0),
        "output_limit": around(1e-3, 1e3),
        "min_input_gain": around(1e-12, 1.0),
    },
)

#: Mostly settings that go together, sometimes any combination.
SETTINGS = mostly(coherent_settings(), WILD_SETTINGS, odds=4)

#: (t, x1, x2, dt, acceleration): measurements and times around the pendulum's range, or anything.
SAMPLES = st.tuples(
    around(0.0, 100.0), around(-1.5, 1.5), around(-10.0, 10.0),
    mostly(inside(1e-6, 0.1), st.sampled_from([0.0, -0.0, -1e-3, math.nan, math.inf, 5e-324, 1e300]), odds=5),
    maybe(around(-100.0, 100.0)),
)

REFERENCES = st.one_of(
    st.just(dsmc.Sine.paper()),
    around(-1.0, 1.0),  # a set point
    st.tuples(around(-1.0, 1.0), around(-1.0, 1.0), around(-1.0, 1.0), around(-1.0, 1.0)),
)

#: None for the built-in pendulum, else (f, b) of a Model.
PLANTS = maybe(st.tuples(around(-100.0, 100.0), around(0.01, 100.0)))


def make_controller(gains, kwargs):
    """A Controller of these settings, or None when they are refused (by a DsmcError only)."""
    try:
        controller = dsmc.Controller(dsmc.Gains(**gains), **kwargs)
    except dsmc.DsmcError:
        COUNTS["Controller(...) error"] += 1
        return None
    COUNTS["Controller(...) ok"] += 1
    return controller


def make_plant(plant):
    if plant is None:
        return dsmc.InvertedPendulum()
    try:
        return dsmc.Model(f=plant[0], b=plant[1])
    except dsmc.DsmcError:
        return dsmc.InvertedPendulum()


def assert_finite_output(out):
    for name, value in out.as_dict().items():
        if not isinstance(value, bool):
            assert math.isfinite(value), f"{name} = {value}"


def assert_finite_state(controller):
    state = controller.state
    assert math.isfinite(state.u) and math.isfinite(state.integral_s) and math.isfinite(state.chi_hat)


@FUZZ
@given(gains=GAINS, kwargs=SETTINGS, samples=st.lists(SAMPLES, min_size=1, max_size=8), reference=REFERENCES,
       plant=PLANTS)
def test_controller_steps_are_finite_or_a_dsmc_error_that_changes_nothing(gains, kwargs, samples, reference, plant):
    controller = make_controller(gains, kwargs)
    if controller is None:
        return
    plant = make_plant(plant)
    for t, x1, x2, dt, acceleration in samples:
        before = controller.copy()
        try:
            out = controller.step(t, [x1, x2], reference, plant, dt, acceleration)
        except dsmc.DsmcError:
            COUNTS["step error"] += 1
            assert controller == before
            continue
        COUNTS["step ok"] += 1
        assert_finite_output(out)
        assert_finite_state(controller)


@FUZZ
@given(kwargs=SETTINGS, gains=GAINS, samples=st.lists(SAMPLES, min_size=1, max_size=3), change=SETTINGS)
def test_reconfigure_is_valid_or_a_dsmc_error_that_changes_nothing(kwargs, gains, samples, change):
    controller = make_controller(gains, kwargs)
    if controller is None:
        return
    for t, x1, x2, dt, acceleration in samples:
        try:
            controller.step(t, [x1, x2], dsmc.Sine.paper(), dsmc.InvertedPendulum(), dt, acceleration)
        except dsmc.DsmcError:
            pass
    before = controller.copy()
    try:
        controller.reconfigure(**change)
    except dsmc.DsmcError:
        COUNTS["reconfigure error"] += 1
        assert controller == before
        return
    COUNTS["reconfigure ok"] += 1
    assert_finite_state(controller)
    out = None
    try:
        out = controller.step(0.0, [0.5, -1.0], dsmc.Sine.paper(), dsmc.InvertedPendulum(), 1e-3)
    except dsmc.DsmcError:
        pass
    if out is not None:
        assert_finite_output(out)


@FUZZ
@given(x=st.one_of(
    st.lists(ANY, min_size=0, max_size=4),
    st.tuples(ANY, ANY),
    st.sampled_from([{0: 0.5, 1: -1.0}, b"ab", "ab", {0.5, -1.0}, None, 1.0, True, 1 + 2j]),
    st.lists(ANY, min_size=2, max_size=2).map(lambda v: np.array(v, dtype=np.float32)),
    st.lists(st.integers(-10, 10), min_size=2, max_size=2).map(np.array),
    st.lists(ANY, min_size=2, max_size=2).map(lambda v: np.ma.masked_array(v, mask=[0, 1])),
))
def test_odd_states_are_a_dsmc_error_or_finite(x):
    controller = dsmc.Controller()
    before = controller.copy()
    try:
        out = controller.step(0.0, x, dsmc.Sine.paper(), dsmc.InvertedPendulum(), 1e-3)
    except dsmc.DsmcError:
        COUNTS["odd x error"] += 1
        assert controller == before
        return
    COUNTS["odd x ok"] += 1
    assert_finite_output(out)


@FUZZ
@given(n=st.integers(2, 50), dt=around(1e-6, 1.0), e=ANY, u=ANY,
       options=st.fixed_dictionaries({}, optional={"after": ANY, "band": ANY, "cutoff_hz": ANY}))
def test_metrics_are_finite_or_a_dsmc_error(n, dt, e, u, options):
    t = np.arange(n) * dt
    es, us = e * np.sin(np.arange(n)), u * np.cos(np.arange(n))
    try:
        result = dsmc.metrics(t, es, us, **options)
    except dsmc.DsmcError:
        COUNTS["metrics error"] += 1
        return
    COUNTS["metrics ok"] += 1
    for name in dir(result):
        value = getattr(result, name)
        if not name.startswith("_") and isinstance(value, float):
            assert not math.isnan(value), name


@FUZZ
@given(make=st.sampled_from([dsmc.Smc, dsmc.SuperTwisting, dsmc.Pid]), samples=st.lists(SAMPLES, min_size=1, max_size=6),
       reference=REFERENCES, plant=PLANTS)
def test_baseline_steps_are_finite_or_a_dsmc_error_that_changes_nothing(make, samples, reference, plant):
    controller, plant = make(), make_plant(plant)
    for t, x1, x2, dt, acceleration in samples:
        before = controller.copy()
        try:
            out = controller.step(t, [x1, x2], reference, plant, dt, acceleration)
        except dsmc.DsmcError:
            COUNTS["baseline step error"] += 1
            assert controller == before
            continue
        COUNTS["baseline step ok"] += 1
        assert_finite_output(out)
        assert math.isfinite(controller.u)


def multi_state(controller):
    return [(s.u, s.integral_s, s.chi_hat) for s in controller.state], controller.elapsed


@FUZZ
@given(x=st.lists(around(-1.0, 1.0), min_size=4, max_size=4), dt=SAMPLES.map(lambda s: s[3]),
       b=st.lists(around(-10.0, 10.0), min_size=4, max_size=4), f=st.lists(around(-10.0, 10.0), min_size=2, max_size=2),
       near_singular=st.booleans(), steps=st.integers(1, 4))
def test_multi_steps_are_finite_or_a_dsmc_error_that_changes_nothing(x, dt, b, f, near_singular, steps):
    controller = dsmc.Controller(channels=2)
    b = np.array(b).reshape(2, 2)
    if near_singular and np.all(np.isfinite(b)):
        b[1] = b[0] * (1 + 1e-12)  # rows almost equal: B nearly singular
    try:
        model = dsmc.MultiModel(f=f, b=b)
    except dsmc.DsmcError:
        model = dsmc.TwoLinkArm.standard()
    for k in range(steps):
        before = multi_state(controller)
        try:
            out = controller.step(k * 1e-3, np.array(x).reshape(2, 2), [0.0, 0.0], model, dt)
        except dsmc.DsmcError:
            COUNTS["multi step error"] += 1
            assert multi_state(controller) == before
            continue
        COUNTS["multi step ok"] += 1
        assert np.all(np.isfinite(out.u))
        assert all(math.isfinite(v) for state in multi_state(controller)[0] for v in state)


@pytest.fixture(scope="module", autouse=True)
def report_counts():
    yield
    total = sum(COUNTS.values())
    print(f"\ntest_fuzz: {EXAMPLES} examples per test, {total} calls: "
          + ", ".join(f"{k} {v}" for k, v in sorted(COUNTS.items())))
