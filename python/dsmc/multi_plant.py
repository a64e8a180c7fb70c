"""What an N-channel plant written in Python provides to ``MultiController.step`` and
``simulate_multi``."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from dsmc._dsmc import MultiModel

__all__ = ["MultiPlant"]


@runtime_checkable
class MultiPlant(Protocol):
    """A plant with N coupled channels, x1' = x2, x2' = f(x, t) + B(x, t) u + d with x1, x2, u in
    R^N, written in Python.

    Any object with these two methods works; it need not inherit from this class. The state is
    passed as ``x``, a NumPy array of shape (2, N): ``x[0]`` the positions x1, ``x[1]`` the
    velocities x2 (so ``q, q_dot = x``); the inputs ``u`` as an array of shape (N,).
    ``TwoLinkArm`` and ``DecoupledPendulums`` have the same two methods. ``MultiController.step``
    calls only ``model``; ``simulate_multi`` calls both, several times per step (four RK4
    stages), with the GIL held. An exception raised by either method stops the simulation and is
    raised again by ``simulate_multi``, the controller left as it was.
    """

    def model(self, t: float, x: npt.NDArray[np.float64]) -> MultiModel:
        """The nominal model at (x, t): f, B and their partial derivatives, as a ``MultiModel``
        with N channels."""
        ...

    def acceleration(
        self, t: float, x: npt.NDArray[np.float64], u: npt.NDArray[np.float64]
    ) -> npt.ArrayLike:
        """The true accelerations x2' = f + B u + d (N numbers), the unknown d included."""
        ...
