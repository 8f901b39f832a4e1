"""FSMMForceTracking-v0 (issue 18, task 1): its profiles against their formulas, and every face runs it."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.envs.sb3 import FSMMVecEnv
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import EpisodeSpec

ID = "FSMMForceTracking-v0"
STEP_S = 1.0  # the preload lasts until force_step_time_s
PROFILE_S = 5.0


def _targets(options, steps=600, **kwargs):
    env = gym.make(ID, sensor_noise=False, **kwargs)
    obs, info = env.reset(seed=0, options=options)
    p = info["params"]
    rows = []
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        rows.append((info["time_s"], info["target_force"], float(obs[-1])))
        if terminated or truncated:
            break
    return p, np.array(rows), truncated


def test_the_id_is_registered_with_6_s_episodes_and_a_preview_entry():
    assert gym.spec(ID).max_episode_steps == 600
    env = gym.make(ID)
    assert env.observation_space.shape == (gym.make("FSMMContact-v0").observation_space.shape[0] + 1,)
    _, rows, truncated = _targets({"profile_kind": 1.0})
    assert len(rows) == 600 and truncated


@pytest.mark.parametrize("kind", [0, 1, 2, 3])
def test_each_profile_follows_its_formula(kind):
    p, rows, _ = _targets({"profile_kind": float(kind) + 0.5}, steps=600)
    t, target = rows[:, 0], rows[:, 1]
    before = t < STEP_S
    assert np.allclose(target[before], p["preload_force"])
    tau = t[~before] - STEP_S
    if kind == 0:  # a triangle wave between 10 and 40 N at the drawn rate
        rate = p["ramp_rate_n_s"]
        expected = [10 + (x if x < 30 else 60 - x) for x in np.mod(rate * tau, 60.0)]
    elif kind == 1:
        expected = 20 + p["sine_amplitude_n"] * np.sin(2 * math.pi * p["sine_frequency_hz"] * tau)
    elif kind == 2:  # instantaneous frequency 0.2 Hz at the start, 8 Hz at the end
        k = (8.0 - 0.2) / PROFILE_S
        expected = 20 + 10 * np.sin(2 * math.pi * (0.2 * tau + 0.5 * k * tau**2))
    else:
        quarter = np.minimum((tau // (PROFILE_S / 4)).astype(int), 3)
        expected = np.array([p[f"step_level_{i + 1}_n"] for i in quarter])
    assert target[~before] == pytest.approx(np.asarray(expected), abs=1e-9)
    # the preview entry is the target 50 ms ahead (/ 50 N): at 100 Hz, five agent steps later
    assert rows[:-5, 2] == pytest.approx(rows[5:, 1] / 50.0, abs=1e-6)


def test_the_drawn_profile_kinds_cover_all_four():
    env = gym.make(ID)
    kinds = {int(env.reset(seed=s)[1]["params"]["profile_kind"]) for s in range(40)}
    assert kinds == {0, 1, 2, 3}


def test_every_face_runs_the_task_by_default():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(ID, controller="robust_force_fig4_7")
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)
    env.reset(seed=4)
    single = [env.step(np.zeros(2, np.float32))[4]["target_force"] for _ in range(50)]
    vec = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", controller="robust_force_fig4_7")
    vec.reset(seed=[4, 5])
    assert vec.unwrapped.max_episode_steps == 600
    assert [vec.step(np.zeros((2, 2), np.float32))[4]["target_force"][0] for _ in range(50)] == single
    sb3 = FSMMVecEnv(ID, num_envs=1, controller="robust_force_fig4_7")
    sb3.seed(4)
    sb3.reset()
    assert sb3.max_episode_steps == 600
    assert [sb3.step(np.zeros((1, 2), np.float32))[3][0]["target_force"] for _ in range(50)] == single

    class Zero:
        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            return np.zeros((len(observation), 2), np.float32), state

    (_, trace), = lockstep_rollouts(ID, {"controller": "robust_force_fig4_7"}, [EpisodeSpec("t", "p", 0, 4)], Zero())
    assert trace.n_samples == 6000 and np.array_equal(trace.target_force[9:500:10], single)
