"""Which of a MuJoCo model's joints and actuators are dsmc's channels, shared by ``Plant`` and
``Model``: channel i is joint ``joints[i]`` (x1_i its angle or position, x2_i its rate) and
actuator ``actuators[i]`` (u_i its control input)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Union

import mujoco
import numpy as np

from dsmc.errors import DsmcError, DsmcTypeError

__all__ = ["MAX_CHANNELS", "JointChannels", "Selection", "load", "select", "vector"]

#: dsmc's N-channel controller takes N = 1, 2 or 3 channels.
MAX_CHANNELS = 3

#: A MuJoCo model, or the path of an MJCF (XML) file to load it from.
ModelSource = Union[mujoco.MjModel, str, Path]

_ONE_DOF_JOINTS = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


def load(model: ModelSource) -> mujoco.MjModel:
    """``model`` itself, or the model of the MJCF file at that path; DsmcError if it cannot load."""
    if isinstance(model, mujoco.MjModel):
        return model
    if isinstance(model, (str, Path)):
        try:
            return mujoco.MjModel.from_xml_path(str(model))
        except ValueError as error:  # MuJoCo's parse and compile errors
            raise DsmcError(f"cannot load the MuJoCo model {str(model)!r}: {error}") from error
    raise DsmcTypeError(f"model must be a mujoco.MjModel or the path of an MJCF file, not {type(model).__name__}")


@dataclass(frozen=True)
class Selection:
    """The channels' indices into a MuJoCo model's arrays."""

    #: The joints' names (or "joint <id>" for an unnamed one), one per channel.
    joint_names: tuple[str, ...]
    #: Where each joint's coordinate is in qpos.
    qpos: np.ndarray
    #: Where each joint's rate is in qvel (and its row in M, qacc, qfrc_*).
    dof: np.ndarray
    #: The actuators' ids, one per channel.
    actuator: np.ndarray
    #: Each actuator's force per unit control, gainprm[0] (the force is gain * ctrl).
    gain: np.ndarray

    @property
    def channels(self) -> int:
        """The number of channels N."""
        return len(self.dof)


def _ids(model: mujoco.MjModel, kind: str, given: Sequence[str | int], count: int) -> list[int]:
    """The ids of the named (or numbered) joints or actuators, each checked."""
    object_type = mujoco.mjtObj.mjOBJ_JOINT if kind == "joint" else mujoco.mjtObj.mjOBJ_ACTUATOR
    ids = []
    for item in given:
        if isinstance(item, str):
            index = mujoco.mj_name2id(model, object_type, item)
            if index < 0:
                raise DsmcError(f"the model has no {kind} named {item!r}")
        elif isinstance(item, (int, np.integer)) and not isinstance(item, bool):
            index = int(item)
            if not 0 <= index < count:
                raise DsmcError(f"{kind} {index} does not exist: the model has {count} {kind}s")
        else:
            raise DsmcTypeError(f"a {kind} is given by its name or id, not {type(item).__name__}")
        if index in ids:
            raise DsmcError(f"{kind} {item!r} is given twice")
        ids.append(index)
    return ids


def _check_actuator(model: mujoco.MjModel, index: int) -> float:
    """Actuator ``index``'s gain, after checking that its force is gain * ctrl (no activation
    dynamics, a fixed gain, no bias): what makes B = M^-1 (moment arms) (gains) exact."""
    name = model.actuator(index).name or f"actuator {index}"
    if int(model.actuator_dyntype[index]) != int(mujoco.mjtDyn.mjDYN_NONE):
        raise DsmcError(f"{name} has activation dynamics: dsmc.mujoco needs force = gain * ctrl (a motor)")
    if int(model.actuator_gaintype[index]) != int(mujoco.mjtGain.mjGAIN_FIXED):
        raise DsmcError(f"{name} has a state-dependent gain: dsmc.mujoco needs force = gain * ctrl (a motor)")
    if int(model.actuator_biastype[index]) != int(mujoco.mjtBias.mjBIAS_NONE):
        raise DsmcError(f"{name} has a bias force (a servo): dsmc.mujoco needs force = gain * ctrl (a motor)")
    gain = float(model.actuator_gainprm[index, 0])
    if gain == 0.0:
        raise DsmcError(f"{name} has gain 0: its control moves nothing")
    return gain


def select(
    model: mujoco.MjModel, joints: Sequence[str | int] | None, actuators: Sequence[str | int] | None
) -> Selection:
    """The channels: ``joints`` (names or ids of hinge or slide joints; default every joint of
    the model, which must then all be hinges or slides) and ``actuators`` (names or ids; default
    every actuator), as many of each, 1 to 3. DsmcError for anything else."""
    for kind, given in (("joints", joints), ("actuators", actuators)):
        if isinstance(given, (str, bytes)):  # a name is a sequence of letters: not what was meant
            raise DsmcTypeError(f"{kind} must be a sequence of names or ids, not the string {given!r}: [{given!r}]")
    joint_ids = list(range(model.njnt)) if joints is None else _ids(model, "joint", list(joints), model.njnt)
    actuator_ids = list(range(model.nu)) if actuators is None else _ids(model, "actuator", list(actuators), model.nu)
    for j in joint_ids:
        if int(model.jnt_type[j]) not in _ONE_DOF_JOINTS:
            raise DsmcError(f"joint {model.joint(j).name or j!r} is not a hinge or slide joint: a channel needs one coordinate")
    if not 1 <= len(joint_ids) <= MAX_CHANNELS:
        raise DsmcError(f"dsmc.mujoco takes 1 to {MAX_CHANNELS} joints (channels), not {len(joint_ids)}")
    if len(actuator_ids) != len(joint_ids):
        raise DsmcError(f"one actuator per joint: {len(joint_ids)} joints but {len(actuator_ids)} actuators")
    return Selection(
        joint_names=tuple(model.joint(j).name or f"joint {j}" for j in joint_ids),
        qpos=np.array([model.jnt_qposadr[j] for j in joint_ids]),
        dof=np.array([model.jnt_dofadr[j] for j in joint_ids]),
        actuator=np.array(actuator_ids),
        gain=np.array([_check_actuator(model, a) for a in actuator_ids]),
    )


def vector(value: object, n: int, name: str) -> np.ndarray:
    """``value`` as a finite float array of shape (n,); DsmcError otherwise."""
    try:
        out = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise DsmcError(f"{name} must be {n} numbers, not {value!r}") from None
    if out.shape != (n,):
        raise DsmcError(f"{name} must have shape ({n},), not {out.shape}")
    if not np.all(np.isfinite(out)):
        raise DsmcError(f"{name} must be finite, not {out.tolist()!r}")
    return out


class JointChannels:
    """What ``Plant`` and ``Model`` share: the MuJoCo model (``mjmodel``), the channels
    (``selection``, from ``joints`` and ``actuators`` as ``select`` takes them) and a ``data``
    of MuJoCo's to compute in."""

    def __init__(
        self,
        model: ModelSource,
        joints: Sequence[str | int] | None = None,
        actuators: Sequence[str | int] | None = None,
    ) -> None:
        self.mjmodel = load(model)
        self.selection = select(self.mjmodel, joints, actuators)
        self.data = mujoco.MjData(self.mjmodel)

    @property
    def channels(self) -> int:
        """The number of channels N."""
        return self.selection.channels

    def _describe(self) -> str:
        """"N channels: joint, joint", for reprs."""
        return f"{self.channels} channels: " + ", ".join(self.selection.joint_names)
