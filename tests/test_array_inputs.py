"""A state given as a NumPy array reads the same as a list, whatever the array's layout.

The binding reads a 1-D float64 array in place (the step loop's usual input, ~10x cheaper than
iterating it); every other array takes the general path. Both must agree, and say the same on a
wrong length.
"""

from __future__ import annotations

import numpy as np
import pytest

import dsmc

X = [0.5, -1.0]

LAYOUTS = {
    "float64": np.array(X),
    "strided view": np.array([0.5, 7.0, -1.0])[::2],
    "reversed view": np.array([-1.0, 0.5])[::-1],
    "big-endian": np.array(X, dtype=">f8"),
    "float32": np.array(X, dtype=np.float32),
    "read-only": np.array(X),
}
LAYOUTS["read-only"].flags.writeable = False


@pytest.mark.parametrize("layout", LAYOUTS)
def test_every_layout_reads_as_the_list(layout):
    x = LAYOUTS[layout]
    pendulum = dsmc.InvertedPendulum()
    assert pendulum.acceleration(0.3, x, 1.5) == pendulum.acceleration(0.3, X, 1.5)
    np.testing.assert_array_equal(pendulum.step(x, 1.5, 0.3, 1e-3), pendulum.step(X, 1.5, 0.3, 1e-3))
    a, b = (dsmc.Controller(dsmc.Gains.paper()) for _ in range(2))
    out_a = a.step(0.0, x, dsmc.Sine.paper(), pendulum, 1e-3, acceleration=0.2)
    out_b = b.step(0.0, X, dsmc.Sine.paper(), pendulum, 1e-3, acceleration=0.2)
    assert out_a.as_dict() == out_b.as_dict()


@pytest.mark.parametrize("x", [np.zeros(0), np.zeros(1), np.zeros(3), np.zeros(3, dtype=np.float32)])
def test_a_wrong_length_says_how_many(x):
    with pytest.raises(ValueError, match=f"x must have 2 entries \\(x1, x2\\), got {len(x)} entries"):
        dsmc.InvertedPendulum().acceleration(0.0, x, 0.0)


def test_a_2d_array_is_refused():
    with pytest.raises(ValueError, match=r"must be 1-D with 2 entries \(x1, x2\), got an array of shape \[2, 1\]"):
        dsmc.InvertedPendulum().acceleration(0.0, np.zeros((2, 1)), 0.0)
