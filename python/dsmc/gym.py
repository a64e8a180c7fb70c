"""Gymnasium environments and policies (needs the ``gym`` extra).

``import dsmc.gym`` registers ``dsmc/PendulumTracking-v0``, the paper's study as an environment:

>>> import gymnasium, dsmc.gym
>>> env = gymnasium.make("dsmc/PendulumTracking-v0")
>>> result = dsmc.gym.run_episode(env, dsmc.gym.PaperPolicy(env), seed=0)
>>> result.steps, bool(result.max_error_after_2s < 5e-3)
(10000, True)

``PaperPolicy`` runs the paper's controller on it (the baseline an RL agent is compared with), and
``CartPolePolicy`` drives Gymnasium's own ``CartPole-v1`` with dsmc.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import gymnasium
import numpy as np
from gymnasium import spaces

from dsmc._dsmc import Controller, Disturbance, InvertedPendulum, Sine
from dsmc.errors import DsmcError

ENV_ID = "dsmc/PendulumTracking-v0"


class PendulumTrackingEnv(gymnasium.Env):
    """The paper's study (Section 4): the inverted pendulum of eq. (29) with its disturbance
    d = 0.3 cos x1 + 0.2 cos(pi t) + 0.1 sin(1.5 t) u tracks x1d = 0.5 sin t from x(0) = (0.5, -1).

    - Action: the force u = max_force a, a in the Box [-1, 1] (float64), held over one step of dt.
    - Observation (float64): x1 (rad), x2 (rad/s), x1d and x1d' at the present time.
    - Reward per step: -(error_weight e^2 + effort_weight u^2) dt, e = x1 - x1d after the step,
      so the return is minus the integral of the quadratic cost over the episode.
    - Episode: horizon / dt steps (the paper's 10 s at 1 ms: 10,000), truncated there; terminated
      early if |x1| exceeds fall_angle (the pendulum has fallen).
    - The plant: one RK4 step of dsmc.InvertedPendulum per step, the sampled mode of
      dsmc.simulate; ``info`` holds the time ``t``, the reference (x1d, x1d', x1d'', x1d''') and
      the measured ``acceleration`` x2' (the true f + b u + d with the force held now).
    - Seeding: ``reset(seed=)`` seeds the initial state x(0) = x0 + x0_spread U(-1, 1)^2 (with the
      default x0_spread = 0, the paper's x(0) whatever the seed).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        *,
        dt: float = 1e-3,
        horizon: float = 10.0,
        max_force: float = 20.0,
        error_weight: float = 1.0,
        effort_weight: float = 1e-4,
        x0: tuple[float, float] = (0.5, -1.0),
        x0_spread: float = 0.0,
        fall_angle: float = 1.2,
    ):
        # Ranges that keep the rewards finite (E13: error_weight = 1e200 gave -inf): until the step
        # that falls |e| < fall_angle + 1 (the reference's amplitude) and |u| <= max_force, so
        # |reward| <= (1e9 (pi/2 + 1)^2 + 1e9 1e18) 0.1; a step whose reward still is not finite raises.
        for name, value, high in [("dt", dt, 0.1), ("horizon", horizon, 1e9), ("max_force", max_force, 1e9),
                                  ("fall_angle", fall_angle, math.pi / 2)]:
            if not (value > 0 and value <= high):
                raise DsmcError(f"{name} must be in (0, {high:g}], got {value!r}")
        for name, value in [("error_weight", error_weight), ("effort_weight", effort_weight), ("x0_spread", x0_spread)]:
            if not (value >= 0 and value <= 1e9):
                raise DsmcError(f"{name} must be in [0, 1e9], got {value!r}")
        if horizon / dt > 1e12:
            raise DsmcError(f"horizon / dt must be at most 1e12 steps, got {horizon / dt:g}")
        self.plant = InvertedPendulum.paper()
        self.reference = Sine.paper()
        self.dt, self.max_force, self.fall_angle = dt, max_force, fall_angle
        self.steps = round(horizon / dt)
        self.error_weight, self.effort_weight = error_weight, effort_weight
        self.x0, self.x0_spread = np.array(x0, dtype=float), x0_spread
        self.action_space = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float64)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(4,), dtype=np.float64)
        self._x, self._t, self._k, self._u = self.x0.copy(), 0.0, 0, 0.0

    def _reference(self):
        return self.reference.at(self._t)

    def _observe(self):
        r = self._reference()
        info = {
            "t": self._t,
            "reference": tuple(r),
            "acceleration": self.plant.acceleration(self._t, self._x, self._u),
        }
        return np.array([self._x[0], self._x[1], r[0], r[1]]), info

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        spread = self.x0_spread * self.np_random.uniform(-1.0, 1.0, size=2)
        self._x, self._t, self._k, self._u = self.x0 + spread, 0.0, 0, 0.0
        return self._observe()

    def step(self, action):
        values = np.asarray(action, dtype=float)
        if values.shape not in ((), (1,)):
            raise DsmcError(f"action must have shape (1,) (the action space's), not {values.shape}")
        raw = float(values.reshape(-1)[0])
        if not math.isfinite(raw):
            # Clipping would turn an infinite action into full force without a word.
            raise DsmcError(f"action must be finite, not {raw}: the force u = max_force * action")
        u = self.max_force * min(1.0, max(-1.0, raw))
        self._x, self._u = np.asarray(self.plant.step(self._x, u, self._t, self.dt)), u
        self._k += 1
        self._t = self._k * self.dt
        obs, info = self._observe()
        e = obs[0] - obs[2]
        reward = -(self.error_weight * e * e + self.effort_weight * self._u * self._u) * self.dt
        if not math.isfinite(reward):  # the bounds above prevent it; the state cannot reach here unbounded
            raise DsmcError(f"the reward of the step at t = {self._t:g} s is not finite (the state: {self._x.tolist()})")
        terminated = bool(abs(self._x[0]) > self.fall_angle)
        truncated = self._k >= self.steps
        return obs, float(reward), terminated, truncated, info


