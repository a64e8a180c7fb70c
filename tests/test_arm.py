"""The N-channel controller tracks on the two-link arm, within the bound that follows from the
boundary layer once chi^ has adapted (the reasoning of crates/dsmc-core/tests/arm_tracking.rs,
redone here from the Python results, with the impulse response in closed form)."""

from __future__ import annotations

import numpy as np
import pytest

import dsmc
from dsmc.studies.arm import ARM_X0, ArmSettings, arm_reference, run

GAINS = dsmc.Gains.paper()
PHI = 0.05


@pytest.fixture(scope="module")
def runs() -> dict[str, dsmc.Simulation]:
    """The study's run (15 s at 1 kHz), continuous and sampled."""
    return {mode: run(ArmSettings(mode=mode)) for mode in ("continuous", "sampled")}


def sigma_to_error_l1(g: dsmc.Gains, start: float) -> tuple[float, float]:
    """The integral of |h| over [0, inf) and over [start, inf), h the impulse response of
    sigma -> e: kd w'' + kp w' + ki w = sigma, s = w', g2 e' + g1 e = s, so
    H(p) = p / ((kd p^2 + kp p + ki)(g2 p + g1)), h(t) the sum of its residues times e^(p_k t)."""
    denominator = np.polymul([g.kd, g.kp, g.ki], [g.g2, g.g1])
    poles = np.roots(denominator)
    residues = poles / np.polyval(np.polyder(denominator), poles)
    t = np.linspace(0.0, 80.0, 800_001)
    h = np.abs(np.real(np.exp(np.outer(t, poles)) @ residues))
    area = 0.5 * (h[1:] + h[:-1]) * np.diff(t)
    return float(area.sum()), float(area[t[:-1] >= start].sum())


def test_the_impulse_response_is_that_of_the_ode():
    """h(0) = 0 and h'(0) = 1 / (kd g2): e starts at rest and s jumps by 1 / kd."""
    denominator = np.polymul([GAINS.kd, GAINS.kp, GAINS.ki], [GAINS.g2, GAINS.g1])
    poles = np.roots(denominator)
    residues = poles / np.polyval(np.polyder(denominator), poles)
    assert abs(np.real(residues.sum())) < 1e-12
    assert abs(np.real((residues * poles).sum()) - 1.0 / (GAINS.kd * GAINS.g2)) < 1e-12
    total, tail = sigma_to_error_l1(GAINS, 3.0)
    assert 0.0 < tail < total


def lambda_along(sim: dsmc.Simulation, joint: int) -> np.ndarray:
    """|Lambda_i(t)| = |(kp g2 + kd g1) d_i + kd g2 d_i'| (eq. 14) along the run, with
    d = q'' - (f + B tau) from the true acceleration and the model at each sample, d' by central
    differences (the ends repeat their neighbours)."""
    arm = dsmc.TwoLinkArm.standard()
    d = np.empty(len(sim))
    for k in range(len(sim)):
        model = arm.model(sim.t[k], [sim.x1[k], sim.x2[k]])
        d[k] = sim.acceleration[k, joint] - (model.f + model.b @ sim.u[k])[joint]
    d_dot = (d[2:] - d[:-2]) / (sim.t[2:] - sim.t[:-2])
    lam = np.abs((GAINS.kp * GAINS.g2 + GAINS.kd * GAINS.g1) * d[1:-1] + GAINS.kd * GAINS.g2 * d_dot)
    return np.concatenate([lam[:1], lam, lam[-1:]])


@pytest.mark.parametrize("joint", [0, 1], ids=["shoulder", "elbow"])
def test_the_arm_tracks_within_the_boundary_layer_bound(runs, joint):
    sim = runs["continuous"]
    assert np.all(np.abs(sim.sigma[0]) < 1e-12)  # sigma(0) = 0 on both joints
    # chi^ never decreases, so from the first t with chi^(t) >= max over [t, end] of |Lambda| on,
    # chi^ dominates Lambda: |sigma| > phi shrinks, and the layer is reached within
    # |sigma(t_a)|^(1 - eta) / (kappa (1 - eta)) by the kappa term alone, then kept.
    ahead = np.maximum.accumulate(lambda_along(sim, joint)[::-1])[::-1]
    k_a = int(np.argmax(sim.chi_hat[:, joint] >= ahead))
    assert sim.chi_hat[k_a, joint] >= ahead[k_a], "chi^ adapts"
    t_a = sim.t[k_a]
    t_layer = t_a + abs(sim.sigma[k_a, joint]) ** (1.0 - GAINS.eta) / (GAINS.kappa * (1.0 - GAINS.eta))
    sigma_before = np.abs(sim.sigma[sim.t <= t_layer, joint]).max()
    # After the layer: |e| <= ||h||_1 phi + sup_before |sigma| * (tail of |h| past t - t_layer).
    settle = 3.0
    l1, tail = sigma_to_error_l1(GAINS, settle)
    bound = l1 * PHI + sigma_before * tail
    window = sim.t >= t_layer + settle
    assert t_layer + settle < 12.0, "adapts in time to be checked"
    assert np.abs(sim.e[window, joint]).max() <= bound
    # The same bound holds sampled at 1 kHz, up to the O(dt) difference between the modes.
    assert np.abs(runs["sampled"].e[window, joint]).max() <= bound


def test_the_arm_run_is_the_documented_study(runs):
    sim = runs["continuous"]
    assert len(sim) == 15001 and sim.channels == 2
    np.testing.assert_array_equal(sim.x1[0], ARM_X0[0])
    np.testing.assert_array_equal(sim.x2[0], ARM_X0[1])
    reference = arm_reference()
    np.testing.assert_allclose(sim.reference[:, 1, 0], [reference[1].at(t)[0] for t in sim.t], rtol=0, atol=1e-15)
    # The torques hold the arm up against gravity: tau_1 stays near g_1(q), 15-20 N m.
    assert 10.0 < np.median(sim.u[:, 0]) < 25.0
    # chi^ only grows under the paper's law (22).
    assert np.all(np.diff(sim.chi_hat, axis=0) >= 0.0)
