"""FSMMBaseShaker-v0 (issue 18, task 3): the shaker's force against its formula, the base's answer at its
frequency, and every face runs the task."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.envs.sb3 import FSMMVecEnv
from fsmm_gym.sim.wall import W_BASE_FX
from fsmm_gym.tasks.base_shaker import SHAKER_START_S

ID = "FSMMBaseShaker-v0"


def _run(options, steps=600, controller="robust_force_fig4_7"):
    env = gym.make(ID, controller=controller, sensor_noise=False, record_trace=True)
    _, info = env.reset(seed=2, options=options)
    p, rows = info["params"], []
    for _ in range(steps):
        _, _, terminated, truncated, step = env.step(np.zeros(2, np.float32))
        rows.append((step["time_s"], float(env.unwrapped.core.walls[0, W_BASE_FX]), step))
        if terminated or truncated:
            break
    return p, rows, truncated


def _expected_force(p, start_s):
    f_b = p["base_natural_frequency_hz"]
    tau = max(start_s - SHAKER_START_S, 0.0)
    if start_s < SHAKER_START_S:
        return 0.0
    switch = p["shaker_switch_s"] - SHAKER_START_S
    if math.floor(p["shaker_kind"]) == 0:
        f1, f2 = p["shaker_ratio_1"] * f_b, p["shaker_ratio_2"] * f_b
        phase = 2 * math.pi * (f1 * tau if tau < switch else f1 * switch + f2 * (tau - switch))
    else:
        rate = f_b / (6.0 - SHAKER_START_S)
        phase = 2 * math.pi * (0.5 * f_b * tau + 0.5 * rate * tau**2)
    return p["shaker_amplitude_n"] * math.sin(phase)


@pytest.mark.parametrize("kind", [0.5, 1.5])
def test_the_shaker_force_on_the_base_follows_its_formula(kind):
    p, rows, truncated = _run({"shaker_kind": kind})
    assert truncated and len(rows) == 600
    for t, force, _ in rows:  # the force held over the step's last tick, which started 1 ms before its end
        assert force == pytest.approx(_expected_force(p, t - 1e-3), abs=1e-9)


def test_the_base_answers_at_the_shaker_frequency_and_the_contact_suffers():
    shaken = {"shaker_kind": 0.5, "shaker_ratio_1": 1.2, "shaker_switch_s": 4.5, "wall_stiffness": 1e5}
    p, rows, _ = _run({**shaken, "shaker_amplitude_n": 15.0})
    accel = np.array([a[0] for _, _, s in rows for a in s["trace"]["base_acceleration"]])
    t = np.arange(1, accel.size + 1) * 1e-3
    window = (t > 2.5) & (t < 4.4)
    spectrum = np.abs(np.fft.rfft(accel[window] * np.hanning(window.sum())))
    freqs = np.fft.rfftfreq(window.sum(), 1e-3)
    assert freqs[np.argmax(spectrum[1:]) + 1] == pytest.approx(1.2 * p["base_natural_frequency_hz"], rel=0.06)
    _, quiet, _ = _run({**shaken, "shaker_amplitude_n": 0.0})
    err = lambda rs: np.sqrt(np.mean([(s["contact_force"] - s["target_force"]) ** 2 for t, _, s in rs if t > 2.0]))
    assert err(rows) > 3 * err(quiet)  # room for rejection: the report's law does not reject it


def test_every_face_runs_the_task_by_default():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(ID, controller="robust_force_fig4_7")
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)
    assert gym.spec(ID).max_episode_steps == 600
    env.reset(seed=3)
    single = [env.step(np.zeros(2, np.float32))[4]["base_acceleration"] for _ in range(200)]
    vec = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", controller="robust_force_fig4_7")
    vec.reset(seed=[3, 4])
    got = [tuple(vec.step(np.zeros((2, 2), np.float32))[4]["base_acceleration"][0]) for _ in range(200)]
    assert got == single
    sb3 = FSMMVecEnv(ID, num_envs=1, controller="robust_force_fig4_7")
    sb3.seed(3)
    sb3.reset()
    assert [sb3.step(np.zeros((1, 2), np.float32))[3][0]["base_acceleration"] for _ in range(200)] == single
