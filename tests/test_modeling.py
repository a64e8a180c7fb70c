"""dsmc.modeling: partials of a plant written as plain functions, and the check of hand-written ones."""

from __future__ import annotations

import cmath
import math
import warnings

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

import dsmc
from dsmc.modeling import (
    CENTRAL,
    CENTRAL_STEP,
    COMPLEX,
    EPS,
    central_difference_error,
    check_model,
    model_from,
    model_from_multi,
)

# The pendulum of eq. (29) with the paper's constants, written anew --------------------------------

LP, MP, MC, G = 0.5, 0.1, 1.0, 9.8
PENDULUM = dsmc.InvertedPendulum()
PARTIALS = ("df_dx1", "df_dx2", "df_dt", "db_dx1", "db_dx2", "db_dt")
FIELDS = ("f", "b", *PARTIALS)


def denominator(x1):
    return LP * (4.0 / 3.0 * (MC + MP) - MP * np.cos(x1) ** 2)


def f_numpy(t, x1, x2):
    return (G * (MC + MP) * np.sin(x1) - MP * LP * x2**2 * np.sin(x1) * np.cos(x1)) / denominator(x1)


def b_numpy(t, x1, x2):
    return np.cos(x1) / denominator(x1)


def d_paper(t, x1, x2, u):
    """The paper's disturbance (Section 4)."""
    return 0.3 * np.cos(x1) + 0.2 * np.cos(np.pi * t) + 0.1 * np.sin(1.5 * t) * u


def f_math(t, x1, x2):
    s, c = math.sin(x1), math.cos(x1)
    return (G * (MC + MP) * s - MP * LP * x2**2 * s * c) / (LP * (4.0 / 3.0 * (MC + MP) - MP * c * c))


def b_math(t, x1, x2):
    c = math.cos(x1)
    return c / (LP * (4.0 / 3.0 * (MC + MP) - MP * c * c))


COMPLEX_PLANT = model_from(f_numpy, b_numpy)
CENTRAL_PLANT = model_from(f_math, b_math)

angles = st.floats(-1.4, 1.4)
rates = st.floats(-8.0, 8.0)
times = st.floats(0.0, 50.0)


def values(model):
    return np.array([getattr(model, name) for name in FIELDS])


# model_from: complex step ---------------------------------------------------------------------------


@settings(max_examples=400, deadline=None)
@given(t=times, x1=angles, x2=rates)
def test_complex_step_reproduces_the_pendulums_analytic_partials(t, x1, x2):
    got, want = values(COMPLEX_PLANT.model(t, (x1, x2))), values(PENDULUM.model(t, (x1, x2)))
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    assert dict(COMPLEX_PLANT.method) == {"f": COMPLEX, "b": COMPLEX}


def test_functions_that_ignore_a_variable_get_an_exact_zero_partial():
    m = COMPLEX_PLANT.model(3.0, (0.4, 0.0))
    assert (m.df_dt, m.db_dt, m.db_dx2, m.df_dx2) == (0.0, 0.0, 0.0, 0.0)
    assert math.copysign(1.0, m.db_dx2) == 1.0  # no negative zero


def test_a_time_varying_model_gets_its_time_partials():
    plant = model_from(lambda t, x1, x2: np.sin(2.0 * t) * x1, lambda t, x1, x2: 1.0 + 0.5 * np.cos(t) * x2)
    m = plant.model(0.7, (0.3, -2.0))
    assert m.df_dt == pytest.approx(2.0 * math.cos(1.4) * 0.3, rel=1e-14)
    assert m.db_dt == pytest.approx(-0.5 * math.sin(0.7) * -2.0, rel=1e-14)
    assert m.db_dx2 == pytest.approx(0.5 * math.cos(0.7), rel=1e-14)


# model_from: central differences --------------------------------------------------------------------


def third_derivative(name, var, t, x1, x2, radius):
    """max |g'''| over [v - radius, v + radius], from second differences of the analytic partial."""
    step = 1e-3
    out = 0.0
    for centre in (-radius, 0.0, radius):

        def partial(shift, centre=centre):
            x = [x1, x2]
            x[var] += centre + shift
            return getattr(PENDULUM.model(t, tuple(x)), name)

        out = max(out, abs(partial(step) - 2.0 * partial(0.0) + partial(-step)) / step**2)
    return out


