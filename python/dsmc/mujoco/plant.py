"""``Plant``: the true plant, integrated by MuJoCo with the model's own integrator and timestep."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import numpy.typing as npt

from dsmc.errors import DsmcError, DsmcTypeError
from dsmc.mujoco.selection import JointChannels, vector

__all__ = ["Plant"]


class Plant(JointChannels):
    """A MuJoCo model's joints as the plant a sampled controller drives: the truth, with
    everything MuJoCo simulates (dry friction, joint limits, contacts, the other bodies).

    Channel i is joint ``joints[i]`` and actuator ``actuators[i]`` (defaults: every joint and
    actuator; see ``dsmc.mujoco.selection.select``). ``hold(u)`` sets the actuators' controls,
    ``advance(duration)`` runs ``mj_step`` for duration / timestep steps with them held (MuJoCo's
    integrator and ``opt.timestep``; the duration must be a whole number of steps), and ``state``
    reads (q, q'). Torque limits are MuJoCo's: it clamps each control to ``ctrlrange`` and each
    force to ``forcerange`` where the model says so; ``applied`` is the force it applied,
    ``limits`` the bounds (gain times ctrlrange, within forcerange).
    """

    #: Whether ``data`` holds MuJoCo's forward dynamics at the present state and controls.
    _forward_done = False

    @property
    def timestep(self) -> float:
        """MuJoCo's integration step ``opt.timestep``, s."""
        return float(self.mjmodel.opt.timestep)

    @property
    def time(self) -> float:
        """MuJoCo's simulated time, s."""
        return float(self.data.time)

    @property
    def state(self) -> np.ndarray:
        """(q, q') of the channels' joints, shape (2, N) (a copy)."""
        s = self.selection
        return np.array([self.data.qpos[s.qpos], self.data.qvel[s.dof]])

    @property
    def acceleration(self) -> np.ndarray:
        """The joints' true accelerations q'' now, with the controls held (MuJoCo's forward
        dynamics, constraints included), shape (N,). Cost: one ``mj_forward`` after a change."""
        if not self._forward_done:
            mujoco.mj_forward(self.mjmodel, self.data)
            self._forward_done = True
        return self.data.qacc[self.selection.dof].copy()

    @property
    def applied(self) -> np.ndarray:
        """The actuators' forces (torques for hinges) over the last step, after MuJoCo's clamps,
        shape (N,)."""
        return self.data.actuator_force[self.selection.actuator].copy()

    @property
    def limits(self) -> np.ndarray:
        """Each actuator's bounds on its force, shape (N, 2) (low, high); +-inf where unlimited."""
        m, s = self.mjmodel, self.selection
        out = np.full((self.channels, 2), (-math.inf, math.inf))
        for i, a in enumerate(s.actuator):
            if m.actuator_ctrllimited[a]:
                out[i] = np.sort(s.gain[i] * m.actuator_ctrlrange[a])
            if m.actuator_forcelimited[a]:
                low, high = m.actuator_forcerange[a]
                out[i] = (max(out[i, 0], low), min(out[i, 1], high))
        return out

    def reset(self, q: npt.ArrayLike, qd: npt.ArrayLike | None = None) -> None:
        """Back to time 0, every other joint at ``qpos0`` and rest, controls 0, and the channels'
        joints at q with rates qd (default 0). DsmcError for a wrong shape or a non-finite value
        (then nothing changes)."""
        n = self.channels
        q = vector(q, n, "q")
        qd = np.zeros(n) if qd is None else vector(qd, n, "qd")
        mujoco.mj_resetData(self.mjmodel, self.data)
        self.data.qpos[self.selection.qpos] = q
        self.data.qvel[self.selection.dof] = qd
        self._forward_done = False

    def hold(self, u: npt.ArrayLike) -> None:
        """Sets the actuators' controls to u (N numbers; MuJoCo clamps them to ctrlrange).
        DsmcError for a wrong shape or a non-finite value (then nothing changes)."""
        self.data.ctrl[self.selection.actuator] = vector(u, self.channels, "u")
        self._forward_done = False

    def substeps(self, duration: float) -> int:
        """How many MuJoCo steps make ``duration``; DsmcError unless a whole number >= 1 (to 1e-9)."""
        if isinstance(duration, bool) or not isinstance(duration, (int, float)):
            raise DsmcTypeError(f"the control period must be a number of seconds, not {duration!r}")
        steps = duration / self.timestep
        count = round(steps) if math.isfinite(steps) else 0  # round() refuses NaN and infinities
        if count < 1 or abs(steps - count) > 1e-9 * max(1.0, steps):
            raise DsmcError(
                f"the control period {duration!r} s must be a whole number of MuJoCo's timestep "
                f"{self.timestep!r} s"
            )
        return count

    def advance(self, duration: float) -> None:
        """Integrates ``duration`` seconds with the controls held: ``substeps(duration)`` calls of
        ``mj_step``. DsmcError if MuJoCo's state stops being finite (MuJoCo resets it then)."""
        steps = self.substeps(duration)
        mujoco.mj_step(self.mjmodel, self.data, steps)
        self._forward_done = False
        if self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            raise DsmcError(f"MuJoCo's accelerations stopped being finite by t = {self.time:.6g} s (it reset the state)")

    def __repr__(self) -> str:
        return f"dsmc.mujoco.Plant({self._describe()}; timestep {self.timestep:g} s)"
