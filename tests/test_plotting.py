"""The generic figures label themselves from the run (its settings, plant and controller) or from
units=/labels=, never from the paper's setup; save() writes the format and resolution asked for."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

import dsmc
from dsmc import plotting

pytest.importorskip("matplotlib")

PENDULUM = dsmc.InvertedPendulum()


class Motor:
    """A plant written in Python with no units the figures could know: a current-driven axis."""

    def model(self, t, x):
        return dsmc.Model(f=-2.0 * x[1], b=5.0, df_dx2=-2.0)

    def acceleration(self, t, x, u):
        return -2.0 * x[1] + 5.0 * u


def legend(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


@pytest.fixture(scope="module")
def sine2():
    """The pendulum tracking 0.5 sin(2 t), not the paper's 0.5 sin t."""
    return dsmc.simulate(dsmc.Controller(), PENDULUM, dsmc.Sine(0.5, omega=2.0), (0.5, -1.0), horizon=2.0, dt=1e-3)


def test_the_reference_formula_is_the_run_s(sine2):
    assert plotting.reference_labels(sine2) == ["$x_{1d} = 0.5\\,\\sin(2\\,t)$"]
    assert plotting.reference_labels(sine2, "x2") == ["$x_{2d} = 1\\,\\cos(2\\,t)$"]
    ax = plotting.tracking_figure(sine2).axes[0]
    assert legend(ax) == ["$x_1$", "$x_{1d} = 0.5\\,\\sin(2\\,t)$", "$T$ = 1 s"]
    shifted = dsmc.simulate(dsmc.Controller(), PENDULUM, dsmc.Sine(0.3, omega=1.5, phase=-0.5, offset=0.1), (0.5, -1.0),
                            horizon=0.1, dt=1e-3)
    assert plotting.reference_labels(shifted) == ["$x_{1d} = 0.1 + 0.3\\,\\sin(1.5\\,t - 0.5)$"]
    set_point = dsmc.simulate(dsmc.Controller(), PENDULUM, 0.2, (0.5, -1.0), horizon=0.1, dt=1e-3)
    assert plotting.reference_labels(set_point) == ["$x_{1d} = 0.2$"]
    assert plotting.reference_labels(set_point, "x2") == ["$x_{2d} = 0$"]
    function = dsmc.simulate(dsmc.Controller(), PENDULUM, lambda t: (0.0, 0.0, 0.0, 0.0), (0.5, -1.0), horizon=0.1,
                             dt=1e-3)
    assert plotting.reference_labels(function) == ["$x_{1d}$"]


def test_units_come_from_the_plant_or_from_the_caller(sine2):
    assert plotting.units_of(sine2) == {"x1": "rad", "x2": "rad/s", "u": "N"}
    assert plotting.signal_figure(sine2, "u").axes[0].get_ylabel() == "$u$ (N)"
    assert plotting.sigma_figure(sine2).axes[0].get_ylabel() == "$\\sigma$ (rad/s$^2$)"
    assert plotting.chi_hat_figure(sine2).axes[0].get_ylabel() == "$\\hat\\chi$ (rad/s$^3$)"
    motor = dsmc.simulate(dsmc.Controller(), Motor(), 1.0, (0.0, 0.0), horizon=0.5, dt=1e-3, check_model=False)
    assert plotting.units_of(motor) == {}
    assert plotting.signal_figure(motor, "u").axes[0].get_ylabel() == "$u$"  # not "force u (N)"
    fig = plotting.signal_figure(motor, "u", units={"x1": "m", "u": "A"}, labels={"u": "current $i$"})
    assert fig.axes[0].get_ylabel() == "current $i$ (A)"
    assert plotting.tracking_figure(motor, "x2", units={"x1": "m"}).axes[0].get_ylabel() == "$x_2$ (m/s)"
    assert plotting.error_figure(motor, units={"x1": "m"}).axes[0].get_ylabel() == "tracking error (m)"


