"""The Python surface: names, defaults, fields, behaviour of each class and of simulate."""

from __future__ import annotations

import copy
import doctest
import math
import subprocess
import sys
import threading
import time
import tomllib

import numpy as np
import pytest

import dsmc
from conftest import REPO, X0


def test_all_names_exist_and_version_matches_cargo():
    assert sorted(dsmc.__all__) == sorted(set(dsmc.__all__))
    for name in dsmc.__all__:
        assert hasattr(dsmc, name), name
    workspace = tomllib.loads((REPO / "Cargo.toml").read_text())
    assert dsmc.__version__ == workspace["workspace"]["package"]["version"]


def test_every_public_item_has_a_docstring():
    for name in dsmc.__all__:
        item = getattr(dsmc, name)
        if name == "__version__":
            continue
        assert item.__doc__, name
        for attribute, member in vars(item).items() if isinstance(item, type) else []:
            if not attribute.startswith("_"):
                assert member.__doc__, f"{name}.{attribute}"


def test_package_docstring_example_runs():
    failures, tried = doctest.testmod(dsmc, verbose=False)
    assert tried > 0 and failures == 0


def test_gains():
    paper = dsmc.Gains.paper()
    expected = dict(kp=4.0, ki=2.0, kd=1.0, g1=5.0, g2=0.6, gamma=3.0, kappa=15.0, eta=0.6)
    assert paper.as_dict() == expected
    assert {k: getattr(paper, k) for k in expected} == expected
    assert dsmc.Gains() == paper
    custom = dsmc.Gains(kd=2.0, g2=1.2)
    assert (custom.kd, custom.g2, custom.kp) == (2.0, 1.2, 4.0) and custom != paper
    assert eval(repr(custom), {"Gains": dsmc.Gains}) == custom
    with pytest.raises(TypeError):
        dsmc.Gains(4.0)  # keyword-only
    with pytest.raises(AttributeError):
        paper.kp = 1.0  # frozen


def test_paper_controller_is_the_paper_with_the_open_choices():
    c = dsmc.Controller.paper()
    assert c.gains == dsmc.Gains.paper()
    assert (c.terminal_time, c.switching, c.phi, c.adaptive, c.psi, c.chi_hat0, c.chi) == (
        1.0, "saturation", 0.05, True, 4.5, 0.0, None,
    )
    assert (c.dead_zone, c.leakage, c.chi_hat_max) == (0.0, 0.0, None)  # the paper's law (22)
    assert (c.u0, c.output_limit, c.elapsed) == (0.0, None, None)
    assert c.min_input_gain == pytest.approx(math.sqrt(np.finfo(float).eps))
    assert (c.u, c.integral_s, c.chi_hat) == (0.0, 0.0, 0.0)
    assert dsmc.Controller.paper(2.0).terminal_time == 2.0
    assert c == dsmc.Controller(adaptation="paper") == dsmc.Controller(dsmc.Gains.paper(), adaptation="paper")


def test_controller_defaults_are_the_paper_with_the_recommended_adaptation():
    """Controller() is the paper's controller with chi^ projected onto chi^ <= 2 Lambda_max and
    leaking back at 1 / (5 period), Lambda_max = (kp g2 + kd g1) d_max + kd g2 d_rate_max (eq. 14)
    for the paper's pendulum: d_max = 1.2, d_rate_max = 1.6, period 2 pi / 1.5."""
    c = dsmc.Controller()
    paper = dsmc.Controller.paper()
    for name in ("gains", "terminal_time", "switching", "phi", "adaptive", "psi", "chi_hat0", "chi", "dead_zone",
                 "u0", "output_limit", "min_input_gain", "elapsed"):
        assert getattr(c, name) == getattr(paper, name), name
    g = dsmc.Gains.paper()
    lambda_max = (g.kp * g.g2 + g.kd * g.g1) * 1.2 + g.kd * g.g2 * 1.6
    assert lambda_max == pytest.approx(9.84) and g.lambda_bound(1.2, 1.6) == pytest.approx(lambda_max)
    assert c.chi_hat_max == pytest.approx(2 * lambda_max) and c.chi_hat_max == pytest.approx(19.68)
    assert c.leakage == pytest.approx(1.5 / (5 * 2 * math.pi))
    assert c == dsmc.Controller(adaptation="recommended") and c != paper
    # Sized for another plant: the bound follows d_max and d_rate_max, the leakage the period.
    other = dsmc.Controller(d_max=2.0, d_rate_max=3.0, disturbance_period=1.0)
    assert other.chi_hat_max == pytest.approx(2 * g.lambda_bound(2.0, 3.0)) and other.leakage == pytest.approx(0.2)


