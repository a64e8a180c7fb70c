"""What a plant written in Python provides to ``Controller.step`` and ``simulate``: ``Plant`` for
the scalar controller, ``MultiPlant`` for an N-channel one (``Controller(channels=N)``). Any object with the two methods works; it need not inherit from these.
``dsmc.model_from`` and ``dsmc.model_from_multi`` build the ``model`` method from f and b."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np
import numpy.typing as npt

from dsmc._dsmc import Model, MultiModel

__all__ = ["MultiPlant", "Plant"]


@runtime_checkable
class Plant(Protocol):
    """A second-order plant x1' = x2, x2' = f(x, t) + b(x, t) u + d (eq. 2), written in Python.

    The state is passed as the tuple ``x = (x1, x2)``. ``InvertedPendulum`` has the same two
    methods. ``Controller.step`` calls only ``model``; ``simulate`` calls both, several times per
    step (four RK4 stages), with the GIL held, and checks ``model``'s partial derivatives once
    against finite differences (``dsmc.check_model``; ``check_model=False`` skips it). An
    exception raised by either method stops the simulation and is raised again by ``simulate``;
    the controller passed in is never changed.
    """

    def model(self, t: float, x: tuple[float, float]) -> Model:
        """The nominal model at (x, t): f, b and their partial derivatives, as a ``Model``."""
        ...

    def acceleration(self, t: float, x: tuple[float, float], u: float) -> float:
        """The true acceleration x2' = f + b u + d(x, t, u), the unknown d included."""
        ...


@runtime_checkable
class MultiPlant(Protocol):
    """A plant with N coupled channels, x1' = x2, x2' = f(x, t) + B(x, t) u + d with x1, x2, u in
    R^N, written in Python.

    The state is passed as ``x``, a NumPy array of shape (2, N): ``x[0]`` the positions x1,
    ``x[1]`` the velocities x2 (so ``q, q_dot = x``); the inputs ``u`` as an array of shape (N,).
    ``TwoLinkArm`` and ``DecoupledPendulums`` have the same two methods. ``Controller.step``
    calls only ``model``; ``simulate`` calls both, several times per step (four RK4
    stages), with the GIL held. An exception raised by either method stops the simulation and is
    raised again by ``simulate``; the controller passed in is never changed.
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
