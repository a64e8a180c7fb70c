"""dsmc.gym: the paper's study as a Gymnasium environment (check_env, seeding, the paper's
controller as its policy reproducing dsmc.simulate), and dsmc driving CartPole-v1 for the full
500 steps on seeds 0-9."""

from __future__ import annotations

import subprocess
import sys

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import dsmc
import dsmc.gym


def test_the_environment_is_registered_and_passes_check_env():
    env = gymnasium.make(dsmc.gym.ENV_ID)
    check_env(env.unwrapped, skip_render_check=True)
    check_env(dsmc.gym.PendulumTrackingEnv(x0_spread=0.2), skip_render_check=True)


def test_reset_seeds_the_initial_state():
    env = dsmc.gym.PendulumTrackingEnv(x0_spread=0.2)
    first, again, other = (env.reset(seed=s)[0] for s in (3, 3, 4))
    assert np.array_equal(first, again) and not np.array_equal(first, other)
    assert np.all(np.abs(first[:2] - [0.5, -1.0]) <= 0.2)
    # The paper's x(0) by default, whatever the seed.
    assert np.array_equal(dsmc.gym.PendulumTrackingEnv().reset(seed=5)[0][:2], [0.5, -1.0])


def test_the_paper_policy_reproduces_sampled_simulate():
    """An episode of the paper's controller as a policy is the paper's loop: dsmc.simulate in
    sampled mode at 1 ms with the measured acceleration, sample for sample; the reward is the
    quadratic cost of its samples."""
    env = dsmc.gym.PendulumTrackingEnv()
    policy = dsmc.gym.PaperPolicy(env)
    obs, info = env.reset(seed=0)
    xs, us, rewards = [obs[:2]], [], []
    while True:
        action = policy(obs, info)
        obs, reward, terminated, truncated, info = env.step(action)
        xs.append(obs[:2]), us.append(action[0] * env.max_force), rewards.append(reward)
        if terminated or truncated:
            break
    assert not terminated and len(us) == 10_000
    sim = dsmc.simulate(
        dsmc.Controller.paper(), dsmc.InvertedPendulum(), dsmc.Sine.paper(), (0.5, -1.0),
        horizon=10.0, dt=1e-3, mode="sampled", acceleration="measured",
    )  # fmt: skip
    assert np.abs(np.array(xs) - sim.x).max() < 1e-12
    assert np.abs(np.array(us) - sim.u[:-1]).max() < 1e-12 * np.abs(sim.u).max()
    cost = (sim.e[1:] ** 2 + 1e-4 * sim.u[:-1] ** 2) * 1e-3
    assert np.allclose(rewards, -cost, rtol=1e-9, atol=0)
    # The paper's figure: it tracks to about 4e-3 rad once the transient is over.
    wrapped = gymnasium.make(dsmc.gym.ENV_ID)
    result = dsmc.gym.run_episode(wrapped, dsmc.gym.PaperPolicy(wrapped), seed=0)
    assert result.steps == 10_000 and result.max_error_after_2s < 5e-3
    assert result.episode_return == pytest.approx(sum(rewards), rel=1e-12)


def test_a_fallen_pendulum_terminates_the_episode():
    env = dsmc.gym.PendulumTrackingEnv()
    env.reset(seed=0)
    for k in range(10_000):
        *_, terminated, truncated, _ = env.step(np.array([1.0]))  # full force, one way
        if terminated or truncated:
            break
    assert terminated and not truncated and k < 2_000


def test_bad_settings_raise_dsmc_error():
    with pytest.raises(dsmc.DsmcError, match="dt"):
        dsmc.gym.PendulumTrackingEnv(dt=0.0)
    with pytest.raises(dsmc.DsmcError, match="effort_weight"):
        dsmc.gym.PendulumTrackingEnv(effort_weight=-1.0)
    with pytest.raises(dsmc.DsmcError, match="acceleration"):
        dsmc.gym.PaperPolicy(dsmc.gym.PendulumTrackingEnv(), acceleration="psychic")
    with pytest.raises(dsmc.DsmcError, match="PendulumTrackingEnv"):
        dsmc.gym.PaperPolicy(gymnasium.make("CartPole-v1"))


def test_a_non_finite_action_raises_and_changes_nothing():
    env = dsmc.gym.PendulumTrackingEnv()
    env.reset(seed=0)
    env.step(np.array([0.25]))
    before = env.step(np.array([0.25]))
    for bad in (np.nan, np.inf, -np.inf):
        with pytest.raises(dsmc.DsmcError, match="action"):
            env.step(np.array([bad]))
        after = env._observe()
        assert np.array_equal(after[0], before[0]) and after[1] == before[4]


def cartpole_episode(seed: int, policy: dsmc.gym.CartPolePolicy) -> tuple[int, float, float]:
    """Steps survived, max |x| (m) and max |theta| (rad) of one CartPole-v1 episode."""
    env = gymnasium.make("CartPole-v1")
    obs, _ = env.reset(seed=seed)
    policy.reset()
    steps, max_x, max_theta = 0, 0.0, 0.0
    while True:
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        steps, max_x, max_theta = steps + 1, max(max_x, abs(obs[0])), max(max_theta, abs(obs[2]))
        if terminated or truncated:
            return steps, max_x, max_theta


@pytest.mark.parametrize("seed", range(10))
def test_dsmc_keeps_cartpole_up_and_on_the_track_for_500_steps(seed):
    """Measured: max |x| from 0.02 m (seed 8) to 0.37 m (seed 0) of the 2.4 m track, max |theta|
    below 0.06 rad of the 0.21 rad allowed."""
    steps, max_x, max_theta = cartpole_episode(seed, dsmc.gym.CartPolePolicy())
    assert steps == 500, (steps, max_x, max_theta)
    assert max_x < 1.0 and max_theta < 0.1


def test_without_the_outer_loop_the_cart_runs_off_the_track():
    """The angle alone is not enough (the issue's 318 steps): with no cart feedback, seed 0 leaves
    the track before 500 steps, which the outer loop prevents."""
    steps, max_x, _ = cartpole_episode(0, dsmc.gym.CartPolePolicy(position_gain=0.0, velocity_gain=0.0))
    assert steps < 500 and max_x > 2.4


def test_import_dsmc_does_not_import_gymnasium():
    code = "import sys, dsmc; assert 'gymnasium' not in sys.modules, 'dsmc imported gymnasium'"
    subprocess.run([sys.executable, "-c", code], check=True)
