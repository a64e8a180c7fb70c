"""model_from(method="auto") never returns a partial that is wrong (issue 24, E4): functions with
abs, sign, min/max, np.where, np.maximum and integer powers, first evaluated at rest (where a
function that drops imaginary parts can agree with central differences) and then along a run,
against their partials in closed form."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from dsmc import model_from
from dsmc.modeling import CENTRAL


def sgn(v: float) -> float:
    return math.copysign(1.0, v) if v else 0.0


#: (f(c, t, x1, x2), its partials (df/dx1, df/dx2, df/dt) in closed form, the distance of (x1, x2)
#: to the nearest kink, where a partial jumps and central differences straddle it).
FAMILIES = {
    "-c abs(x2) x2": (
        lambda c, t, x1, x2: -c * abs(x2) * x2,
        lambda c, t, x1, x2: (0.0, -2.0 * c * abs(x2), 0.0),
        lambda x1, x2: math.inf,
    ),
    "c abs(x1)": (
        lambda c, t, x1, x2: c * abs(x1),
        lambda c, t, x1, x2: (c * sgn(x1), 0.0, 0.0),
        lambda x1, x2: abs(x1),
    ),
    "c np.abs(x1 - x2) t": (
        lambda c, t, x1, x2: c * np.abs(x1 - x2) * t,
        lambda c, t, x1, x2: (c * sgn(x1 - x2) * t, -c * sgn(x1 - x2) * t, c * abs(x1 - x2)),
        lambda x1, x2: abs(x1 - x2),
    ),
    "c np.sign(x1) x2": (
        lambda c, t, x1, x2: c * np.sign(x1) * x2,
        lambda c, t, x1, x2: (0.0, c * sgn(x1), 0.0),
        lambda x1, x2: abs(x1),
    ),
    "c np.maximum(x1, 0)^2": (
        lambda c, t, x1, x2: c * np.maximum(x1, 0.0) ** 2,
        lambda c, t, x1, x2: (2.0 * c * max(x1, 0.0), 0.0, 0.0),
        lambda x1, x2: math.inf,
    ),
    "c min(x1, x2)": (
        lambda c, t, x1, x2: c * min(x1, x2),
        lambda c, t, x1, x2: (c * (x1 < x2), c * (x2 < x1), 0.0),
        lambda x1, x2: abs(x1 - x2),
    ),
    "max(x1, c x2^2)": (
        lambda c, t, x1, x2: max(x1, c * x2**2),
        lambda c, t, x1, x2: (1.0, 0.0, 0.0) if x1 > c * x2**2 else (0.0, 2.0 * c * x2, 0.0),
        lambda x1, x2: math.inf,  # set per c below
    ),
    "np.where(x1 > 0.5, c x2^3, -x1^2)": (
        lambda c, t, x1, x2: np.where(x1 > 0.5, c * x2**3, -(x1**2)),
        lambda c, t, x1, x2: (0.0, 3.0 * c * x2**2, 0.0) if x1 > 0.5 else (-2.0 * x1, 0.0, 0.0),
        lambda x1, x2: abs(x1 - 0.5),
    ),
    "c x1^3 x2^2 - x2^4": (
        lambda c, t, x1, x2: c * x1**3 * x2**2 - x2**4,
        lambda c, t, x1, x2: (3.0 * c * x1**2 * x2**2, 2.0 * c * x1**3 * x2 - 4.0 * x2**3, 0.0),
        lambda x1, x2: math.inf,
    ),
    "c np.sign(x2) abs(x2)^3": (
        lambda c, t, x1, x2: c * np.sign(x2) * abs(x2) ** 3,
        lambda c, t, x1, x2: (0.0, 3.0 * c * x2**2, 0.0),
        lambda x1, x2: math.inf,
    ),
}


def kink_distance(name: str, c: float, x1: float, x2: float) -> float:
    if name == "max(x1, c x2^2)":
        return abs(x1 - c * x2**2)
    return FAMILIES[name][2](x1, x2)


coordinate = st.floats(-3.0, 3.0, allow_nan=False).filter(lambda v: abs(v) > 0.05)
point = st.tuples(st.floats(0.0, 10.0), coordinate, coordinate)


@settings(max_examples=150, deadline=None)
@given(
    names=st.lists(st.sampled_from(sorted(FAMILIES)), min_size=1, max_size=2),
    c=st.floats(0.1, 5.0),
    start_at_rest=st.booleans(),
    points=st.lists(point, min_size=1, max_size=6),
)
def test_auto_partials_match_the_closed_form_along_a_run(names, c, start_at_rest, points):
    def f(t, x1, x2):
        return sum(FAMILIES[n][0](c, t, x1, x2) for n in names)

    plant = model_from(f, lambda t, x1, x2: 1.0 + 0.0 * x1)
    if start_at_rest:
        plant.model(0.0, (0.0, 0.0))  # where the complex step of abs(x2) x2 agrees: both give 0
    for t, x1, x2 in points:
        m = plant.model(t, (x1, x2))
        if min(kink_distance(n, c, x1, x2) for n in names) < 1e-3:
            continue  # a partial jumps within the central difference's stencil
        want = np.sum([FAMILIES[n][1](c, t, x1, x2) for n in names], axis=0)
        got = np.array([m.df_dx1, m.df_dx2, m.df_dt])
        scale = 1.0 + np.max(np.abs(want))
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-7 * scale, err_msg=f"{names}, {plant.method_reason}")

