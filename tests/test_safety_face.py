"""The Safety-Gymnasium face (fsmm_gym.envs.safety): the 6-tuple step, cost in seconds of violation."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.envs.safety import COST_KEY, SafetyGymnasiumEnv, step_cost_s
from fsmm_gym.evaluation.metrics import episode_metrics
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import EpisodeSpec

ENV_ID = "FSMMContact-v0"


class ConstantPolicy:
    """SB3-style batched ``predict`` returning one fixed action for every row."""

    def __init__(self, action: np.ndarray) -> None:
        self.action = action

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.tile(self.action, (len(obs), 1)), state


def _safe_episode(action: np.ndarray, seed: int) -> tuple[list[float], list[dict]]:
    env = SafetyGymnasiumEnv(gym.make(ENV_ID))
    env.reset(seed=seed)
    costs, infos = [], []
    done = False
    while not done:
        _, _, cost, terminated, truncated, info = env.step(action)
        costs.append(cost)
        infos.append(info)
        done = terminated or truncated
    env.close()
    return costs, infos


@pytest.mark.parametrize("level", [-1.0, 0.95])  # pulls away (contact lost) / pushes past the 80 N force limit
def test_episode_cost_sum_is_the_leaderboards_constraint_violation_s(level):
    dim = gym.make(ENV_ID).action_space.shape[0]
    action = np.full(dim, level, dtype=np.float32)
    costs, infos = _safe_episode(action, seed=7)
    (_, trace), = lockstep_rollouts(ENV_ID, {}, [EpisodeSpec("t", "p", 0, 7)], ConstantPolicy(action))
    leaderboard = episode_metrics(trace).constraint_violation_s
    assert not trace.diverged and len(costs) == 300
    assert sum(costs) > 0.05  # a real violation, not 0 == 0
    assert abs(sum(costs) - leaderboard) <= 1e-12


def test_step_returns_the_cost_in_seconds_beside_the_unchanged_step():
    plain, safe = gym.make(ENV_ID), SafetyGymnasiumEnv(gym.make(ENV_ID))
    obs_p, _ = plain.reset(seed=3)
    obs_s, _ = safe.reset(seed=3)
    assert np.array_equal(obs_p, obs_s)
    rng = np.random.default_rng(0)
    for _ in range(40):
        action = rng.uniform(-1, 1, plain.action_space.shape).astype(np.float32)
        obs_p, reward_p, term_p, trunc_p, info_p = plain.step(action)
        out = safe.step(action)
        assert len(out) == 6
        obs_s, reward_s, cost, term_s, trunc_s, info_s = out
        assert np.array_equal(obs_p, obs_s) and reward_p == reward_s and (term_p, trunc_p) == (term_s, trunc_s)
        assert info_s["cost"] == info_p["cost"]  # the env's own per-step fraction is passed on
        assert cost == info_s[COST_KEY] == info_p["cost"] * safe.unwrapped.dt


def test_a_diverged_step_costs_the_rest_of_the_episode():
    assert step_cost_s(1.0, 0.01, diverged=True, steps_left=99) == pytest.approx(1.0)  # 100 steps of 10 ms
    assert step_cost_s(0.3, 0.01, diverged=False, steps_left=99) == pytest.approx(0.003)


def test_training_penalties_pass_the_action_to_the_faces_one_check():
    pytest.importorskip("stable_baselines3")
    from fsmm_gym.agents.shaping import shape_env
    from fsmm_gym.envs.sb3 import FSMMVecEnv
    from fsmm_gym.errors import InvalidActionError

    venv, _ = shape_env(FSMMVecEnv(ENV_ID, 2), {"cost_budget": 1.0, "lambda_lr": 0.1}, action_rate_weight=0.1)
    venv.reset()
    with pytest.raises(InvalidActionError, match=r"shape \(2,\), expected \(2, 2\)"):
        venv.step(np.zeros(2))  # one action for a batch of 2: refused by the face, not reshaped
    venv.close()
