"""dsmc on MuJoCo plants (the ``mujoco`` extra: ``pip install "dsmc[mujoco]"``).

- ``Plant(model, joints=..., actuators=...)``: the truth, integrated by MuJoCo (its integrator,
  its timestep, as many steps per control sample as fit, its torque limits).
- ``Model(model, joints=..., actuators=...)``: a nominal model whose f and B are MuJoCo's,
  f = M^-1 (passive - bias) and B = M^-1 times the actuators' moment arms, with the partials the
  law needs; build it from a copy of the model with errors (``scaled``) to test robustness.
- ``simulate(controller, plant, model, reference, q0, horizon=..., dt=...)``: the sampled closed
  loop, returning a ``Run`` of NumPy arrays (t, q, qd, u, applied, reference, e).
- ``ComputedTorque(poles)``: computed-torque PD, the comparison.
- ``arm()`` / ``arm_path()``: the shipped MJCF two-link arm (``ARM_JOINTS``).

>>> import dsmc, dsmc.mujoco as dm
>>> plant = dm.Plant(dm.arm())
>>> model = dm.Model(dm.scaled(dm.arm(), mass=1.25, damping=0.0, frictionloss=0.0))
>>> run = dm.simulate(dm.ComputedTorque((-10.0, -10.0)), plant, model, [dsmc.Sine(0.5), 0.4],
...                   [0.2, 0.6], horizon=1.0, dt=2e-3)
>>> run.q.shape
(501, 2)

``python -m dsmc mujoco`` is the study built on them (``dsmc.studies.mujoco``).
"""

from __future__ import annotations

try:
    import mujoco as _mujoco  # noqa: F401
except ImportError as error:  # pragma: no cover - without the extra
    raise ImportError('dsmc.mujoco needs MuJoCo: pip install "dsmc[mujoco]"') from error

from dsmc.mujoco.computed_torque import ComputedTorque, ComputedTorqueOutput
from dsmc.mujoco.loop import Run, SampledController, reference_values, simulate
from dsmc.mujoco.model import Model
from dsmc.mujoco.plant import Plant
from dsmc.mujoco.shipped import ARM_ACTUATORS, ARM_JOINTS, arm, arm_path, scaled

__all__ = [
    "ARM_ACTUATORS",
    "ARM_JOINTS",
    "ComputedTorque",
    "ComputedTorqueOutput",
    "Model",
    "Plant",
    "Run",
    "SampledController",
    "arm",
    "arm_path",
    "reference_values",
    "scaled",
    "simulate",
]