class PaperPolicy:
    """The paper's controller as a policy on a PendulumTrackingEnv (or a wrapper of one):
    ``policy(obs, info)`` steps a
    dsmc.Controller (the paper's law by default) at the observation, with the measured x2' from
    ``info`` (``acceleration="nominal"`` uses f + b u instead) and returns the action u / max_force.
    Sampled at the environment's dt, it reproduces dsmc.simulate(..., mode="sampled") while |u|
    stays below max_force. ``reset()`` starts a new episode (a fresh terminal function)."""

    def __init__(self, env: gymnasium.Env, controller: Controller | None = None, *, acceleration="measured"):
        if acceleration not in ("measured", "nominal"):
            raise DsmcError(f"acceleration must be 'measured' or 'nominal', got {acceleration!r}")
        self.env, self.measured = env.unwrapped, acceleration == "measured"
        if not isinstance(self.env, PendulumTrackingEnv):
            raise DsmcError(f"PaperPolicy runs on a PendulumTrackingEnv, not {type(self.env).__name__}")
        self.controller = Controller.paper() if controller is None else controller.copy()
        self._initial = self.controller.copy()

    def reset(self) -> None:
        self.controller = self._initial.copy()

    def __call__(self, obs, info) -> np.ndarray:
        acceleration = info["acceleration"] if self.measured else None
        out = self.controller.step(info["t"], obs[:2], info["reference"], self.env.plant, self.env.dt, acceleration)
        return np.array([out.u / self.env.max_force])


@dataclass(frozen=True)
class Episode:
    """One episode's score: the return, the steps taken, max |x1 - x1d| over t >= 2 s."""

    episode_return: float
    steps: int
    max_error_after_2s: float


def run_episode(env, policy: PaperPolicy, seed: int | None = None) -> Episode:
    """Runs one episode of ``policy(obs, info)`` on a PendulumTrackingEnv (or a wrapper of one)."""
    policy.reset()
    obs, info = env.reset(seed=seed)
    total, steps, worst = 0.0, 0, 0.0
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        total, steps = total + reward, steps + 1
        if info["t"] >= 2.0:
            worst = max(worst, float(abs(obs[0] - obs[2])))
        if terminated or truncated:
            return Episode(total, steps, worst)


class CartPolePolicy:
    """dsmc driving Gymnasium's CartPole-v1: ``policy(obs)`` -> action 0 (push left) or 1 (right).

    - The pole: CartPole's angle equation is eq. (29) with the paper's masses, length and gravity,
      the force entering with the opposite sign (CartPole's theta'' has -cos(theta) F). The inner
      loop is a dsmc.Controller (the recommended one by default) on dsmc.InvertedPendulum without
      disturbance, sampled at CartPole's 20 ms, its output limit the 10 N of the actuator
      (anti-windup); the force applied is F = -u.
    - The cart: an outer PD loop sets the pole's angle reference, theta_ref = -(position_gain x +
      velocity_gain x') / g, clipped to +-max_lean rad: a pole held leaning at theta accelerates
      the cart by about g tan(theta), so the cart follows x'' = -position_gain x -
      velocity_gain x'. The reference enters as a set point (its derivatives 0).
    - The action: CartPole pushes with +-10 N only, so the continuous F is mapped by first-order
      sigma-delta modulation: the action is the sign of the accumulated F minus the accumulated
      applied force, so the pushes' running mean follows F.
    ``reset()`` before each episode.
    """

    FORCE = 10.0  # CartPole-v1's force_mag, N
    DT = 0.02  # CartPole-v1's tau, s
    GRAVITY = 9.8

    def __init__(
        self,
        controller: Controller | None = None,
        *,
        position_gain: float = 0.5,
        velocity_gain: float = 1.0,
        max_lean: float = 0.1,
    ):
        self._initial = Controller(output_limit=self.FORCE) if controller is None else controller.copy()
        self.pole = InvertedPendulum(disturbance=Disturbance.none())
        self.position_gain, self.velocity_gain, self.max_lean = position_gain, velocity_gain, max_lean
        self.reset()

    def reset(self) -> None:
        self.controller, self._t, self._excess = self._initial.copy(), 0.0, 0.0

    def angle_reference(self, x: float, x_dot: float) -> float:
        lean = -(self.position_gain * x + self.velocity_gain * x_dot) / self.GRAVITY
        return float(np.clip(lean, -self.max_lean, self.max_lean))

    def __call__(self, obs) -> int:
        x, x_dot, theta, theta_dot = (float(v) for v in obs)
        reference = (self.angle_reference(x, x_dot), 0.0, 0.0, 0.0)
        out = self.controller.step(self._t, (theta, theta_dot), reference, self.pole, self.DT)
        self._t += self.DT
        self._excess += -out.u  # the force wanted, F = -u
        action = 1 if self._excess >= 0.0 else 0
        self._excess -= self.FORCE if action == 1 else -self.FORCE
        return action


if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="dsmc.gym:PendulumTrackingEnv")
