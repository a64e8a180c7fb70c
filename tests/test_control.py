"""dsmc.control.nlsys: the controller as a continuous-time python-control block, closed with a
python-control model of the paper's pendulum written here from eq. (29) and the paper's
disturbance, reproduces dsmc.simulate(..., mode="continuous")."""

from __future__ import annotations

import math
import subprocess
import sys

import control
import numpy as np
import pytest

import dsmc
import dsmc.control

X0 = (0.5, -1.0)


def pendulum_acceleration(t, x1, x2, u):
    """Eq. (29): mc = 1, mp = 0.1, l = 0.5, g = 9.8, with d = 0.3 cos x1 + 0.2 cos(pi t) + 0.1 sin(1.5 t) u."""
    mc, mp, length, g = 1.0, 0.1, 0.5, 9.8
    den = length * (4.0 / 3.0 * (mc + mp) - mp * math.cos(x1) ** 2)
    f = (g * (mc + mp) * math.sin(x1) - mp * length * x2**2 * math.sin(x1) * math.cos(x1)) / den
    b = math.cos(x1) / den
    d = 0.3 * math.cos(x1) + 0.2 * math.cos(math.pi * t) + 0.1 * math.sin(1.5 * t) * u
    return f + b * u + d


PLANT = control.nlsys(
    lambda t, x, u, p: np.array([x[1], pendulum_acceleration(t, x[0], x[1], u[0])]),
    lambda t, x, u, p: np.array([x[0], x[1], pendulum_acceleration(t, x[0], x[1], u[0])]),
    inputs=["u"],
    outputs=["x1", "x2", "x2_dot"],
    states=["x1", "x2"],
    name="pendulum",
)


def closed_loop(measured: bool):
    """The block and the pendulum, interconnected by signal names; and the block."""
    a0 = pendulum_acceleration(0.0, *X0, 0.0) if measured else None
    block = dsmc.control.nlsys(
        dsmc.Controller.paper(),
        dsmc.InvertedPendulum(),
        dsmc.Sine.paper(),
        x0=X0,
        acceleration0=a0,
        measured_acceleration=measured,
        outputs=["u", "sigma", "e"],
    )
    loop = control.interconnect(
        [PLANT, block],
        inplist=[],
        outlist=["pendulum.x1", "pendulum.x2", "dsmc.u", "dsmc.e", "dsmc.sigma"],
        ignore_outputs=[] if measured else ["pendulum.x2_dot"],
    )
    return loop, block


def simulated(horizon, dt, measured):
    return dsmc.simulate(
        dsmc.Controller.paper(),
        dsmc.InvertedPendulum(),
        dsmc.Sine.paper(),
        X0,
        horizon=horizon,
        dt=dt,
        mode="continuous",
        acceleration="measured" if measured else "nominal",
    )


@pytest.mark.parametrize("measured", [True, False])
def test_an_rk4_of_the_interconnection_is_simulate(measured):
    """The interconnection's right-hand side is the law simulate integrates: this test's own RK4
    along loop.dynamics, at simulate's dt and before the terminal time (where simulate splits its
    steps), gives simulate's samples to rounding."""
    loop, block = closed_loop(measured)
    dt, steps = 1e-3, 900
    z = np.concatenate([X0, block.x0])
    rhs = lambda t, z: loop.dynamics(t, z, [])  # noqa: E731
    xs = [z]
    for k in range(steps):
        t = k * dt
        k1 = rhs(t, z)
        k2 = rhs(t + dt / 2, z + dt / 2 * k1)
        k3 = rhs(t + dt / 2, z + dt / 2 * k2)
        k4 = rhs(t + dt, z + dt * k3)
        z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        xs.append(z)
    xs = np.array(xs)
    sim = simulated(steps * dt, dt, measured)
    assert np.abs(xs[:, :2] - sim.x).max() < 1e-12
    assert np.abs(xs[:, 2] - sim.u).max() < 1e-11 * np.abs(sim.u).max()
    # The block's outputs are the law's intermediates at each state.
    y = np.array([loop.output(k * dt, xs[k], []) for k in range(0, steps + 1, 100)])
    assert np.abs(y[:, 3] - sim.e[::100]).max() < 1e-12