def test_central_differences_meet_their_predicted_accuracy():
    """|D(h) - g'| <= h^2 |g'''| / 6 + 4 eps |g| / h with h = cbrt(eps) max(1, |v|), where |g| is
    the size of the terms summed (the rounding is relative to them, not to a cancelled f).
    Measured on these points: the worst ratio to the prediction is 0.997 for df/dx1 (the
    truncation term is then the whole error), 0.17 for df/dx2, 0.28 for db/dx1; the factor 1.5
    covers the estimate of g''' and the h^4 term."""
    rng = np.random.default_rng(29)
    worst = dict.fromkeys(("df_dx1", "df_dx2", "db_dx1"), 0.0)
    for _ in range(300):
        t, x1, x2 = rng.uniform(0.0, 20.0), rng.uniform(-1.3, 1.3), rng.uniform(-6.0, 6.0)
        got, want = CENTRAL_PLANT.model(t, (x1, x2)), PENDULUM.model(t, (x1, x2))
        terms = (
            G * (MC + MP) * abs(math.sin(x1)) + MP * LP * x2**2 * abs(math.sin(x1) * math.cos(x1))
        ) / float(denominator(x1))
        scales = {"df_dx1": terms, "df_dx2": terms, "db_dx1": abs(want.b)}
        for name, var in (("df_dx1", 0), ("df_dx2", 1), ("db_dx1", 0)):
            h = CENTRAL_STEP * max(1.0, abs((x1, x2)[var]))
            predicted = central_difference_error(scales[name], third_derivative(name, var, t, x1, x2, h), h)
            error = abs(getattr(got, name) - getattr(want, name))
            worst[name] = max(worst[name], error / predicted)
        # f and b do not depend on t (nor b on x2): the differences are exactly zero.
        assert (got.df_dt, got.db_dt, got.db_dx2) == (0.0, 0.0, 0.0)
        assert (got.f, got.b) == (pytest.approx(want.f, rel=1e-14), pytest.approx(want.b, rel=1e-14))
    assert dict(CENTRAL_PLANT.method) == {"f": CENTRAL, "b": CENTRAL}
    assert max(worst.values()) <= 1.5, worst


def test_central_differences_are_accurate_to_about_1e_10():
    """The headline figure of the docstring: eps^(2/3) = 3.7e-11 of the scale."""
    rng = np.random.default_rng(3)
    for _ in range(200):
        t, x = rng.uniform(0.0, 20.0), (rng.uniform(-1.3, 1.3), rng.uniform(-6.0, 6.0))
        got, want = values(CENTRAL_PLANT.model(t, x)), values(PENDULUM.model(t, x))
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)


# model_from: which method, and why ------------------------------------------------------------------


def test_the_method_is_chosen_per_function_and_reported():
    plant = model_from(f_math, b_numpy)
    assert dict(plant.method) == {"f": None, "b": None}  # decided at the first model call
    plant.model(0.0, (0.5, -1.0))
    assert dict(plant.method) == {"f": CENTRAL, "b": COMPLEX}
    assert "TypeError" in plant.method_reason["f"]
    assert "central-difference" in repr(plant) and "complex-step" in repr(plant)


@pytest.mark.parametrize(
    "f",
    [
        lambda t, x1, x2: np.abs(x1) * x2,  # accepts complex input, returns the modulus
        lambda t, x1, x2: abs(x1) * x2,
        lambda t, x1, x2: np.real(x1) * x2,
        lambda t, x1, x2: np.float64(x1) * x2,  # ComplexWarning: the imaginary part dropped
    ],
)
def test_a_function_that_drops_imaginary_parts_falls_back_to_central_differences(f):
    plant = model_from(f, b_numpy)
    m = plant.model(0.0, (0.5, -1.0))
    assert plant.method["f"] == CENTRAL
    assert m.df_dx1 == pytest.approx(-1.0, rel=1e-9) and m.df_dx2 == pytest.approx(0.5, rel=1e-9)


