"""``simulate``: a sampled closed loop of any controller with the step API on a MuJoCo ``Plant``."""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal, Protocol, Union

import numpy as np
import numpy.typing as npt

from dsmc.errors import DsmcError, DsmcTypeError
from dsmc.mujoco.model import Model
from dsmc.mujoco.plant import Plant
from dsmc.mujoco.selection import vector

__all__ = ["Run", "SampledController", "reference_values", "simulate"]

#: One channel's reference: a ``dsmc.Sine`` (anything with ``at(t)``), a constant, or a function
#: t -> (r, r', r'', r''').
ChannelReference = Union[float, Callable[[float], Sequence[float]], Any]


class SampledController(Protocol):
    """What ``simulate`` drives: ``dsmc``'s N-channel controller, ``ComputedTorque``, or any object
    whose ``step`` takes (t, x of shape (2, N), reference values (N, 4), model, dt, acceleration)
    and returns an object whose ``u`` (N numbers) is to be held until the next sample."""

    def step(
        self, t: float, x: np.ndarray, reference: np.ndarray, plant: Any, dt: float, acceleration: Any = None
    ) -> Any: ...


def reference_values(reference: Sequence[ChannelReference], t: float, channels: int) -> np.ndarray:
    """(r, r', r'', r''') of each channel at t, shape (N, 4); DsmcError unless finite."""
    if isinstance(reference, (str, bytes)) or not isinstance(reference, Sequence) or len(reference) != channels:
        raise DsmcTypeError(f"reference must be a sequence of {channels} channel references, not {reference!r}")
    out = np.zeros((channels, 4))
    for i, r in enumerate(reference):
        if hasattr(r, "at"):
            out[i] = r.at(t)
        elif callable(r):
            out[i] = vector(r(t), 4, f"reference[{i}]({t!r})")
        elif isinstance(r, (int, float, np.floating, np.integer)) and not isinstance(r, bool):
            out[i, 0] = float(r)
        else:
            raise DsmcTypeError(f"reference[{i}] must be a dsmc.Sine, a number or a function of t, not {r!r}")
    if not np.all(np.isfinite(out)):
        raise DsmcError(f"the reference at t = {t!r} is not finite: {out.tolist()!r}")
    return out


@dataclass(frozen=True)
class Run:
    """A sampled run: sample k at ``t[k]``, each array (K, N) but ``t`` (K,).

    ``q``, ``qd`` are the joints' state at the sample, ``u`` the control the controller computed
    there and the plant held until the next sample, ``applied`` the force MuJoCo applied over that
    period (``u`` clamped to the limits; at the last sample, u is computed but not applied and
    ``applied`` repeats the previous row), ``reference`` the references r and ``e = q - reference``.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    u: np.ndarray
    applied: np.ndarray
    reference: np.ndarray
    e: np.ndarray
    controller: Any

    def max_abs_error(self, after: float = 0.0) -> np.ndarray:
        """max |e| per channel over the samples with t >= after, shape (N,)."""
        window = self.t >= after - 1e-9
        if not np.any(window):
            raise DsmcError(f"no sample at or after t = {after!r} s (the run ends at {self.t[-1]!r} s)")
        return np.max(np.abs(self.e[window]), axis=0)

    def total_variation(self) -> np.ndarray:
        """The total variation of u per channel, sum_k |u[k+1] - u[k]|, shape (N,)."""
        return np.sum(np.abs(np.diff(self.u, axis=0)), axis=0)


def simulate(
    controller: SampledController,
    plant: Plant,
    model: Model,
    reference: Sequence[ChannelReference],
    q0: npt.ArrayLike,
    qd0: npt.ArrayLike | None = None,
    *,
    horizon: float,
    dt: float,
    acceleration: Literal["measured", "nominal"] = "measured",
) -> Run:
    """Runs ``controller`` on ``plant`` from (q0, qd0) (rates default 0) for ``horizon`` seconds,
    sampling every ``dt`` (a whole number of the plant's MuJoCo timesteps): at each sample the
    controller's ``step(t, x, reference_values, model, dt, acceleration)`` with the nominal
    ``model``, then the plant holds its ``u`` for dt. Before the first sample the actuators hold
    the controller's present ``u`` where it has one (dsmc's u(0)), else 0.
    ``acceleration="measured"`` passes MuJoCo's q'' at the sample (the previous u held; one
    ``mj_forward`` per sample), ``"nominal"`` None (dsmc then uses f + B u). Returns the ``Run``. DsmcError for bad settings (before any step)
    or what the controller or MuJoCo reject. The controller passed in is never changed: the run
    steps a deep copy (``run.controller``). The plant is reset to (q0, qd0) first and left in the
    run's final state.
    """
    if not (isinstance(horizon, (int, float)) and math.isfinite(horizon) and horizon > 0):
        raise DsmcError(f"horizon must be a finite number > 0, not {horizon!r}")
    if acceleration not in ("measured", "nominal"):
        raise DsmcError(f"acceleration must be 'measured' or 'nominal', not {acceleration!r}")
    if model.channels != plant.channels:
        raise DsmcError(f"the model has {model.channels} channels, the plant {plant.channels}")
    plant.substeps(dt)  # checks dt
    n, samples = plant.channels, int(math.floor(horizon / dt + 1e-9)) + 1
    try:  # the records, 40 N + 8 bytes a sample
        out = {name: np.empty((samples, n)) for name in ("q", "qd", "u", "applied", "reference")}
        t = dt * np.arange(samples)
    except (ValueError, MemoryError):
        raise DsmcError(f"horizon / dt = {samples - 1} samples: more than this machine can record") from None
    plant.reset(q0, qd0)
    controller = copy.deepcopy(controller)
    held = getattr(controller, "u", None)  # dsmc's u(0); a controller without one starts at 0
    if held is not None:
        plant.hold(held)
    for k in range(samples):
        x = plant.state
        r = reference_values(reference, float(t[k]), n)
        measured = plant.acceleration if acceleration == "measured" else None
        u = vector(controller.step(float(t[k]), x, r, model, dt, measured).u, n, "the controller's u")
        if k + 1 < samples:
            plant.hold(u)
            plant.advance(dt)
        out["q"][k], out["qd"][k], out["u"][k], out["reference"][k] = x[0], x[1], u, r[:, 0]
        out["applied"][k] = plant.applied
    return Run(t=t, e=out["q"] - out["reference"], controller=controller, **out)
