"""scripts/history_probe.py: the leaderboard-side frame stack is the one SB3's VecFrameStack trains on."""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))

from history_probe import StackedPolicy  # noqa: E402

from fsmm_gym.errors import InvalidParameterError  # noqa: E402


class Counter(gym.Env):
    """Observations (episode, step, 1); episodes of 3 steps."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (3,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self):
        self.episode, self.t = -1, 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.episode, self.t = self.episode + 1, 0
        return np.array([self.episode, 0, 1], np.float32), {}

    def step(self, action):
        self.t += 1
        return np.array([self.episode, self.t, 1], np.float32), 0.0, self.t == 3, False, {}


class Echo:
    """A model whose action is its input, to see the stack."""

    def predict(self, obs, deterministic=True):
        return obs.copy(), None


def test_the_stack_matches_vec_frame_stack_across_episode_ends():
    from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack

    n_stack = 4
    venv = VecFrameStack(DummyVecEnv([Counter]), n_stack)
    policy = StackedPolicy(Echo(), n_stack)
    env = Counter()
    stacked = venv.reset()
    obs, _ = env.reset()
    state, start = None, np.array([True])
    for _ in range(8):
        seen, state = policy.predict(obs[None], state=state, episode_start=start)
        np.testing.assert_array_equal(seen, stacked)
        stacked, _, dones, _ = venv.step(np.zeros((1, 1), np.float32))
        obs, _, terminated, _, _ = env.step(np.zeros(1, np.float32))
        start = np.array([terminated])
        if terminated:
            obs, _ = env.reset()  # VecFrameStack's stack after a done holds the next episode's first observation


def test_a_bad_stack_length_is_refused_by_name():
    with pytest.raises(InvalidParameterError, match="n_stack"):
        StackedPolicy(Echo(), 0)