def test_cmath_functions_take_the_complex_step():
    """cmath returns complex numbers even for real input: their zero imaginary part is dropped."""
    plant = model_from(
        lambda t, x1, x2: cmath.sin(x1) * x2 + cmath.exp(0.1 * t), lambda t, x1, x2: 1.0 + cmath.cos(x1) ** 2
    )
    m = plant.model(2.0, (0.5, -1.5))
    assert dict(plant.method) == {"f": COMPLEX, "b": COMPLEX}
    assert (m.f, m.df_dx1, m.df_dx2) == (
        pytest.approx(math.sin(0.5) * -1.5 + math.exp(0.2), rel=1e-15),
        pytest.approx(math.cos(0.5) * -1.5, rel=1e-15),
        pytest.approx(math.sin(0.5), rel=1e-15),
    )
    assert m.df_dt == pytest.approx(0.1 * math.exp(0.2), rel=1e-15)
    assert m.db_dx1 == pytest.approx(-2.0 * math.cos(0.5) * math.sin(0.5), rel=1e-15)
    with pytest.raises(dsmc.DsmcError, match="returned a complex value"):
        model_from(lambda t, x1, x2: cmath.sqrt(x1), b_numpy).model(0.0, (-1.0, 0.0))


def test_a_branch_on_the_state_falls_back_to_central_differences():
    plant = model_from(lambda t, x1, x2: x1**2 if x1 > 0 else -(x1**2), b_numpy)
    assert plant.model(0.0, (0.5, 0.0)).df_dx1 == pytest.approx(1.0, rel=1e-9)
    assert plant.method["f"] == CENTRAL


def test_forcing_the_complex_step_on_a_math_function_raises():
    plant = model_from(f_math, b_numpy, method="complex")
    with pytest.raises(dsmc.DsmcError, match="f does not accept complex input"):
        plant.model(0.0, (0.5, -1.0))


def test_forcing_central_differences_on_numpy_functions():
    plant = model_from(f_numpy, b_numpy, method="central", step=1e-5)
    assert dict(plant.method) == {"f": CENTRAL, "b": CENTRAL}
    np.testing.assert_allclose(
        values(plant.model(0.0, (0.5, -1.0))), values(PENDULUM.model(0.0, (0.5, -1.0))), rtol=1e-8
    )


# model_from: a complete plant for simulate -------------------------------------------------------------


def paper_run(plant):
    controller = dsmc.Controller(dsmc.Gains.paper(), terminal_time=1.0)
    return dsmc.simulate(controller, plant, dsmc.Sine.paper(), [0.5, -1.0], horizon=10.0, dt=1e-3)


@pytest.fixture(scope="module")
def builtin_run():
    return paper_run(dsmc.InvertedPendulum())


@pytest.mark.parametrize("method", ["auto", "central"])
def test_the_paper_study_through_model_from_equals_the_builtin_run(builtin_run, method):
    """Measured: 3e-16 rad (complex step), 6e-14 rad (central differences)."""
    plant = model_from(f_numpy, b_numpy, d=d_paper, method=method)
    run = paper_run(plant)
    np.testing.assert_allclose(run.t, builtin_run.t, rtol=0, atol=0)
    assert np.max(np.abs(run.x[:, 0] - builtin_run.x[:, 0])) <= 1e-9
    assert abs(builtin_run.e[-1]) < 1e-3


def test_acceleration_adds_the_disturbance():
    plant = model_from(f_numpy, b_numpy, d=d_paper)
    for t, x, u in [(0.0, (0.5, -1.0), 2.0), (3.3, (-0.2, 0.7), -5.0)]:
        assert plant.acceleration(t, x, u) == pytest.approx(PENDULUM.acceleration(t, x, u), rel=1e-14)
    nominal = model_from(f_numpy, b_numpy)
    m = PENDULUM.model(1.0, (0.5, -1.0))
    assert nominal.acceleration(1.0, (0.5, -1.0), 2.0) == pytest.approx(m.f + 2.0 * m.b, rel=1e-14)


# model_from: validation -------------------------------------------------------------------------------


def test_non_callables_are_refused():
    with pytest.raises(TypeError, match="f must be a callable"):
        model_from(1.0, b_numpy)
    with pytest.raises(TypeError, match="d must be a callable"):
        model_from(f_numpy, b_numpy, d="0.3 cos x1")


