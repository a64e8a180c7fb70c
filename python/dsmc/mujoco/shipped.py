"""The MJCF arm shipped with dsmc, and model errors made to order."""

from __future__ import annotations

import copy
import math
from importlib import resources
from pathlib import Path

import mujoco

from dsmc.errors import DsmcError

__all__ = ["ARM_ACTUATORS", "ARM_JOINTS", "arm", "arm_path", "scaled"]

#: The shipped arm's joints, in channel order, and its motors (same names).
ARM_JOINTS = ("shoulder", "elbow")
ARM_ACTUATORS = ARM_JOINTS


def arm_path() -> Path:
    """The path of the shipped MJCF arm, ``arm.xml`` (package data): ``dsmc.TwoLinkArm.standard()``'s
    links in MuJoCo, with joint damping 0.5 and 0.3 N m s/rad, dry friction 0.2 and 0.1 N m, and
    torque limits 60 and 30 N m (shoulder, elbow); MuJoCo's implicitfast integrator, 0.5 ms."""
    return Path(str(resources.files("dsmc.mujoco") / "arm.xml"))


def arm() -> mujoco.MjModel:
    """The shipped MJCF arm (``arm_path()``), loaded."""
    return mujoco.MjModel.from_xml_path(str(arm_path()))


def scaled(model: mujoco.MjModel, *, mass: float = 1.0, damping: float = 1.0, frictionloss: float = 1.0) -> mujoco.MjModel:
    """A copy of ``model`` with every body's mass and inertia times ``mass``, every joint's
    damping times ``damping`` and dry friction times ``frictionloss``: a nominal model with
    known errors (``scaled(arm(), mass=1.25, damping=0, frictionloss=0)`` is 25 % heavier than the
    arm and frictionless). Each factor finite and >= 0 (``mass`` > 0), else DsmcError."""
    if not (math.isfinite(mass) and mass > 0):
        raise DsmcError(f"mass must be a finite factor > 0, not {mass!r}")
    for name, value in (("damping", damping), ("frictionloss", frictionloss)):
        if not (math.isfinite(value) and value >= 0):
            raise DsmcError(f"{name} must be a finite factor >= 0, not {value!r}")
    out = copy.deepcopy(model)
    out.body_mass[:] *= mass
    out.body_inertia[:] *= mass
    out.dof_damping[:] *= damping
    out.dof_frictionloss[:] *= frictionloss
    return out
