"""``Model``: the nominal model x2' = f(x) + B(x) u of a MuJoCo model's joints, as the law (13)
needs it, with f, B from MuJoCo and their partials by dsmc's central differences."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence

import mujoco
import numpy as np
import numpy.typing as npt

from dsmc.modeling import model_from_multi
from dsmc.mujoco.selection import JointChannels, ModelSource, vector

__all__ = ["Model"]


class Model(JointChannels):
    """The nominal model of a MuJoCo model's joints: x1 = q, x2 = q' of ``joints``, u the
    controls of ``actuators`` (see ``dsmc.mujoco.selection.select`` for the defaults), and

        f(q, q') = [M^-1 (qfrc_passive - qfrc_bias)]_joints,
        B(q)     = [M^-1 A^T]_joints,actuators diag(gain),

    with M the joint-space inertia (``mj_fullM``'s), qfrc_bias = C(q, q') q' + g(q),
    qfrc_passive the springs, damping, gravity compensation and fluid forces, A the actuators'
    moment arms (``actuator_moment``, nu x nv) and gain each motor's force per unit control. These
    are MuJoCo's own quantities, computed by ``mj_fwdPosition`` and ``mj_fwdVelocity`` at (q, q'):
    what MuJoCo's forward dynamics gives before its constraint solver. So joint limits, contacts
    and dry friction (``frictionloss``, a constraint in MuJoCo) are not in f: the model is the
    smooth part, as a nominal model should be. Joints not selected are where ``qpos0`` puts them,
    at rest, and free (f and B are the selected joints' rows of the whole model's, e.g. with a
    Gymnasium env's target joints aside).

    ``model(t, x)`` (x of shape (2, N)) returns the N-channel model object the controller's
    ``step`` takes, with the six partials. MuJoCo is time-invariant, so df/dt = dB/dt = 0, and B
    depends on q only, so dB/dq' = 0; these come out exactly 0. df/dq, df/dq' and dB/dq are
    central differences with dsmc's step h = cbrt(eps) max(1, |v|) (``dsmc.model_from_multi``
    with ``method="central"``). Their error is h^2 |g'''| / 6 plus MuJoCo's rounding of f or B
    divided by h; MuJoCo's f carries a few 1e-14 (a few eps times the torques summed), so the
    second term dominates: better than 1e-8 relative, on the scale 1 + |partial| (on the
    two-link arm at 40 random states with rates up to 3 rad/s: worst 1.6e-9, 8.5e-9 absolute on
    df/dq; tests/test_mujoco.py checks them against the closed form within that error bound
    and against a five-point difference). ``acceleration(t, x, u)`` is the nominal f + B u, so a
    ``Model`` is also a plant ``dsmc.simulate`` can integrate with an N-channel ``Controller``.

    Cost per ``model`` call: 4 N + 1 evaluations of MuJoCo's position and velocity stages (f and
    B share each point; the t-differences reuse the centre) and as many solves with M.
    """

    def __init__(
        self,
        model: ModelSource,
        joints: Sequence[str | int] | None = None,
        actuators: Sequence[str | int] | None = None,
    ) -> None:
        super().__init__(model, joints, actuators)
        self._moment = np.zeros((self.mjmodel.nu, self.mjmodel.nv))
        # Every point of one model() call's stencil, so that f and B share the evaluations.
        self._cache: OrderedDict[bytes, tuple[np.ndarray, np.ndarray]] = OrderedDict()
        self._cache_size = 4 * self.channels + 3
        self._plant = model_from_multi(
            lambda t, q, qd: self.f_and_b(q, qd)[0],
            lambda t, q, qd: self.f_and_b(q, qd)[1],
            self.channels,
            method="central",
        )

    def f_and_b(self, q: npt.ArrayLike, qd: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """f (N,) and B (N, N) at joint positions q and rates qd (see the class docs), new arrays
        the caller may change. Cost: one
        position and one velocity stage of MuJoCo and one solve with M for N + 1 right-hand
        sides (none when (q, qd) was among the last 4 N + 3 points). DsmcError unless q and qd
        are N finite numbers each."""
        q, qd = vector(q, self.channels, "q"), vector(qd, self.channels, "qd")
        key = q.tobytes() + qd.tobytes()
        hit = self._cache.get(key)
        if hit is not None:
            self._cache.move_to_end(key)
            return hit[0].copy(), hit[1].copy()  # the caller's to change; the cache keeps its own
        m, d, s = self.mjmodel, self.data, self.selection
        d.qpos[s.qpos] = q
        d.qvel[s.dof] = qd
        mujoco.mj_fwdPosition(m, d)
        mujoco.mj_fwdVelocity(m, d)
        mujoco.mju_sparse2dense(self._moment, d.actuator_moment, d.moment_rownnz, d.moment_rowadr, d.moment_colind)
        rhs = np.vstack([d.qfrc_passive - d.qfrc_bias, self._moment[s.actuator] * s.gain[:, None]])
        solved = np.empty_like(rhs)
        mujoco.mj_solveM(m, d, solved, rhs)  # each row: M^-1 row
        result = (solved[0, s.dof].copy(), solved[1:, s.dof].T.copy())
        self._cache[key] = result
        if len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return result[0].copy(), result[1].copy()

    def model(self, t: float, x: npt.ArrayLike):  # -> the N-channel model of dsmc
        """f, B and their partials at state x = (q, q') (shape (2, N)), as the N-channel model
        object the controller's ``step`` takes. DsmcError for a state of the wrong shape or not
        finite."""
        return self._plant.model(t, x)

    def acceleration(self, t: float, x: npt.ArrayLike, u: npt.ArrayLike) -> np.ndarray:
        """The nominal joint accelerations f + B u, shape (N,)."""
        return self._plant.acceleration(t, x, u)

    def __repr__(self) -> str:
        return f"dsmc.mujoco.Model({self._describe()})"