@pytest.mark.parametrize("kwargs", [{"method": "forward"}, {"step": 0.0}, {"step": math.nan}, {"step": 2.0}])
def test_bad_settings_are_refused(kwargs):
    with pytest.raises(dsmc.DsmcError):
        model_from(f_numpy, b_numpy, **kwargs)


def test_a_non_finite_value_names_the_function_and_the_point():
    plant = model_from(f_numpy, lambda t, x1, x2: math.nan if x1 == 0.0 else 1.0)
    with pytest.raises(dsmc.DsmcError, match=r"b\(t=0.0, x1=0.0, x2=1.5\) = nan"):
        plant.model(0.0, (0.0, 1.5))
    with np.errstate(divide="ignore"):
        with pytest.raises(dsmc.DsmcError, match=r"b\(t=0.0, x1=0.0, x2=1.5\)"):
            model_from(f_numpy, lambda t, x1, x2: np.float64(1.0) / x1).model(0.0, (0.0, 1.5))


def test_a_non_finite_partial_names_the_function_and_the_variable():
    plant = model_from(lambda t, x1, x2: 1e308 if x1 > 0.0 else -1e308, b_numpy)  # a jump: infinite slope
    with np.errstate(over="ignore"):
        with pytest.raises(dsmc.DsmcError, match=r"df/dx1 at t=0.0, x1=0.0, x2=0.0 is not finite"):
            plant.model(0.0, (0.0, 0.0))


def test_central_differences_stepping_out_of_the_domain_name_the_point():
    plant = model_from(lambda t, x1, x2: np.sqrt(x1), b_numpy)
    with np.errstate(invalid="ignore"):
        with pytest.raises(dsmc.DsmcError, match=r"f\(t=0.0, x1=-6.0\d*e-06, x2=0.0\) = .*nan"):
            plant.model(0.0, (0.0, 0.0))


def test_a_non_finite_disturbance_names_d():
    plant = model_from(f_numpy, b_numpy, d=lambda t, x1, x2, u: math.inf)
    with pytest.raises(dsmc.DsmcError, match=r"^d\(t=1.0"):
        plant.acceleration(1.0, (0.1, 0.2), 0.0)


def test_a_bad_state_is_refused():
    with pytest.raises(dsmc.DsmcError, match="x must be the state"):
        COMPLEX_PLANT.model(0.0, (0.1, 0.2, 0.3))
    with pytest.raises(dsmc.DsmcError, match="t must be finite"):
        COMPLEX_PLANT.model(math.nan, (0.1, 0.2))


def test_an_exception_in_simulate_is_raised_again():
    plant = model_from(f_numpy, lambda t, x1, x2: math.nan if t > 0.5 else 1.0)
    with pytest.raises(dsmc.DsmcError, match=r"^b\(t="):
        paper_run(plant)


# check_model ---------------------------------------------------------------------------------------


class Forgetful:
    """The pendulum with one partial left out (the trap a default of 0 sets)."""

    def __init__(self, left_out):
        self.left_out = left_out

    def model(self, t, x):
        m = PENDULUM.model(t, x)
        fields = {name: getattr(m, name) for name in FIELDS if name != self.left_out}
        return dsmc.Model(**fields)

    def acceleration(self, t, x, u):
        return PENDULUM.acceleration(t, x, u)


def grid():
    x1, x2 = np.meshgrid(np.linspace(-1.2, 1.2, 7), np.linspace(-4.0, 4.0, 5))
    return np.linspace(0.0, 10.0, x1.size), np.column_stack([x1.ravel(), x2.ravel()])


def test_check_model_warns_naming_df_dx2_when_it_is_left_out():
    t, states = grid()
    with pytest.warns(UserWarning, match=r"check_model: df_dx2 is off by up to 0\.") as record:
        report = check_model(Forgetful("df_dx2"), t, states)
    assert len(record) == 1
    assert report.off == ("df_dx2",) and not report.ok
    assert report["df_dx2"].max_rel == 1.0  # reported 0 where it is not
    assert report["df_dx2"].worst_ratio > 1e6


