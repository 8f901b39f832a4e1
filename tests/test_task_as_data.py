"""A task is one class: defined here, in the test file, it runs through every face (issue 17, item 1).

``ShakerSineTask`` follows a sinusoidal target while a shaker drives the base, adds a parameter of
its own (the shaker's amplitude), an observation entry (a preview of the target), an info key and
a termination rule (contact force above a cap). No edit of the kernel, the core or the faces
makes it run: the single env, the Gymnasium vector env, the SB3 VecEnv and ``lockstep_rollouts``
take it through ``task=``.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.envs.sb3 import FSMMVecEnv
from fsmm_gym.errors import InvalidParameterError
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import EpisodeSpec
from fsmm_gym.tasks.base import Task
from fsmm_gym.tasks.parameters import ParameterInfo

TARGET_HZ, TARGET_AMPLITUDE_N, SHAKER_HZ, PREVIEW_S = 1.0, 5.0, 6.0, 0.05
BASELINE = "robust_force_fig4_7"


class ShakerSineTask(Task):
    """Follow ``target_force + 5 sin(2π t)`` N while a shaker pushes the base along X at 6 Hz."""

    channels = ("normal_force_target", "base_force")
    schedule_parameters = ("target_force", "shaker_amplitude_n")
    parameter_ranges = {"shaker_amplitude_n": (
        ParameterInfo("shaker_amplitude_n", "N", "amplitude of the base shaker", low_inclusive=True, high=1e3),
        20.0, "uniform", 10.0, 30.0)}
    observation_names = ("target_preview",)
    info_keys = ("shaker_force_n",)
    force_cap_n = 1e9  # no cap unless a test sets one

    def target(self, p, t):
        return p["target_force"] + TARGET_AMPLITUDE_N * np.sin(2 * np.pi * TARGET_HZ * t)

    def schedules(self, times, p):
        shaker = np.zeros(times.start_s.shape + (self.model.task_dim,))
        shaker[..., 0] = p["shaker_amplitude_n"] * np.sin(2 * np.pi * SHAKER_HZ * times.start_s)
        return {"normal_force_target": self.target(p, times.end_s), "base_force": shaker}

    def observation(self, time_s, p):
        return self.target(p, time_s + PREVIEW_S) / 50.0

    def terminated(self, step):
        over = (step.contact_force > self.force_cap_n).any(axis=1)
        return step.diverged | over

    def info(self, step):
        last = np.maximum(step.valid_ticks - 1, 0)
        return {"shaker_force_n": step.schedule["base_force"][np.arange(last.size), last, 0]}


class CappedShakerTask(ShakerSineTask):
    force_cap_n = 20.0  # reached on the way to the 28 N target: ends the episode


def _run_single(task, seed, steps=150, **options):
    env = gym.make("FSMMContact-v0", task=task, controller=BASELINE)
    obs, info = env.reset(seed=seed, options=options or None)
    rows = [(obs, info)]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        rows.append((obs, info, reward, terminated))
        if terminated:
            break
    return env, rows


def test_the_task_s_parameter_is_drawn_pinned_and_reported():
    _, rows = _run_single(ShakerSineTask, seed=3, steps=1)
    amplitude = rows[0][1]["params"]["shaker_amplitude_n"]
    assert 10.0 <= amplitude <= 30.0
    _, pinned = _run_single(ShakerSineTask, seed=3, steps=1, shaker_amplitude_n=12.5)
    assert pinned[0][1]["params"]["shaker_amplitude_n"] == 12.5
    # the shared draws do not move: the task's own parameter is drawn after them
    default_env = gym.make("FSMMContact-v0", controller=BASELINE)
    _, shared = default_env.reset(seed=3)
    for name, value in shared["params"].items():
        assert rows[0][1]["params"][name] == value, name
    with pytest.raises(InvalidParameterError, match="shaker_amplitude_n"):
        _run_single(ShakerSineTask, seed=3, steps=1, shaker_amplitude_n=-1.0)


def test_the_schedules_reach_the_physics_the_observation_and_the_info():
    env, rows = _run_single(ShakerSineTask, seed=5)
    p = rows[0][1]["params"]
    assert env.observation_space.shape == (gym.make("FSMMContact-v0").observation_space.shape[0] + 1,)
    for obs, info, *_ in rows[1:]:
        t = info["time_s"]
        expected = p["target_force"] + TARGET_AMPLITUDE_N * np.sin(2 * np.pi * TARGET_HZ * t)
        assert info["target_force"] == pytest.approx(expected, rel=1e-12)
        preview = (p["target_force"] + TARGET_AMPLITUDE_N * np.sin(2 * np.pi * TARGET_HZ * (t + PREVIEW_S))) / 50.0
        assert obs[-1] == pytest.approx(preview, rel=1e-6)
        start = t - env.unwrapped.control_dt
        assert info["shaker_force_n"] == pytest.approx(p["shaker_amplitude_n"] * np.sin(2 * np.pi * SHAKER_HZ * start),
                                                       abs=1e-9)
    # the shaker moves the base: its acceleration is far above that of the same episode unshaken
    _, quiet = _run_single(ShakerSineTask, seed=5, shaker_amplitude_n=0.0)
    shaken_rms = np.sqrt(np.mean([np.square(r[1]["base_acceleration"]).sum() for r in rows[50:]]))
    quiet_rms = np.sqrt(np.mean([np.square(r[1]["base_acceleration"]).sum() for r in quiet[50:]]))
    assert shaken_rms > 5 * quiet_rms


def test_the_task_s_termination_ends_the_episode_in_every_face():
    _, rows = _run_single(CappedShakerTask, seed=11, steps=300, target_force=28.0)
    *_, (obs, info, reward, terminated) = rows
    assert terminated and not info["diverged"] and len(rows) < 301
    first_end = len(rows) - 1
    vec = gym.make_vec("FSMMContact-v0", num_envs=2, vectorization_mode="vector_entry_point",
                       task=CappedShakerTask, controller=BASELINE)
    vec.reset(seed=[11, 12], options={"target_force": 28.0})
    for step in range(1, 301):
        _, _, terminated, truncated, infos = vec.step(np.zeros((2, 2), np.float32))
        if terminated[0]:
            break
    assert step == first_end and not infos["diverged"][0]
    sb3 = FSMMVecEnv("FSMMContact-v0", num_envs=1, task=CappedShakerTask, controller=BASELINE)
    sb3.seed(11)
    sb3.set_options({"target_force": 28.0})
    sb3.reset()
    for step in range(1, 301):
        _, _, dones, infos = sb3.step(np.zeros((1, 2), np.float32))
        if dones[0]:
            break
    assert step == first_end and dones[0] and not infos[0]["TimeLimit.truncated"]


class _Zero:
    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.zeros((np.asarray(observation).shape[0], 2), np.float32), state


def test_the_vector_faces_and_lockstep_rollouts_give_the_single_env_s_episode_bit_for_bit_on_one_machine():
    _, rows = _run_single(ShakerSineTask, seed=21, steps=120)
    forces = [r[1]["contact_force"] for r in rows[1:]]
    vec = gym.make_vec("FSMMContact-v0", num_envs=3, vectorization_mode="vector_entry_point",
                       task=ShakerSineTask, controller=BASELINE)
    obs, info = vec.reset(seed=[7, 21, 8])
    assert np.array_equal(obs[1], rows[0][0])
    got = []
    for _ in range(120):
        _, _, _, _, infos = vec.step(np.zeros((3, 2), np.float32))
        got.append(infos["contact_force"][1])
    assert np.array_equal(got, forces)
    sb3 = FSMMVecEnv("FSMMContact-v0", num_envs=2, task=ShakerSineTask, controller=BASELINE)
    sb3.seed(21)  # sub-env i takes seed 21 + i
    first = sb3.reset()
    assert np.array_equal(first[0], rows[0][0])
    got = [sb3.step(np.zeros((2, 2), np.float32))[3][0]["contact_force"] for _ in range(120)]
    assert np.array_equal(got, forces)
    episodes = [EpisodeSpec("t", "p", 0, 21), EpisodeSpec("t", "p", 1, 9)]
    (params, trace), _ = lockstep_rollouts("FSMMContact-v0", {"task": ShakerSineTask, "controller": BASELINE},
                                           episodes, _Zero())
    assert params["shaker_amplitude_n"] == rows[0][1]["params"]["shaker_amplitude_n"]
    assert np.array_equal(trace.contact_force[9:1200:10], forces)  # the force at each agent step's end


def test_the_task_passes_the_gymnasium_and_sb3_env_checkers():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make("FSMMContact-v0", task=ShakerSineTask, controller=BASELINE)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)


class _MissingChannel(ShakerSineTask):
    def schedules(self, times, p):
        return {"normal_force_target": self.target(p, times.end_s)}


class _UnknownChannel(ShakerSineTask):
    channels = ("normal_force_target", "wall_colour")


class _NaNTarget(ShakerSineTask):
    def schedules(self, times, p):
        out = dict(super().schedules(times, p))
        out["normal_force_target"] = out["normal_force_target"] * np.nan
        return out


@pytest.mark.parametrize("task, match", [(_MissingChannel, "'base_force' is missing"),
                                         (_UnknownChannel, "wall_colour"),
                                         (_NaNTarget, "must be finite")])
def test_a_task_that_breaks_its_declaration_gets_a_named_error(task, match):
    with pytest.raises(InvalidParameterError, match=match):
        env = gym.make("FSMMContact-v0", task=task, controller=BASELINE)
        env.reset(seed=0)
        env.step(np.zeros(2, np.float32))