def test_fixed_chi_and_sign_switching():
    c = dsmc.Controller(switching="sign", chi=0.7, u0=0.3, output_limit=10.0)
    assert (c.switching, c.phi, c.adaptive, c.psi, c.chi_hat0, c.chi) == ("sign", None, False, None, None, 0.7)
    assert (c.dead_zone, c.leakage, c.chi_hat_max) == (None, None, None)
    assert (c.u, c.chi_hat, c.output_limit) == (0.3, 0.7, 10.0)
    c.step(0.0, X0, dsmc.Sine.paper(), dsmc.InvertedPendulum(), 1e-3)
    out = c.step(0.01, (0.49, -0.99), dsmc.Sine.paper(), dsmc.InvertedPendulum(), 1e-3)
    # Fixed chi: no adaptation; sign switching: the chi term is -(kd g2 b)^-1 chi sgn(sigma).
    assert out.chi_hat == 0.7 and out.chi_hat_dot == 0.0 and c.chi_hat == 0.7
    b = dsmc.InvertedPendulum().model(0.01, (0.49, -0.99)).b
    assert out.u_dot_switching == pytest.approx(-0.7 * np.sign(out.sigma) / (1.0 * 0.6 * b), rel=1e-15)


def test_saturation_switching_inside_the_boundary_layer():
    c = dsmc.Controller(phi=0.5, chi=2.0)
    c.step(0.0, X0, dsmc.Sine.paper(), dsmc.InvertedPendulum(), 1e-3)
    out = c.step(0.01, (0.49, -0.99), dsmc.Sine.paper(), dsmc.InvertedPendulum(), 1e-3)
    assert 0.0 < abs(out.sigma) < 0.5
    b = dsmc.InvertedPendulum().model(0.01, (0.49, -0.99)).b
    assert out.u_dot_switching == pytest.approx(-2.0 * (out.sigma / 0.5) / (0.6 * b), rel=1e-15)


def test_output_limit_holds_u_and_stops_adaptation():
    c = dsmc.Controller(output_limit=0.5)
    sim = dsmc.simulate(c, dsmc.InvertedPendulum(), dsmc.Sine.paper(), X0, horizon=3.0, dt=1e-3, mode="sampled")
    assert np.max(np.abs(sim.u)) <= 0.5 and sim.saturated.any()
    assert np.all(sim.u_dot[sim.saturated] == 0.0) and np.all(sim.chi_hat_dot[sim.saturated] == 0.0)


def test_drift_remedies_of_the_adaptive_gain():
    """The paper's chi^ only grows; each remedy of the core changes that as documented."""

    def chi_hat(adaptation="paper", **guard):
        controller = dsmc.Controller(adaptation=adaptation, **guard)
        sim = dsmc.simulate(controller, dsmc.InvertedPendulum(), dsmc.Sine.paper(), X0, horizon=10.0, dt=1e-3)
        return sim.chi_hat

    paper = chi_hat()
    assert np.all(np.diff(paper) >= 0.0)  # the paper's law (22) never decreases
    assert np.all(chi_hat(dead_zone=1.0) == 0.0)  # |sigma| < 0.17 < 1 on the whole run
    bounded = chi_hat(chi_hat_max=1.0)
    assert bounded.max() == 1.0 and paper.max() > 1.0
    leaky = chi_hat(leakage=0.5)
    assert leaky[-1] < paper[-1] and np.any(np.diff(leaky) < 0.0)  # it can decrease
    # The recommended adaptation is both: leaky, and bounded (well above what 10 s reach).
    recommended = chi_hat("recommended")
    assert recommended[-1] < paper[-1] and np.any(np.diff(recommended) < 0.0) and recommended.max() < 19.68


def test_reset_and_copy():
    c = dsmc.Controller.paper()
    first = c.step(0.0, X0, dsmc.Sine.paper(), dsmc.InvertedPendulum(), 1e-3)
    twin = c.copy()
    assert twin == c and twin is not c and copy.copy(c) == c and copy.deepcopy(c) == c
    c.step(0.001, X0, dsmc.Sine.paper(), dsmc.InvertedPendulum(), 1e-3)
    # elapsed counts the steps' dt from the fit at the first step.
    assert twin.state != c.state and twin != c and (twin.elapsed, c.elapsed) == (1e-3, 2e-3)
    c.reset()
    assert c == dsmc.Controller.paper() and c.elapsed is None
    assert c.step(0.0, X0, dsmc.Sine.paper(), dsmc.InvertedPendulum(), 1e-3).as_dict() == first.as_dict()
    assert "elapsed=0.001" in repr(c) and "ControllerState(u=" in repr(c.state)
    assert c != "not a controller"


