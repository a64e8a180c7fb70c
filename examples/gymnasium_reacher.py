"""dsmc driving a Gymnasium MuJoCo environment: the two-joint arm of Reacher-v5 tracks joint-angle
sines through ``env.step``, with the nominal model taken from the environment's own MuJoCo model.

    pip install "dsmc[mujoco]" "gymnasium[mujoco]"
    python examples/gymnasium_reacher.py --seconds 10

The environment samples at ``env.unwrapped.dt`` (20 ms: two 10 ms RK4 steps per action) and its
actions are the motors' controls in [-1, 1] (gear 200), which is what dsmc's u is here: the
``dsmc.mujoco.Model`` of joints ``joint0``, ``joint1`` and the two motors has B = M^-1 times the
gear, so the output limit 1 is the action space's bound. The target's joints are not channels.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import dsmc
import dsmc.mujoco as dm


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="simulated time, s")
    args = parser.parse_args()

    env = gym.make("Reacher-v5", max_episode_steps=None)
    env.reset(seed=0)
    sim = env.unwrapped  # gymnasium's MujocoEnv: .model, .data, .dt
    model = dm.Model(sim.model, joints=["joint0", "joint1"], actuators=[0, 1])
    reference = [dsmc.Sine(0.6), dsmc.Sine(0.5, omega=1.5, offset=0.8)]
    # Every pole at -5 rad/s, well inside the 50 Hz sampling; the recommended adaptation.
    gains = dsmc.Gains.design(error_pole=-5.0, sigma_poles=(-5.0, -5.0), reaching_rate=5.0)
    controller = dsmc.Controller(gains, channels=2, output_limit=1.0)

    errors = []
    for k in range(int(round(args.seconds / sim.dt)) + 1):
        t = k * sim.dt
        x = np.array([sim.data.qpos[:2], sim.data.qvel[:2]])
        r = dm.reference_values(reference, t, 2)
        errors.append((t, *(x[0] - r[:, 0])))
        out = controller.step(t, x, r, model, sim.dt)
        env.step(out.u.astype(np.float32))
    env.close()

    errors = np.array(errors)
    late = np.max(np.abs(errors[errors[:, 0] >= 2.0, 1:]), axis=0)
    print("max |e| after 2 s: " + ", ".join(f"{v:.3g}" for v in late) + " rad (joint0, joint1)")


if __name__ == "__main__":
    main()