@pytest.mark.parametrize("left_out", ["df_dx1", "db_dx1"])
def test_check_model_names_any_partial_left_out(left_out):
    t, states = grid()
    with pytest.warns(UserWarning, match=left_out):
        assert check_model(Forgetful(left_out), t, states).off == (left_out,)


@pytest.mark.parametrize(
    "plant", [PENDULUM, COMPLEX_PLANT, CENTRAL_PLANT], ids=["builtin", "complex", "central"]
)
def test_check_model_is_silent_on_a_correct_plant(plant):
    t, states = grid()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        report = check_model(plant, t, states)
    assert report.ok and report.off == ()
    assert report.points == len(states)
    # Correct partials sit at 1/10 of the tolerance at most: where truncation dominates, the
    # Richardson term is D(h)'s error itself (the factor 10 is the safety); elsewhere less.
    assert max(p.worst_ratio for p in report.partials.values()) <= 0.11
    assert "all partials agree" in str(report)


@settings(max_examples=25, deadline=None)
@given(t=times, x1=angles, x2=rates)
@example(t=0.0, x1=5e-324, x2=6.0)  # subnormal x1: df_dx2 = -5e-324 against a difference of 0
def test_check_model_is_silent_on_the_pendulum_anywhere(t, x1, x2):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_model(PENDULUM, t, [x1, x2]).ok


def test_check_model_flags_a_partial_that_is_slightly_wrong():
    """A 1e-6 relative error is far above the difference's own error (about 1e-10)."""

    class Slightly:
        def model(self, t, x):
            m = PENDULUM.model(t, x)
            fields = {name: getattr(m, name) for name in FIELDS}
            fields["db_dx1"] *= 1.0 + 1e-6
            return dsmc.Model(**fields)

    t, states = grid()
    with pytest.warns(UserWarning, match="db_dx1"):
        report = check_model(Slightly(), t, states)
    assert report.off == ("db_dx1",)
    assert report["db_dx1"].max_rel == pytest.approx(1e-6, rel=1e-3)
    # ... and rtol lets it through.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_model(Slightly(), t, states, rtol=1e-5).ok


def test_check_model_reports_where_and_does_not_warn_when_asked_not_to():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        report = check_model(Forgetful("df_dx2"), [0.0, 1.0], [[0.5, 0.1], [0.5, 3.0]], warn=False)
    worst = report["df_dx2"]
    assert worst.max_abs_at.x == (0.5, 3.0) and worst.max_abs_at.t == 1.0 and worst.max_abs_at.index == ()
    assert worst.reported == 0.0 and worst.estimate == pytest.approx(
        PENDULUM.model(1.0, (0.5, 3.0)).df_dx2, rel=1e-8
    )
    assert worst.max_abs == pytest.approx(abs(worst.estimate), rel=1e-12)
    assert "df_dx2" in str(report) and "off" in str(report)


def test_check_model_validates_its_arguments():
    with pytest.raises(TypeError, match="model"):
        check_model(object(), 0.0, [0.1, 0.2])
    with pytest.raises(dsmc.DsmcError, match="states"):
        check_model(PENDULUM, 0.0, [[0.1, 0.2, 0.3]])
    with pytest.raises(dsmc.DsmcError, match="t must be one time or 2 times"):
        check_model(PENDULUM, [0.0, 1.0, 2.0], [[0.1, 0.2], [0.3, 0.4]])
    with pytest.raises(dsmc.DsmcError, match="rtol"):
        check_model(PENDULUM, 0.0, [0.1, 0.2], rtol=-1.0)

    class Scalar:
        def model(self, t, x):
            return PENDULUM.model(t, (0.1, 0.2))

    with pytest.raises(dsmc.DsmcError, match="expected a dsmc.MultiModel with 1 channels"):
        check_model(Scalar(), 0.0, [[[0.1], [0.2]]])


# N channels ------------------------------------------------------------------------------------------

A, C, E, W, K = 3.0, 0.4, 0.5, 2.0, 0.7


def f_two(t, q, v):
    """A two-channel f coupled through both positions and rates."""
    return np.array(
        [
            -A * np.sin(q[0]) + C * q[1] * v[1] + E * np.sin(W * t),
            q[0] * v[0] ** 2 - K * q[1] ** 3 + np.cos(q[0] + q[1]),
        ]
    )