def test_input_output_response_reproduces_continuous_simulate():
    """Through T = 1 s (where l''' jumps) to 3 s, solve_ivp (DOP853, rtol 1e-11) agrees with
    simulate to simulate's own RK4 error: the difference falls with simulate's dt (it is largest
    in the first millisecond, where |sigma|^(1/2) is not smooth) and not with the solver's
    tolerance. Measured: max |u - u_sim| 1.07e-5 at dt = 1 ms, 1.15e-6 at 0.25 ms; x1 2.0e-8,
    2.2e-9."""
    loop, block = closed_loop(measured=True)
    horizon = 3.0
    t = np.linspace(0.0, horizon, 3001)
    response = control.input_output_response(
        loop,
        t,
        0,
        X0=np.concatenate([X0, block.x0]),
        solve_ivp_method="DOP853",
        solve_ivp_kwargs={"rtol": 1e-11, "atol": 1e-12},
    )
    y = response.outputs
    differences = []
    for dt in (1e-3, 2.5e-4):
        sim = simulated(horizon, dt, measured=True)
        every = round(1e-3 / dt)
        differences.append(
            (np.abs(y[0] - sim.x[::every, 0]).max(), np.abs(y[2] - sim.u[::every]).max())
        )
    (x1_coarse, u_coarse), (x1_fine, u_fine) = differences
    assert x1_coarse < 3e-8 and u_coarse < 2e-5, differences
    assert x1_fine < x1_coarse / 4 and u_fine < u_coarse / 4, differences
    # And the loop tracks as the paper's does.
    assert np.abs(y[3][t >= 2.0]).max() < 5e-3


def test_bad_arguments_raise_dsmc_error():
    controller = dsmc.Controller.paper()
    plant, reference = dsmc.InvertedPendulum(), dsmc.Sine.paper()
    with pytest.raises(dsmc.DsmcError, match="x0"):
        dsmc.control.nlsys(controller, plant, reference)
    with pytest.raises(dsmc.DsmcError, match="outputs"):
        dsmc.control.nlsys(controller, plant, reference, x0=X0, outputs=["u", "nope"])
    with pytest.raises(dsmc.DsmcError, match="outputs"):
        dsmc.control.nlsys(controller, plant, reference, x0=X0, outputs=["s"])
    with pytest.raises(dsmc.DsmcError, match="x1"):
        dsmc.control.nlsys(controller, plant, reference, x0=(math.nan, 0.0))
    with pytest.raises(dsmc.DsmcError, match="t0"):
        dsmc.control.nlsys(controller, plant, reference, x0=X0, t0=math.inf)
    assert controller.elapsed is None  # the block fits a copy
    block = dsmc.control.nlsys(controller, plant, reference, x0=X0)
    with pytest.raises(dsmc.DsmcError, match="elapsed"):
        block.dynamics(-1.0, block.x0, X0)  # before the block's start t0 = 0


def test_rates_need_a_fitted_controller_and_change_nothing():
    c = dsmc.Controller.paper()
    args = (0.0, X0, dsmc.Sine.paper(), dsmc.InvertedPendulum())
    with pytest.raises(dsmc.DsmcError, match="not been started"):
        c.rates(*args, (0.0, 0.0, 0.0), 0.0)
    c.begin(*args)
    before = c.copy()
    with pytest.raises(dsmc.DsmcError, match="u"):
        c.rates(*args, (math.inf, 0.0, 0.0), 0.0)
    (du, ds, dchi), out = c.rates(*args, (0.0, 0.0, 0.0), 0.0)
    assert c == before and out.s == ds and abs(out.s) < 1e-15 and dchi == out.chi_hat_dot


def test_import_dsmc_does_not_import_control():
    code = "import sys, dsmc; assert 'control' not in sys.modules, 'dsmc imported control'"
    subprocess.run([sys.executable, "-c", code], check=True)
