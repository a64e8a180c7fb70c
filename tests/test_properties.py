"""hypothesis property tests on Controller.step inputs: random gains, states, models, references,
accelerations and dt, against invariants and the independent law of numpy_reference.py."""

from __future__ import annotations

import math
import sys

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import dsmc
import numpy_reference as ref

EPS = sys.float_info.epsilon


def between(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def controllers(draw):
    """(Controller, numpy_reference.Law) with the same random, valid parameters: the paper's
    adaptation (22), or the recommended one sized from random bounds on |d|, |d'| and the
    disturbance's period (leakage 1 / (5 period), chi^ <= 2 Lambda_max)."""
    gains = {k: draw(between(0.1, 10.0)) for k in ("kp", "ki", "kd", "g1", "g2")}
    gains |= {"gamma": draw(between(0.0, 20.0)), "kappa": draw(between(0.0, 20.0)), "eta": draw(between(0.05, 0.95))}
    psi = draw(between(0.1, 10.0))
    phi = draw(st.one_of(st.none(), between(0.01, 1.0)))
    T = draw(between(0.5, 3.0))
    switching = {"switching": "sign"} if phi is None else {"phi": phi}
    limit = draw(st.one_of(st.none(), between(0.5, 50.0)))
    if draw(st.booleans()):
        adaptation = {"adaptation": "paper"}
    else:
        adaptation = {
            "adaptation": "recommended", "d_max": draw(between(0.01, 2.0)), "d_rate_max": draw(between(0.01, 2.0)),
            "disturbance_period": draw(between(0.5, 10.0)),
        }
    controller = dsmc.Controller(
        dsmc.Gains(**gains), terminal_time=T, psi=psi, output_limit=limit, **switching, **adaptation
    )
    if adaptation["adaptation"] == "recommended":
        bound = 2.0 * dsmc.Gains(**gains).lambda_bound(adaptation["d_max"], adaptation["d_rate_max"])
        assert controller.chi_hat_max == bound
        assert controller.leakage == 1.0 / (5.0 * adaptation["disturbance_period"])
    else:
        assert (controller.chi_hat_max, controller.leakage) == (None, 0.0)
    return controller, ref.Law(**gains, psi=psi, phi=phi, leakage=controller.leakage)


def chi_hat_rate(controller: dsmc.Controller, sigma: float, chi_hat: float) -> float:
    """chi^' of the controller's adaptation at sigma and chi^: psi |sigma| less the leakage
    rho (chi^ - chi^(0)), and no growth at the bound (the same float operations as the core)."""
    rate = controller.psi * abs(sigma) - controller.leakage * (chi_hat - controller.chi_hat0)
    if controller.chi_hat_max is not None and chi_hat >= controller.chi_hat_max and rate > 0.0:
        return 0.0
    return rate


states = st.tuples(between(-2.0, 2.0), between(-5.0, 5.0))
references = st.tuples(between(-2.0, 2.0), between(-2.0, 2.0), between(-2.0, 2.0), between(-2.0, 2.0))
accelerations = st.one_of(st.none(), between(-50.0, 50.0))
dts = between(1e-5, 0.1)


@st.composite
def models(draw):
    """A random nominal model with |b| >= 0.1 (far from singular)."""
    b = draw(between(0.1, 5.0)) * draw(st.sampled_from([-1.0, 1.0]))
    values = {k: draw(between(-50.0, 50.0)) for k in ("f", "df_dx1", "df_dx2", "df_dt", "db_dx1", "db_dx2", "db_dt")}
    return dsmc.Model(b=b, **values)


def model_tuple(m):
    return (m.f, m.b, m.df_dx1, m.df_dx2, m.df_dt, m.db_dx1, m.db_dx2, m.db_dt)


@settings(max_examples=300, deadline=None)
@given(controllers(), states, references, models(), accelerations, dts)
def test_the_first_step_starts_on_the_surface(pair, x, r, model, acceleration, dt):
    """The terminal function is fixed at the first step so that s = s' = sigma = 0 there."""
    controller, _ = pair
    out = controller.step(0.0, x, r, model, dt, acceleration=acceleration)
    assert out.s == 0.0 and out.s_dot == 0.0 and out.sigma == 0.0
    assert (out.l, out.l_dot, out.l_ddot) == (out.e, out.e_dot, out.acceleration - r[2])
    if acceleration is None:
        assert out.acceleration == model.nominal_acceleration(controller.u0)
    else:
        assert out.acceleration == acceleration


@settings(max_examples=300, deadline=None)
@given(controllers(), states, references, models(), between(0.0, 4.0), states, references, models(), accelerations, dts)
def test_step_agrees_with_the_independent_law(pair, x0, r0, m0, t1, x1, r1, m1, acceleration, dt):
    """A later step's s, sigma and u' against numpy_reference.Law at the controller's state.

    Tolerance: the sums carry a rounding error below ~30 eps of the magnitude bound of each
    expression (Law.terms(bound=True)); the reference's quintic, solved by LU, adds ~1e3 eps
    relative for T in [0.5, 3]. So 1e-12 of the bound (about 4500 eps) covers both, and the
    division by kd g2 b scales u' and its bound alike. u' also carries sigma's error through the
    reaching and switching terms (their slopes times sigma's tolerance); within twice that
    tolerance of 0 the sign of sigma is not determined by the arithmetic, and u' is not compared."""
    controller, law = pair
    first = controller.step(0.0, x0, r0, m0, dt)
    terminal = ref.Terminal(first.e, first.e_dot, first.acceleration - r0[2], controller.terminal_time)
    state = controller.state
    # The controller's time is its own, dt since the fit: l is evaluated there, not at t1 (which
    # nothing uses here: the reference is given as values, the model as a Model).
    assert controller.elapsed == dt
    out = controller.step(t1, x1, r1, m1, dt, acceleration=acceleration)
    a = m1.nominal_acceleration(state.u) if acceleration is None else acceleration
    args = (*x1, a, state.u, state.integral_s, state.chi_hat, r1, terminal(dt), model_tuple(m1))
    braces, gain, s, _, sigma = law.terms(*args)
    bound_braces, _, bound_s, _, bound_sigma = law.terms(*args, bound=True)
    # The reference's LU-solved quintic errs relative to its coefficients' scale, not to |l|, which
    # can be ~0 (e.g. at tau = 0 with e0 = e0' = 0): add that scale, carried through s and sigma.
    T = controller.terminal_time
    scale = abs(first.e) + abs(first.e_dot) * T + abs(first.acceleration - r0[2]) * T * T
    l_scale_s = law.g1 * scale + law.g2 * scale / T
    l_scale_sigma = law.kp * l_scale_s + law.kd * (law.g1 * scale / T + law.g2 * scale / T**2)
    assert abs(out.s - s) <= 1e-12 * (bound_s + l_scale_s)
    sigma_tolerance = 1e-12 * (bound_sigma + l_scale_sigma)
    assert abs(out.sigma - sigma) <= sigma_tolerance
    u_dot = -sum(braces) / gain
    if out.saturated:
        assert out.u_dot == 0.0 and out.chi_hat_dot == 0.0
    elif abs(sigma) > 2 * sigma_tolerance:
        l_scale_braces = (
            law.kp * (law.g1 * scale / T + law.g2 * scale / T**2)
            + law.ki * l_scale_s
            + law.kd * (law.g1 * scale / T**2 + law.g2 * scale / T**3)
        )
        # sigma's own error reaches the braces through its three terms: kappa |sigma|^eta (slope
        # kappa eta |sigma|^(eta - 1), steep for a small sigma and eta), gamma sigma, and chi^
        # sat(sigma / phi) (slope chi^ / phi; sgn is flat away from 0).
        slope = law.kappa * law.eta * (abs(sigma) - sigma_tolerance) ** (law.eta - 1.0) + law.gamma
        if law.phi is not None:
            slope += state.chi_hat / law.phi
        tolerance = 1e-12 * (sum(bound_braces) + l_scale_braces) + slope * sigma_tolerance
        assert abs(out.u_dot - u_dot) <= tolerance / abs(gain)
        assert out.chi_hat_dot == chi_hat_rate(controller, out.sigma, state.chi_hat)


@settings(max_examples=300, deadline=None)
@given(controllers(), states, references, models(), st.lists(st.tuples(states, references, models(), dts), max_size=5))
def test_step_integrates_by_explicit_euler_within_the_limit(pair, x0, r0, m0, later):
    """After each step: u = clamp(u + dt u'), int(s) += dt s (held while saturated), chi^ += dt chi^'
    projected onto [0, chi_hat_max] (the same float operations, so exactly), |u| within the output
    limit, chi^ never decreasing under the paper's law and never past the bound otherwise."""
    controller, _ = pair
    steps = [(x0, r0, m0, 1e-3), *later]
    for k, (x, r, model, dt) in enumerate(steps):
        before = controller.state
        out = controller.step(k * 0.01, x, r, model, dt)
        after = controller.state
        u = before.u + dt * out.u_dot
        if controller.output_limit is not None:
            u = min(max(u, -controller.output_limit), controller.output_limit)
            assert abs(after.u) <= controller.output_limit
        assert after.u == u == out.u
        # Anti-windup: int(s) is held, like u' and chi^', while the output limit holds u.
        assert after.integral_s == before.integral_s + (0.0 if out.saturated else dt * out.s)
        chi_hat = max(before.chi_hat + dt * out.chi_hat_dot, 0.0)
        if controller.chi_hat_max is None:
            assert after.chi_hat == chi_hat >= before.chi_hat  # the paper's law (22) never decreases
        else:
            assert after.chi_hat == min(chi_hat, controller.chi_hat_max) <= controller.chi_hat_max
        if not out.saturated:
            assert out.chi_hat_dot == chi_hat_rate(controller, out.sigma, before.chi_hat)
        assert out.chi_hat == before.chi_hat
        parts = (out.u_dot_equivalent, out.u_dot_reaching, out.u_dot_switching)
        if not out.saturated:
            assert abs(out.u_dot - sum(parts)) <= 4 * EPS * sum(map(abs, parts))


anything = st.floats(allow_nan=True, allow_infinity=True)


@settings(max_examples=500, deadline=None)
@given(
    st.tuples(anything, anything),
    st.tuples(anything, anything, anything, anything),
    st.one_of(st.none(), anything),
    anything,
    anything,
    st.floats(-2.0, 2.0),
)
def test_any_step_either_succeeds_finite_or_raises_with_the_state_unchanged(x, r, acceleration, dt, t, b):
    """Whatever the floats (NaN, inf, huge, dt <= 0, b near 0): a step returns finite outputs,
    or raises DsmcError and leaves the controller exactly as it was."""
    controller = dsmc.Controller()
    controller.step(0.0, (0.5, -1.0), (0.0, 0.5, 0.0, -0.5), dsmc.Model(f=1.0, b=1.0), 1e-3)
    before = controller.copy()
    model = dsmc.Model(f=2.0, b=b, df_dx1=1.0)
    try:
        out = controller.step(t, x, r, model, dt, acceleration=acceleration)
    except dsmc.DsmcError:
        assert controller == before and controller.elapsed == before.elapsed
        return
    values = [v for k, v in out.as_dict().items() if k != "saturated"]
    assert all(math.isfinite(v) for v in values)
    # t is not checked here: with the reference given as values and the model as a Model nothing
    # evaluates it (the controller's time comes from dt).
    assert dt > 0 and abs(b) >= controller.min_input_gain


@settings(max_examples=200, deadline=None)
@given(between(-1.5, 1.5), between(-6.0, 6.0), between(0.0, 20.0), between(-20.0, 20.0), between(1e-4, 0.05))
def test_pendulum_step_is_consistent_with_its_acceleration(x1, x2, t, u, dt):
    """One RK4 step moves the angle by dt x2 + dt^2/2 x2' + O(dt^3) (Taylor expansion)."""
    pendulum = dsmc.InvertedPendulum()
    x = pendulum.step([x1, x2], u, t, dt)
    a = pendulum.acceleration(t, [x1, x2], u)
    # RK4 matches the Taylor series to dt^4, so the gap to its second-order part is
    # dt^3/6 x1''' + O(dt^4). With u held, x1''' = fx1 x2 + fx2 x2' + bx1 x2 u + d'; on these
    # ranges |fx1| < 16, |fx2| < 0.5, |x2'| < 34, |bx1| < 1.4, |d'| < 6 (sampled on a grid), so
    # |x1'''| < 300; the bound allows 2000, room for the O(dt^4) rest at dt <= 0.05.
    assert abs(x[0] - (x1 + dt * x2 + dt * dt / 2 * a)) <= 2000 / 6 * dt**3
    assert np.all(np.isfinite(x))


def test_the_first_step_starts_on_the_surface_with_a_subnormal_error():
    # Found by the property above: halving e'' = -5e-324 for the quintic's c2 rounded it to 0.
    tiny = 5e-324
    for g2 in (0.5, 1.0):
        c = dsmc.Controller(dsmc.Gains(g2=g2, gamma=0.0, kappa=0.0, eta=0.5), terminal_time=1.0, switching="sign")
        out = c.step(0.0, (0.0, 0.0), (0.0, 0.0, tiny, 0.0), dsmc.Model(f=0.0, b=-1.0), 0.0625)
        assert (out.l, out.l_dot, out.l_ddot) == (out.e, out.e_dot, out.acceleration - tiny)
        assert out.s == 0.0 and out.s_dot == 0.0 and out.sigma == 0.0