def b_two(t, q, v):
    return np.array(
        [[2.0 + 0.5 * np.cos(q[1]), 0.3 * np.sin(q[0]) + 0.1 * t], [0.2 * v[0], 1.5 + 0.25 * v[1] ** 2]]
    )


def d_two(t, q, v, u):
    return np.array([0.2 * np.cos(q[0]) + 0.1 * np.sin(t), 0.1 * np.sin(2.0 * t) * u[1]])


class TwoChannel:
    """The same plant with its Jacobians in closed form."""

    def model(self, t, x):
        (q0, q1), (v0, v1) = x
        s = math.sin(q0 + q1)
        zero = np.zeros((2, 2))
        db_dx1 = np.array([[[0.0, 0.3 * math.cos(q0)], [0.0, 0.0]], [[-0.5 * math.sin(q1), 0.0], [0.0, 0.0]]])
        db_dx2 = np.array([[[0.0, 0.0], [0.2, 0.0]], [[0.0, 0.0], [0.0, 0.5 * v1]]])
        db_dt = zero.copy()
        db_dt[0, 1] = 0.1
        return dsmc.MultiModel(
            f=f_two(t, x[0], x[1]),
            b=b_two(t, x[0], x[1]),
            df_dx1=[[-A * math.cos(q0), C * v1], [v0**2 - s, -3.0 * K * q1**2 - s]],
            df_dx2=[[0.0, C * q1], [2.0 * q0 * v0, 0.0]],
            df_dt=[E * W * math.cos(W * t), 0.0],
            db_dx1=db_dx1,
            db_dx2=db_dx2,
            db_dt=db_dt,
        )

    def acceleration(self, t, x, u):
        return f_two(t, x[0], x[1]) + b_two(t, x[0], x[1]) @ np.asarray(u) + d_two(t, x[0], x[1], u)


MULTI_FIELDS = ("f", "b", *PARTIALS)
TWO = TwoChannel()


def multi_values(model):
    return np.concatenate([np.ravel(getattr(model, name)) for name in MULTI_FIELDS])


@settings(max_examples=150, deadline=None)
@given(t=times, q=st.tuples(angles, angles), v=st.tuples(rates, rates))
# f_0 = -1.79 + 1.48 - 0.14 there: its rounding is far larger than |f_0| suggests, and "auto" once
# took the complex step's exact partials for wrong.
@example(t=25.46875, q=(0.640625, 0.640625), v=(0.0, 5.78125))
def test_model_from_multi_reproduces_closed_form_jacobians(t, q, v):
    plant = model_from_multi(f_two, b_two, channels=2)
    x = np.array([q, v])
    np.testing.assert_allclose(
        multi_values(plant.model(t, x)), multi_values(TWO.model(t, x)), rtol=1e-12, atol=1e-12
    )
    assert dict(plant.method) == {"f": COMPLEX, "b": COMPLEX}


def test_model_from_multi_by_central_differences():
    plant = model_from_multi(f_two, b_two, channels=2, method="central")
    x = np.array([[0.3, -0.8], [1.2, -2.0]])
    np.testing.assert_allclose(
        multi_values(plant.model(1.5, x)), multi_values(TWO.model(1.5, x)), rtol=1e-9, atol=1e-9
    )
    assert dict(plant.method) == {"f": CENTRAL, "b": CENTRAL}


def test_model_from_multi_reproduces_decoupled_pendulums():
    pendulums = dsmc.DecoupledPendulums([dsmc.InvertedPendulum(), dsmc.InvertedPendulum()])

    def f(t, q, v):
        return f_numpy(t, q, v)  # elementwise: one pendulum per channel

    def b(t, q, v):
        return np.diag(b_numpy(t, q, v))

    plant = model_from_multi(f, b, channels=2)
    x = np.array([[0.5, -0.3], [-1.0, 2.0]])
    np.testing.assert_allclose(
        multi_values(plant.model(0.0, x)), multi_values(pendulums.model(0.0, x)), rtol=1e-12, atol=1e-12
    )