def test_the_error_figure_shows_what_tracking_cannot(sine2):
    ax = plotting.error_figure(sine2).axes[0]
    assert ax.get_yscale() == "log" and legend(ax)[0] == "$|x_1 - x_{1d}|$"
    (line,) = [l for l in ax.get_lines() if l.get_label().startswith("$|")]
    np.testing.assert_array_equal(np.abs(line.get_ydata()), np.abs(sine2.x[:, 0] - sine2.reference[:, 0]))
    low, _ = ax.get_ylim()
    assert 0.0 < low < 1e-3


def test_under_noise_the_error_figure_is_the_true_error():
    noisy = dsmc.simulate(dsmc.Pid(), PENDULUM, dsmc.Sine.paper(), (0.5, -1.0), horizon=0.5, dt=1e-3, mode="sampled",
                          noise=dsmc.MeasurementNoise(x1=1e-3, seed=1))
    true = plotting.error_figure(noisy).axes[0].get_lines()[0].get_ydata()
    measured = plotting.error_figure(noisy, measured=True).axes[0].get_lines()[0].get_ydata()
    np.testing.assert_array_equal(true, np.abs(noisy.x[:, 0] - noisy.reference[:, 0]))
    np.testing.assert_array_equal(measured, np.abs(noisy.e))


def test_the_boundary_layer_and_t_come_from_the_run_s_controller(sine2):
    ax = plotting.sigma_figure(sine2).axes[0]
    assert ax.get_yscale() == "symlog" and "boundary layer $|\\sigma| \\leq \\Phi$ = 0.05" in legend(ax)
    layered = dsmc.simulate(dsmc.Controller(phi=0.2, terminal_time=0.5), PENDULUM, dsmc.Sine.paper(), (0.5, -1.0),
                            horizon=1.0, dt=1e-3)
    ax = plotting.sigma_figure(layered).axes[0]
    assert "boundary layer $|\\sigma| \\leq \\Phi$ = 0.2" in legend(ax) and "$T$ = 0.5 s" in legend(ax)
    sign = dsmc.simulate(dsmc.Controller(switching="sign"), PENDULUM, dsmc.Sine.paper(), (0.5, -1.0), horizon=0.2,
                         dt=1e-3)
    assert plotting.sigma_figure(sign).axes[0].get_yscale() == "linear"  # no layer to scale by
    baseline = dsmc.simulate(dsmc.Pid(), PENDULUM, dsmc.Sine.paper(), (0.5, -1.0), horizon=1.5, dt=1e-3)
    assert not any("$T$" in text for text in legend(plotting.tracking_figure(baseline).axes[0]))
    # A run continued from a controller already past its fit: no line at t0 + T.
    later = dsmc.simulate(sine2.controller, PENDULUM, dsmc.Sine(0.5, omega=2.0), sine2.x[-1], horizon=1.0, dt=1e-3,
                          t0=2.0)
    assert not any("$T$" in text for text in legend(plotting.tracking_figure(later).axes[0]))
    assert "$T$ = 0.5 s" in legend(plotting.tracking_figure(later, terminal_time=2.5).axes[0])  # given: drawn


def test_multi_channel_figures_name_their_channels_and_units():
    arm = dsmc.TwoLinkArm()
    reference = [dsmc.Sine(0.5), dsmc.Sine(0.3, omega=1.5, offset=0.4)]
    sim = dsmc.simulate(dsmc.Controller(channels=2, psi=50.0), arm, reference, [[0.2, 0.6], [0.0, 0.0]],
                              horizon=1.5, dt=1e-3)
    assert plotting.units_of(sim) == {"x1": "rad", "x2": "rad/s", "u": "N m"}
    assert plotting.reference_labels(sim) == ["$x_{1d} = 0.5\\,\\sin(t)$", "$x_{1d} = 0.4 + 0.3\\,\\sin(1.5\\,t)$"]
    fig = plotting.signal_figure(sim, "u")
    assert [ax.get_ylabel() for ax in fig.axes] == ["channel 1 $u$ (N m)", "channel 2 $u$ (N m)"]
    fig = plotting.tracking_figure(sim, channels=("shoulder", "elbow"), labels={"x1": "$q_{i}$"})
    assert [ax.get_ylabel() for ax in fig.axes] == ["shoulder $q_1$ (rad)", "elbow $q_2$ (rad)"]
    assert len(plotting.error_figure(sim).axes[0].get_lines()) == 2 + 1  # a line per channel, and t = T
    phis = [ax for ax in plotting.sigma_figure(sim).axes if ax.get_yscale() == "symlog"]
    assert len(phis) == 2
    with pytest.raises(ValueError, match="channels names 3 channels, the run has 2"):
        plotting.signal_figure(sim, "u", channels=("a", "b", "c"))