def test_retarget_start_from_and_reconfigure_are_bumpless():
    """Each makes the next step fit a new terminal function (s = sigma = 0 there) while u goes
    on: retarget keeps the state, start_from puts the actuator's u in, reconfigure changes the
    settings and keeps u and chi^."""
    pendulum, sine = dsmc.InvertedPendulum(), dsmc.Sine.paper()
    sim = dsmc.simulate(dsmc.Controller.paper(), pendulum, sine, X0, horizon=0.5, dt=1e-3, mode="sampled")
    x = sim.x[-1]
    for change, keeps_chi_hat in (
        (lambda c: c.retarget(), True),
        (lambda c: c.start_from(c.u), False),  # the initial state (chi^(0)) with u in place of u0
        (lambda c: c.reconfigure(psi=9.0, chi_hat_max=50.0), True),
    ):
        c = sim.controller.copy()
        before = c.state
        change(c)
        assert c.elapsed is None and c.u == before.u
        assert c.chi_hat == (before.chi_hat if keeps_chi_hat else c.chi_hat0)
        out = c.step(0.6, x, 0.2, pendulum, 1e-3)  # a new set point, 0.2 rad
        assert out.s == 0.0 and out.sigma == 0.0 and c.elapsed == 1e-3
    c = sim.controller.copy()
    c.reconfigure(psi=9.0, chi_hat_max=50.0)
    assert (c.psi, c.chi_hat_max, c.leakage, c.terminal_time) == (9.0, 50.0, 0.0, 1.0)  # the rest kept
    c.start_from(3.0)
    assert c.u == 3.0 and c.integral_s == 0.0 and c.chi_hat == c.chi_hat0
    limited = dsmc.Controller.paper()
    limited.reconfigure(output_limit=1.0)
    with pytest.raises(dsmc.DsmcError, match="u"):
        limited.start_from(2.0)  # past the limit: refused, nothing changed
    assert limited == dsmc.Controller(adaptation="paper", output_limit=1.0)
    with pytest.raises(dsmc.DsmcTypeError, match="d_max sizes the recommended adaptation"):
        limited.reconfigure(d_max=2.0)  # the paper's law has no d_max
    recommended = dsmc.Controller()
    recommended.reconfigure(d_max=2.0, adaptation="recommended")
    assert recommended.chi_hat_max == pytest.approx(2 * dsmc.Gains.paper().lambda_bound(2.0, 1.6))


def test_step_output_fields():
    out = dsmc.Controller().step(0.0, X0, dsmc.Sine.paper(), dsmc.InvertedPendulum(), 1e-3)
    fields = out.as_dict()
    assert set(fields) == {
        "u", "u_dot", "u_dot_equivalent", "u_dot_reaching", "u_dot_switching", "e", "e_dot", "acceleration",
        "l", "l_dot", "l_ddot", "l_dddot", "s", "s_dot", "sigma", "chi_hat", "chi_hat_dot", "saturated",
    }
    assert all(getattr(out, k) == v for k, v in fields.items())
    assert out.e == 0.5 and out.e_dot == -1.5  # x(0) = [0.5, -1] against 0.5 sin(0), 0.5 cos(0)


