"""Measurement noise as a simulate option (seeded, sampled mode only), and the chi^ drift it
causes under the paper's law against the remedies, all from Python."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dsmc
from conftest import X0

PENDULUM = dsmc.InvertedPendulum.paper()
SINE = dsmc.Sine.paper()
NOISE = dsmc.MeasurementNoise(x1=1e-3, x2=1e-2, seed=7)


def run(controller, noise=NOISE, horizon=2.0, **kw):
    return dsmc.simulate(
        controller, PENDULUM, SINE, X0, horizon=horizon, dt=1e-3, mode="sampled", acceleration="nominal",
        noise=noise, **kw,
    )


@pytest.mark.parametrize("make", [dsmc.Controller, dsmc.Smc, dsmc.SuperTwisting, dsmc.Pid])
def test_same_seed_same_run_other_seed_other_run(make):
    a, b = run(make()), run(make())
    np.testing.assert_array_equal(a.u, b.u)
    np.testing.assert_array_equal(a.x, b.x)
    c = run(make(), noise=NOISE.with_seed(8))
    assert not np.array_equal(a.u, c.u)
    assert np.max(np.abs(a.x - c.x)) > 0.0


def test_zero_noise_is_no_noise():
    zero = dsmc.MeasurementNoise(seed=3)
    np.testing.assert_array_equal(run(dsmc.Controller(), noise=zero).u, run(dsmc.Controller(), noise=None).u)


def test_the_controller_sees_noise_of_the_given_standard_deviation():
    # The recorded x is the true state; e is the error the controller measured. Their difference
    # is the noise on x1: 2001 samples, so its sample std is within 5 standard errors
    # (std / sqrt(2 n) = 1.6 %) of 1e-3, and its mean within 5 std / sqrt(n) of 0.
    sim = run(dsmc.Pid())
    noise = sim.e - (sim.x[:, 0] - sim.reference[:, 0])
    n = len(noise)
    assert abs(np.std(noise) - 1e-3) < 5 * 1e-3 / math.sqrt(2 * n)
    assert abs(np.mean(noise)) < 5 * 1e-3 / math.sqrt(n)
    rate_noise = sim.e_dot - (sim.x[:, 1] - sim.reference[:, 1])
    assert abs(np.std(rate_noise) - 1e-2) < 5 * 1e-2 / math.sqrt(2 * n)
    assert abs(np.corrcoef(noise, rate_noise)[0, 1]) < 5 / math.sqrt(n)  # independent draws


def test_noise_needs_sampled_mode_and_leaves_the_controller_unchanged():
    c = run(dsmc.Controller.paper(), horizon=0.1).controller
    before = c.copy()
    with pytest.raises(dsmc.DsmcError, match="measurement noise or an actuator model needs the sampled mode"):
        dsmc.simulate(c, PENDULUM, SINE, X0, horizon=1.0, dt=1e-3, noise=NOISE)
    assert c == before and c.elapsed == before.elapsed


def test_an_encoder_quantizes_x1_after_its_noise():
    """counts per turn give the step q = 2 pi / counts; the controller sees x1 (plus its noise)
    rounded to a multiple of q, and only x1 is quantized."""
    encoder = dsmc.MeasurementNoise(counts=4096, seed=1)
    assert encoder.quantization == 2 * math.pi / 4096 and encoder == dsmc.MeasurementNoise(quantization=2 * math.pi / 4096, seed=1)
    sim = run(dsmc.Pid(), noise=encoder)
    measured = sim.e + sim.reference[:, 0]
    steps = measured / encoder.quantization
    np.testing.assert_allclose(steps, np.round(steps), rtol=0, atol=1e-6)
    assert np.max(np.abs(measured - sim.x[:, 0])) <= encoder.quantization / 2 * (1 + 1e-9)
    np.testing.assert_array_equal(sim.e_dot, sim.x[:, 1] - sim.reference[:, 1])  # x2 exact
    # With noise, the noisy x1 is what gets rounded: the error is no longer within q / 2.
    noisy = run(dsmc.Pid(), noise=dsmc.MeasurementNoise(x1=1e-2, counts=4096, seed=1))
    steps = (noisy.e + noisy.reference[:, 0]) / encoder.quantization
    np.testing.assert_allclose(steps, np.round(steps), rtol=0, atol=1e-6)
    assert np.max(np.abs(noisy.e + noisy.reference[:, 0] - noisy.x[:, 0])) > encoder.quantization


def test_invalid_noise_levels():
    with pytest.raises(dsmc.DsmcError, match="noise on x1 must be >= 0"):
        dsmc.MeasurementNoise(x1=-1e-3)
    with pytest.raises(dsmc.DsmcError, match="noise on x2 is not finite"):
        dsmc.MeasurementNoise(x2=math.nan)
    with pytest.raises(dsmc.DsmcError, match=r"seed must be an integer in \[0, 18446744073709551615\], not -1"):
        dsmc.MeasurementNoise(seed=-1)
    with pytest.raises(dsmc.DsmcTypeError, match="seed must be an integer, not bool"):
        dsmc.MeasurementNoise(seed=True)
    with pytest.raises(dsmc.DsmcError, match="quantization must be >= 0"):
        dsmc.MeasurementNoise(quantization=-1e-3)
    with pytest.raises(dsmc.DsmcError, match=r"counts must be an integer in \[1, "):
        dsmc.MeasurementNoise(counts=0)
    with pytest.raises(dsmc.DsmcTypeError, match="quantization .* or counts .*, not both"):
        dsmc.MeasurementNoise(counts=4096, quantization=1e-3)
    assert repr(NOISE) == "MeasurementNoise(x1=0.001, x2=0.01, acceleration=0.0, quantization=0.0, seed=7)"


def chi_hat_at(sim, times):
    return [float(sim.chi_hat[round(t / 1e-3)]) for t in times]


def test_paper_law_drifts_and_the_remedies_bound_chi_hat():
    """100 s at 1 kHz under noise: the paper's chi^ climbs about linearly; each remedy holds it."""
    times = (25.0, 50.0, 100.0)
    paper = chi_hat_at(run(dsmc.Controller.paper(), horizon=100.0), times)
    dead_zone = chi_hat_at(run(dsmc.Controller(adaptation="paper", dead_zone=0.2), horizon=100.0), times)
    leakage = chi_hat_at(run(dsmc.Controller(adaptation="paper", leakage=0.5), horizon=100.0), times)
    bound = run(dsmc.Controller(adaptation="paper", chi_hat_max=3.0), horizon=100.0)
    recommended = run(dsmc.Controller(), horizon=100.0)
    # Noise keeps |sigma| from 0, so chi^' = psi |sigma| stays positive on average.
    climb = paper[2] - paper[1]
    assert climb > 0.9 * (paper[1] - paper[0]) and climb > 5.0, paper
    # Leakage balances the growth (chi^ settles by 50 s), a dead zone stops most of it, the
    # bound holds chi^ at the bound.
    assert abs(leakage[2] - leakage[1]) < 0.02 * climb, leakage
    assert dead_zone[2] - dead_zone[1] < 0.2 * climb, dead_zone
    assert np.max(bound.chi_hat) <= 3.0 and bound.chi_hat[-1] == 3.0
    # The recommended adaptation (Controller()'s) is leaky and bounded: it climbs ever more slowly
    # (towards psi E|sigma| / rho), far below the paper's after 100 s and its own bound of 19.68.
    rec = chi_hat_at(recommended, times)
    # (5.1, 6.3, 6.7 at 25, 50, 100 s, against the paper's 8.6, 16.4, 32.2.)
    assert np.max(recommended.chi_hat) < 19.68 and rec[2] < 0.5 * paper[2], rec
    assert (rec[2] - rec[1]) / 50.0 < 0.5 * (rec[1] - rec[0]) / 25.0 and rec[2] - rec[1] < 0.1 * climb, rec
    # Sampling alone (and d, which the nominal acceleration misses) keeps sigma off 0 too, but the
    # noise drives most of the climb: without it the same law climbs less than a third as fast.
    quiet = chi_hat_at(run(dsmc.Controller.paper(), noise=None, horizon=100.0), times)
    assert 0.0 < quiet[2] - quiet[1] < climb / 3, quiet