def multi_states():
    rng = np.random.default_rng(6)
    return rng.uniform(0.0, 5.0, 20), np.stack(
        [rng.uniform(-1.0, 1.0, (20, 2)), rng.uniform(-3.0, 3.0, (20, 2))], axis=1
    )


@pytest.mark.parametrize("method", ["auto", "central"])
def test_check_model_is_silent_on_correct_two_channel_plants(method):
    t, states = multi_states()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert check_model(TWO, t, states).ok
        assert check_model(model_from_multi(f_two, b_two, channels=2, method=method), t, states).ok


@pytest.mark.parametrize(
    ("left_out", "index"), [("df_dx2", (0, 1)), ("db_dx1", (1, 0, 0)), ("db_dt", (0, 1))]
)
def test_check_model_names_a_wrong_jacobian_entry(left_out, index):
    class Wrong(TwoChannel):
        def model(self, t, x):
            m = super().model(t, x)
            fields = {name: np.array(getattr(m, name)) for name in MULTI_FIELDS}
            fields[left_out][index] = 0.0
            return dsmc.MultiModel(**fields)

    t, states = multi_states()
    with pytest.warns(UserWarning, match=rf"{left_out} is off") as record:
        report = check_model(Wrong(), t, states)
    assert report.off == (left_out,)
    assert report[left_out].worst_at.index == index
    assert str(list(index)) in str(record[0].message)


def test_the_two_channel_plant_through_model_from_multi_simulates_like_the_closed_form():
    plant = model_from_multi(f_two, b_two, channels=2, d=d_two)
    reference = [dsmc.Sine(0.5), dsmc.Sine(0.3, omega=1.5, offset=0.4)]
    x0 = [[0.2, 0.6], [0.0, 0.0]]

    def run(p):
        controller = dsmc.Controller(dsmc.Gains.paper(), channels=2)
        return dsmc.simulate(controller, p, reference, x0, horizon=5.0, dt=1e-3)

    auto, closed = run(plant), run(TWO)
    assert np.max(np.abs(auto.x1 - closed.x1)) <= 1e-9
    assert np.max(np.abs(auto.x2 - closed.x2)) <= 1e-9
    x = np.array([[0.1, 0.2], [0.3, 0.4]])
    np.testing.assert_allclose(
        plant.acceleration(1.0, x, [1.0, -2.0]), TWO.acceleration(1.0, x, [1.0, -2.0]), rtol=1e-14
    )


def test_model_from_multi_validates():
    with pytest.raises(dsmc.DsmcError, match="channels"):
        model_from_multi(f_two, b_two, channels=0)
    plant = model_from_multi(f_two, b_two, channels=2)
    with pytest.raises(dsmc.DsmcError, match=r"shape \(2, 2\)"):
        plant.model(0.0, [0.1, 0.2])
    wrong = model_from_multi(lambda t, q, v: np.zeros(3), b_two, channels=2)
    with pytest.raises(
        dsmc.DsmcError, match=r"f\(t=0.0, x1=\[0.1, 0.2\], x2=\[0.0, 0.0\]\) returned shape \(3,\)"
    ):
        wrong.model(0.0, [[0.1, 0.2], [0.0, 0.0]])
    assert "2 channels" in repr(plant)


def test_eps_and_the_default_step():
    assert CENTRAL_STEP == pytest.approx(6.055e-6, rel=1e-3) and EPS == np.finfo(float).eps


def test_the_first_step_with_a_python_plant_checks_it_once():
    plant, x = Forgetful("df_dx2"), np.array([0.5, -1.0])
    controller = dsmc.Controller.paper()
    with pytest.warns(UserWarning, match=r"check_model: df_dx2 is off"):
        controller.step(0.0, x, dsmc.Sine.paper(), plant, 1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        controller.step(1e-3, x, dsmc.Sine.paper(), plant, 1e-3)  # the same plant: not again
        dsmc.Controller.paper().step(0.0, x, dsmc.Sine.paper(), Forgetful("df_dx2"), 1e-3, check_model=False)
        dsmc.Controller.paper().step(0.0, x, dsmc.Sine.paper(), Forgetful(None), 1e-3)  # a correct plant
