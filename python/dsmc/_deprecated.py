"""The N-channel names of dsmc 0.x before one ``Controller`` served any number of channels, kept
for one release: each still works and warns (``DeprecationWarning``) when it is looked up.

- ``MultiController(...)`` is ``Controller(...)`` with the channel count required;
- ``simulate_multi(...)`` is ``simulate(...)``;
- ``MultiStepOutput`` and ``MultiSimulation`` are ``StepOutput`` and ``Simulation`` (whose fields
  then have a channel axis; ``sim.x1`` and ``sim.x2`` are ``sim.x[:, 0]`` and ``sim.x[:, 1]``).

Pickles made under the old names load as the new classes.
"""

from __future__ import annotations

import warnings
from typing import Any

from dsmc._dsmc import Controller, Simulation, StepOutput, simulate
from dsmc.errors import DsmcTypeError


def _per_channel(value: Any) -> bool:
    return isinstance(value, (list, tuple)) or getattr(value, "ndim", 0) >= 1


def MultiController(gains: Any = None, *, channels: int | None = None, **settings: Any) -> Controller:
    """``Controller(gains, channels=channels, **settings)``, which must have a channel count."""
    if channels is None and not any(_per_channel(v) for v in (gains, *settings.values())):
        raise DsmcTypeError(
            "the number of channels is unknown: give channels=N, or gains or a setting as a sequence "
            "with one entry per channel"
        )
    return Controller(gains, channels=channels, **settings)


def simulate_multi(controller: Controller, plant: Any, reference: Any, x0: Any, **keywords: Any) -> Simulation:
    """``simulate(controller, plant, reference, x0, **keywords)``."""
    return simulate(controller, plant, reference, x0, **keywords)


_ALIASES: dict[str, tuple[Any, str]] = {
    "MultiController": (MultiController, "dsmc.Controller(..., channels=N)"),
    "MultiStepOutput": (StepOutput, "dsmc.StepOutput"),
    "MultiSimulation": (Simulation, "dsmc.Simulation"),
    "simulate_multi": (simulate_multi, "dsmc.simulate"),
}


def __getattr__(name: str) -> Any:
    """The deprecated name `name` of the package, with its DeprecationWarning."""
    if name not in _ALIASES:
        raise AttributeError(f"module 'dsmc' has no attribute {name!r}")
    value, instead = _ALIASES[name]
    warnings.warn(f"dsmc.{name} is deprecated; use {instead}", DeprecationWarning, stacklevel=2)
    return value
