"""``ComputedTorque``: computed-torque PD, the classical comparison for dsmc on a robot arm."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dsmc.errors import DsmcError

__all__ = ["ComputedTorque", "ComputedTorqueOutput"]


@dataclass(frozen=True)
class ComputedTorqueOutput:
    """One sample of ``ComputedTorque``: the control ``u`` (N,) and the commanded acceleration
    ``v = r'' - kd e' - kp e`` (N,)."""

    u: np.ndarray
    v: np.ndarray


class ComputedTorque:
    """Computed-torque PD (feedback linearisation with the nominal model): with e = q - r,

        u = B^-1 (r'' - kd e' - kp e - f),   kp = p1 p2,  kd = -(p1 + p2),

    so that on the nominal model q'' = f + B u gives e'' + kd e' + kp e = 0 on every joint, whose
    poles are p1 and p2 (both < 0). u is clipped to +-``output_limit`` (per channel or for all)
    when given. It has the step API of dsmc's controller (``step(t, x, reference, model, dt,
    acceleration)``, reference values of shape (N, >= 3)), so ``dsmc.mujoco.simulate`` drives
    either; it has no state.
    """

    def __init__(self, poles: Sequence[float], output_limit: float | Sequence[float] | None = None) -> None:
        try:
            p = [float(v) for v in poles]
        except (TypeError, ValueError):
            raise DsmcError(f"poles must be two finite numbers < 0, not {poles!r}") from None
        if len(p) != 2 or not all(math.isfinite(v) and v < 0 for v in p):
            raise DsmcError(f"poles must be two finite numbers < 0, not {poles!r}")
        self.poles = (p[0], p[1])
        self.kp = p[0] * p[1]
        self.kd = -(p[0] + p[1])
        try:
            limit = None if output_limit is None else np.asarray(output_limit, dtype=np.float64)
        except (TypeError, ValueError):
            raise DsmcError(f"output_limit must be finite numbers > 0, not {output_limit!r}") from None
        if limit is not None and not (np.all(limit > 0) and np.all(np.isfinite(limit))):
            raise DsmcError(f"output_limit must be finite and > 0, not {output_limit!r}")
        self.output_limit = limit

    def step(
        self, t: float, x: Any, reference: Any, plant: Any, dt: float, acceleration: Any = None
    ) -> ComputedTorqueOutput:
        """u at (t, x) for reference values (r, r', r'', ...) per channel; ``plant`` gives the
        nominal model (``f_and_b(q, q')``, or ``model(t, x)`` with ``f`` and ``b``); ``dt`` and ``acceleration`` are
        unused (no state, no acceleration feedback). DsmcError for a singular B."""
        x = np.asarray(x, dtype=np.float64)
        r = np.asarray(reference, dtype=np.float64)
        if hasattr(plant, "f_and_b"):  # a dsmc.mujoco.Model: f and B without the partials
            f, b = plant.f_and_b(x[0], x[1])
        else:
            model = plant.model(t, x)
            f, b = np.asarray(model.f), np.asarray(model.b)
        v = r[:, 2] - self.kd * (x[1] - r[:, 1]) - self.kp * (x[0] - r[:, 0])
        try:
            u = np.linalg.solve(b, v - f)
        except np.linalg.LinAlgError as error:
            raise DsmcError(f"computed torque: B is singular at t = {t!r}, x = {x.tolist()!r}") from error
        if self.output_limit is not None:
            u = np.clip(u, -self.output_limit, self.output_limit)
        return ComputedTorqueOutput(u=u, v=v)

    def __repr__(self) -> str:
        return f"ComputedTorque(poles={self.poles!r}, output_limit={self.output_limit!r})"
