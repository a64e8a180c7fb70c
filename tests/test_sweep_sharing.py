"""dsmc.sweep's runs share the reference and the disturbance's time functions (its first run records
them, the others replay them): every run's metrics are, to the bit, those of the same run swept
alone (which computes everything itself) and those of the same plant written in Python (which
shares nothing)."""

from __future__ import annotations

import numpy as np
import pytest

import dsmc
from conftest import X0
from test_sweep import Mismatched as InPython  # the plant written in Python: swept sharing nothing

PAPER = dsmc.InvertedPendulum.paper()
FIELDS = ("iae", "ise", "itae", "rms_after", "max_after", "settling_time", "control_energy", "max_abs_u",
          "total_variation_u", "high_frequency_energy_u", "final_chi_hat")


def controllers():
    return [dsmc.Controller(), dsmc.Smc(), dsmc.Smc(switching="saturation"), dsmc.SuperTwisting(), dsmc.Pid()]


#: Fails within a few hundred samples under the paper's controller (and not under the others).
FALLING = dsmc.InvertedPendulum(disturbance=dsmc.Disturbance(state_amp=1e3))


def plants():
    """Pendulums that differ in masses, length and disturbance amplitudes, one whose disturbance
    has other frequencies (it shares nothing), and one that fails early."""
    return [
        dsmc.InvertedPendulum(cart_mass=1.2, pole_mass=0.08, half_length=0.6,
                              disturbance=dsmc.Disturbance(state_amp=0.6, time_amp=0.4, input_amp=0.2)),
        FALLING,
        dsmc.InvertedPendulum(cart_mass=0.8, pole_mass=0.12, half_length=0.4),
        dsmc.InvertedPendulum(disturbance=dsmc.Disturbance(time_freq=2.0, input_freq=0.7)),
        PAPER,
    ]


def bits(sweep, name, cells):
    return np.ascontiguousarray(getattr(sweep, name)[cells], dtype=np.float64).view(np.uint64)


def assert_same(got, want, where):
    """`got`'s metrics are `want`'s to the bit, its completed flags and errors too."""
    every = (slice(None), slice(None))
    for name in FIELDS:
        np.testing.assert_array_equal(bits(got, name, every), bits(want, name, every), err_msg=f"{name} {where}")
    assert got.completed.tolist() == want.completed.tolist() and got.errors == want.errors, where


@pytest.mark.parametrize("first", [0, 1], ids=["first run completes", "first run fails early"])
@pytest.mark.parametrize(("reference", "substeps"), [(dsmc.Sine.paper(), 1), (dsmc.Sine(0.3, 2.0, 0.1, 0.05), 3), (0.2, 1)])
def test_a_sweeps_runs_are_the_runs_alone_to_the_bit(first, reference, substeps):
    ps = plants()
    ps.insert(0, ps.pop(first))
    kw = dict(horizon=2.0, dt=1e-3, model=PAPER, mode="sampled", plant_substeps=substeps, after=1.0)
    grid = dsmc.sweep(controllers(), ps, reference, X0, **kw)
    assert not grid.completed.all() and grid.completed[1:].all(), "a run fails, not all"
    assert not grid.completed[0, 0] if first == 1 else grid.completed[0, 0]
    assert_same(dsmc.sweep(controllers(), ps, reference, X0, **kw, threads=2), grid, "on 2 threads")
    for i, c in enumerate(controllers()):
        for j, p in enumerate(ps):
            alone = dsmc.sweep([c], [p], reference, X0, **kw)
            for name in FIELDS:
                assert bits(alone, name, (0, 0)) == bits(grid, name, (i, j)), f"{name} [{i}, {j}] alone"
            assert alone.errors[0][0] == grid.errors[i][j], f"[{i}, {j}] alone"
    unshared = dsmc.sweep(controllers(), [InPython(p) for p in ps], reference, X0, **{**kw, "model": None})
    assert_same(unshared, grid, "written in Python")