def test_model_disturbance_sine_and_pendulum():
    m = dsmc.Model(f=1.0, b=2.0, db_dt=3.0)
    assert (m.f, m.b, m.df_dx1, m.db_dt, m.nominal_acceleration(0.5)) == (1.0, 2.0, 0.0, 3.0, 2.0)
    assert eval(repr(m), {"Model": dsmc.Model}) == m
    d = dsmc.Disturbance.paper()
    assert (d.state_amp, d.time_amp, d.time_freq, d.input_amp, d.input_freq) == (0.3, 0.2, math.pi, 0.1, 1.5)
    assert d(1.0, 0.5, 2.0) == pytest.approx(0.3 * math.cos(0.5) + 0.2 * math.cos(math.pi) + 0.1 * math.sin(1.5) * 2.0)
    assert dsmc.Disturbance.none()(3.0, 1.0, 5.0) == 0.0
    assert dsmc.Disturbance() == d
    sine = dsmc.Sine.paper()
    assert (sine.amplitude, sine.omega, sine.phase, sine.offset) == (0.5, 1.0, 0.0, 0.0)
    assert sine.at(1.0) == pytest.approx((0.5 * math.sin(1), 0.5 * math.cos(1), -0.5 * math.sin(1), -0.5 * math.cos(1)))
    assert dsmc.Sine(2.0, omega=3.0, offset=1.0).at(0.0) == (1.0, 6.0, -0.0, -54.0)
    p = dsmc.InvertedPendulum(pole_mass=0.2, disturbance=dsmc.Disturbance.none())
    assert (p.cart_mass, p.pole_mass, p.half_length, p.gravity, p.disturbance) == (1.0, 0.2, 0.5, 9.8, dsmc.Disturbance.none())
    assert dsmc.InvertedPendulum() == dsmc.InvertedPendulum.paper()
    assert "InvertedPendulum(cart_mass=1.0" in repr(p)
    step = dsmc.InvertedPendulum().step(np.array(X0), 0.0, 0.0, 1e-3)
    assert step.shape == (2,) and step.dtype == np.float64


def test_simulation_arrays(paper_sim):
    n = 10001
    assert len(paper_sim) == n and repr(paper_sim) == f"Simulation({n} samples)"
    # The run's settings, for the record and for the figures' labels.
    assert paper_sim.settings == {
        "mode": "continuous", "plant_substeps": None, "dt": 1e-3, "horizon": 10.0, "t0": 0.0, "acceleration": "measured",
        "plant": repr(dsmc.InvertedPendulum()), "reference": repr(dsmc.Sine.paper()),
        "controller": repr(dsmc.Controller.paper()), "noise": None, "estimator": None, "actuator": None,
    }
    # The controller as the run left it: a new Controller, its time held at T = 1 s once l(t) ended.
    assert isinstance(paper_sim.controller, dsmc.Controller) and paper_sim.controller.elapsed == 1.0
    assert paper_sim.controller.u == paper_sim.u[-1] and paper_sim.controller.chi_hat == paper_sim.chi_hat[-1]
    for name in ("t", "u", "u_dot", "u_dot_equivalent", "u_dot_reaching", "u_dot_switching", "e", "e_dot",
                 "acceleration", "s", "s_dot", "sigma", "chi_hat", "chi_hat_dot"):
        array = getattr(paper_sim, name)
        assert array.shape == (n,) and array.dtype == np.float64, name
    assert paper_sim.x.shape == (n, 2) and paper_sim.reference.shape == (n, 4) and paper_sim.terminal.shape == (n, 4)
    assert paper_sim.saturated.dtype == np.bool_ and not paper_sim.saturated.any()
    # Handed over, not copied: every access returns the same array object.
    assert paper_sim.x is paper_sim.x and paper_sim.u is paper_sim.u
    np.testing.assert_array_equal(paper_sim.t, np.arange(n) * 1e-3)
    np.testing.assert_array_equal(paper_sim.e, paper_sim.x[:, 0] - paper_sim.reference[:, 0])
    assert np.all(np.diff(paper_sim.chi_hat) >= 0.0)


def test_simulate_releases_the_gil():
    """While a long simulation of the built-in pendulum runs in a thread, the main thread keeps
    running Python: its longest pause stays far below the simulation's duration (holding the GIL,
    the Rust loop would pause it for the whole run)."""
    result = {}

    def work():
        start = time.perf_counter()
        result["sim"] = dsmc.simulate(
            dsmc.Controller(), dsmc.InvertedPendulum(), dsmc.Sine.paper(), X0, horizon=40.0, dt=1e-4
        )
        result["duration"] = time.perf_counter() - start

    thread = threading.Thread(target=work)
    thread.start()
    longest_pause, last = 0.0, time.perf_counter()
    while thread.is_alive():
        now = time.perf_counter()
        longest_pause, last = max(longest_pause, now - last), now
    thread.join()
    assert len(result["sim"]) == 400001
    assert result["duration"] > 0.05  # long enough to tell the two cases apart
    assert longest_pause < 0.5 * result["duration"]


def test_import_does_not_load_matplotlib():
    """matplotlib is the plot extra: importing dsmc, even dsmc.plotting, the studies or the
    command line (building its parser), must not need it."""
    code = (
        "import sys, dsmc, dsmc.plotting, dsmc.cli, dsmc.studies; dsmc.cli.build_parser(); "
        "assert 'matplotlib' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
