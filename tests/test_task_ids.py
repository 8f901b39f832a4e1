"""The ids of issue 18's tasks 4-6 (layered wall, surface following, degraded sensing): both env
checkers pass, the single env, the Gymnasium vector env and the SB3 VecEnv give the same numbers,
and each task's own parameters are drawn inside their ranges (tasks 1-3 have these checks in their
own test files)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import fsmm_gym  # noqa: F401
from fsmm_gym.envs.sb3 import FSMMVecEnv

BASELINE = "robust_force_fig4_7"
IDS = {"FSMMLayeredWall-v0": 400, "FSMMSurfaceFollow-v0": 600, "FSMMDegradedSensing-v0": 300}


@pytest.mark.parametrize("env_id", IDS)
def test_the_checkers_pass_and_every_face_gives_the_same_episode(env_id):
    assert env_id in fsmm_gym.TASK_ENV_IDS and gym.spec(env_id).max_episode_steps == IDS[env_id]
    env = gym.make(env_id, controller=BASELINE)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)
    task = env.unwrapped.core.task
    for seed in range(10):
        params = env.reset(seed=seed)[1]["params"]
        for name, (_, _, _, low, high) in task.parameter_ranges.items():
            assert low <= params[name] <= high, name
    env.reset(seed=4)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (60, 2)).astype(np.float32)
    single = [env.step(a)[4]["contact_force"] for a in actions]
    vec = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", controller=BASELINE)
    vec.reset(seed=[4, 5])
    assert [vec.step(np.stack([a, a]))[4]["contact_force"][0] for a in actions] == single
    sb3 = FSMMVecEnv(env_id, num_envs=1, controller=BASELINE)
    sb3.seed(4)
    sb3.reset()
    assert [sb3.step(a[None])[3][0]["contact_force"] for a in actions] == single
