"""What a plant written in Python provides to ``Controller.step`` and ``simulate``."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from dsmc._dsmc import Model

__all__ = ["Plant"]


@runtime_checkable
class Plant(Protocol):
    """A second-order plant x1' = x2, x2' = f(x, t) + b(x, t) u + d (eq. 2), written in Python.

    Any object with these two methods works; it need not inherit from this class. The state is
    passed as the tuple ``x = (x1, x2)``. ``InvertedPendulum`` has the same two methods.
    ``Controller.step`` calls only ``model``; ``simulate`` calls both, several times per step
    (four RK4 stages), with the GIL held. An exception raised by either method stops the
    simulation and is raised again by ``simulate``, the controller left as it was.
    """

    def model(self, t: float, x: tuple[float, float]) -> Model:
        """The nominal model at (x, t): f, b and their partial derivatives, as a ``Model``."""
        ...

    def acceleration(self, t: float, x: tuple[float, float], u: float) -> float:
        """The true acceleration x2' = f + b u + d(x, t, u), the unknown d included."""
        ...