def test_signals_not_recorded_are_named():
    sim = dsmc.simulate(dsmc.Controller(), PENDULUM, dsmc.Sine.paper(), (0.5, -1.0), horizon=0.1, dt=1e-3,
                        record=["u"])
    assert plotting.signal(sim, "u").shape == (101, 1)
    with pytest.raises(ValueError, match="the run did not record 'sigma'"):
        plotting.sigma_figure(sim)


def test_save_applies_the_format_and_the_resolution(tmp_path, sine2):
    fig = plotting.signal_figure(sine2, "u")
    args = argparse.Namespace(format="svg", dpi=50)
    path = plotting.save(fig, tmp_path / "new", "control", args)
    assert path == tmp_path / "new" / "control.svg" and b"<svg" in path.read_bytes()[:1000]
    png = plotting.save(fig, tmp_path, "control", dpi=50)
    assert png.name == "control.png" and png.read_bytes()[16:24] == (320).to_bytes(4, "big") + (180).to_bytes(4, "big")
    assert plotting.save(fig, tmp_path, "control", args, format="pdf").read_bytes()[:5] == b"%PDF-"
    with pytest.raises(ValueError, match="format must be one of png, pdf, svg, not 'gif'"):
        plotting.save(fig, tmp_path, "control", format="gif")


def test_save_takes_a_path_as_savefig_does(tmp_path, sine2):
    fig = plotting.signal_figure(sine2, "u")
    pdf = plotting.save(fig, tmp_path / "a" / "b" / "control.pdf")
    assert pdf == tmp_path / "a" / "b" / "control.pdf" and pdf.read_bytes()[:5] == b"%PDF-"
    # The suffix names the format over the command line's --format; none given: png, suffix added.
    svg = plotting.save(fig, str(tmp_path / "control.svg"), args=argparse.Namespace(format="pdf", dpi=50))
    assert svg.name == "control.svg" and b"<svg" in svg.read_bytes()[:1000]
    png = plotting.save(fig, tmp_path / "bare", dpi=50)
    assert png == tmp_path / "bare.png" and png.read_bytes()[16:24] == (320).to_bytes(4, "big") + (180).to_bytes(4, "big")
    assert plotting.save(fig, tmp_path / "upper.PNG").read_bytes()[1:4] == b"PNG"
    with pytest.raises(ValueError, match=r"format='pdf' contradicts the path's suffix \.png"):
        plotting.save(fig, tmp_path / "control.png", format="pdf")
    with pytest.raises(ValueError, match="format must be one of png, pdf, svg, not 'gif'"):
        plotting.save(fig, tmp_path / "control.gif")
    assert not (tmp_path / "control.gif").exists()


def test_run_figures_writes_the_figures_of_any_run(tmp_path):
    motor = dsmc.simulate(dsmc.Controller(), Motor(), 1.0, (0.0, 0.0), horizon=0.5, dt=1e-3, check_model=False)
    paths = plotting.run_figures(motor, tmp_path, prefix="motor_", units={"x1": "m", "u": "A"})
    assert [p.name for p in paths] == [f"motor_{n}.png" for n in ("tracking", "error", "control", "sigma", "chi_hat")]
    assert all(p.stat().st_size > 10_000 for p in paths)
