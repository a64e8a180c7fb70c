"""The dsmc controller as a continuous-time python-control block (needs the ``control`` extra).

>>> import control, dsmc, dsmc.control
>>> block = dsmc.control.nlsys(dsmc.Controller.paper(), dsmc.InvertedPendulum(), dsmc.Sine.paper(),
...                            x0=[0.5, -1.0])
>>> block.input_labels, block.output_labels, block.state_labels
(['x1', 'x2'], ['u'], ['u', 'integral_s', 'chi_hat'])

The block integrates the law (13) / (23) in continuous time, as ``dsmc.simulate(...,
mode="continuous")`` does: its states are the controller's u, int(s) and chi^, its right-hand
side is ``Controller.rates`` (the core's law, nothing re-implemented here), and its output u is
the state u (clamped to the output limit), so it has no direct feedthrough and closes a loop with
any plant block through ``control.interconnect``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import control
import numpy as np

from dsmc._dsmc import Controller
from dsmc.errors import DsmcError

#: The block's states, the controller's integrated states in this order.
STATES = ("u", "integral_s", "chi_hat")
#: What the block can output besides u: the law's intermediates, as StepOutput names them.
OUTPUTS = (
    "u", "u_dot", "u_dot_equivalent", "u_dot_reaching", "u_dot_switching", "e", "e_dot",
    "acceleration", "l", "l_dot", "l_ddot", "l_dddot", "s", "s_dot", "sigma", "chi_hat",
    "chi_hat_dot", "saturated",
)  # fmt: skip


def nlsys(
    controller: Controller,
    model,
    reference,
    *,
    x0: Sequence[float] | None = None,
    acceleration0: float | None = None,
    t0: float = 0.0,
    measured_acceleration: bool = False,
    outputs: Sequence[str] = ("u",),
    name: str = "dsmc",
    check_model: bool = True,
) -> control.NonlinearIOSystem:
    """The controller as a continuous-time ``control.NonlinearIOSystem``.

    - ``controller``: a ``dsmc.Controller``, copied (the block never changes it). If its terminal
      function is not fitted yet (a fresh controller), the copy is fitted at t0 to the errors at
      the plant's initial state ``x0`` = (x1, x2), with x2' = ``acceleration0`` (None: the
      nominal f + b u), as ``simulate`` fits it at its first sample. A fitted controller goes on
      with its own clock.
    - ``model``: what the law evaluates f, b and their partials from: an ``InvertedPendulum``, a
      ``Model``, or an object with ``model(t, x)`` (as for ``Controller.step``).
    - ``reference``: a ``Sine``, a set point, a callable t -> (x1d, x1d', x1d'', x1d''') (as for
      ``Controller.step``).
    - The clock: the law's time is anchored at ``t0``, the time of the controller's present
      state: at the solver's time t the terminal function is evaluated at tau + (t - t0), tau the
      controller's time since its fit (0 for a fresh one). Start the simulation at t0.
    - Inputs ``x1``, ``x2`` (the measured state) and, with ``measured_acceleration=True``,
      ``x2_dot`` (a measured x2', e.g. the plant's f + b u + d); without it the law uses the
      nominal f + b u, as ``simulate(..., acceleration="nominal")``.
    - States ``u``, ``integral_s``, ``chi_hat``; the initial ones are ``block.x0`` (those of the
      fitted copy ``block.controller``).
    - Outputs: ``u`` and any of ``OUTPUTS`` (``"s"``, ``"sigma"``, ``"e"``, ``"chi_hat_dot"``,
      ``"saturated"`` as 0/1, ...) named in ``outputs``, in that order.
    - The output limit: the output u is the state u clamped to the limit; while u pushes past
      it the three rates are 0 (conditional integration, the anti-windup of ``simulate``), so an
      adaptive solver keeps u at the limit up to its tolerance. ``simulate`` also projects the
      state back onto the limit after each step; a solver cannot, so the block evaluates the law
      at the projected state instead.

    Raises DsmcError for an unknown output, a non-finite t0, a missing x0 for an unfitted
    controller, or a fit that fails (bad x0, reference or model); during a simulation, for
    whatever the law rejects.
    """
    wanted = list(outputs)
    unknown = [o for o in wanted if o not in OUTPUTS]
    if unknown or "u" not in wanted[:1]:
        raise DsmcError(
            f"outputs must start with 'u' and name outputs of the law ({', '.join(OUTPUTS)}); got {wanted}"
        )
    if not isinstance(t0, (int, float)) or not math.isfinite(t0):
        raise DsmcError(f"t0 must be a finite number of seconds, got {t0!r}")
    fitted = controller.copy()
    if fitted.elapsed is None:
        if x0 is None:
            raise DsmcError("x0 (the plant's initial x1, x2) is needed to fit a fresh controller")
        fitted.begin(t0, x0, reference, model, acceleration0, check_model=check_model)
    inputs = ["x1", "x2"] + (["x2_dot"] if measured_acceleration else [])

    def law(t, states, measured):
        acceleration = measured[2] if measured_acceleration else None
        return fitted.rates(
            t, measured[:2], reference, model, states, t - t0, acceleration, check_model=check_model
        )

    def updfcn(t, states, measured, params):
        return np.array(law(t, states, measured)[0])

    def outfcn(t, states, measured, params):
        out = law(t, states, measured)[1]
        return np.array([float(getattr(out, o)) for o in wanted])

    block = control.nlsys(
        updfcn, outfcn, inputs=inputs, outputs=wanted, states=list(STATES), name=name, dt=0
    )
    block.controller = fitted
    block.x0 = np.array([fitted.u, fitted.integral_s, fitted.chi_hat])
    return block
