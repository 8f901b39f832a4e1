"""Threads sharing a step's slots (``num_threads`` of the vector faces, ``BatchedCore.num_threads``):
the same numbers, bit for bit, as one thread on the same machine (a slot's step runs whole on one
thread); bad thread counts refused by name. The comparisons are exact because both runs are on
one machine; they cover every env id, both action modes, finished slots of a masked step
(autoreset), a diverging slot and a count changed between steps."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym
from fsmm_gym.baselines import load_baseline
from fsmm_gym.batch.core import available_threads
from fsmm_gym.envs.sb3 import FSMMVecEnv
from fsmm_gym.errors import InvalidParameterError, UnknownParameterError

THREADS = min(2, available_threads())
needs_two = pytest.mark.skipif(THREADS < 2, reason="numba has one thread here (NUMBA_NUM_THREADS=1)")


def _controller(env_id: str) -> str:
    return "robust_force_1d" if env_id == "FSMMContact1D-v0" else "robust_force_fig4_7"


def _vector_run(env_id: str, num_threads: int, steps: int = 45, **kwargs):
    """A native vector env of 5 sub-envs with 20-step episodes (so finished slots sit out a masked
    step at each autoreset), random actions in and beyond [-1, 1]."""
    venv = gym.make_vec(env_id, num_envs=5, vectorization_mode="vector_entry_point", max_episode_steps=20,
                        controller=load_baseline(_controller(env_id)), num_threads=num_threads, **kwargs)
    assert venv.unwrapped.core.num_threads == num_threads
    out = [venv.reset(seed=11)[0]]
    rng = np.random.default_rng(5)
    for _ in range(steps):
        obs, reward, terminated, truncated, info = venv.step(rng.uniform(-1.5, 1.5, venv.action_space.shape))
        out += [obs, reward, terminated, truncated, info["contact_force"], info["cost"]]
    venv.close()
    return out


@needs_two
@pytest.mark.parametrize("env_id", (*fsmm_gym.ENV_IDS, *fsmm_gym.TASK_ENV_IDS))
def test_threads_give_the_numbers_of_one_thread_for_every_env_id(env_id):
    one, two = _vector_run(env_id, 1), _vector_run(env_id, THREADS)
    assert all(np.array_equal(a, b) for a, b in zip(one, two, strict=True))


def _sb3_run(num_threads: int, change_at: int | None = None, **kwargs):
    venv = FSMMVecEnv("FSMMContact-v0", 6, controller=load_baseline("robust_force_fig4_7"), num_threads=num_threads,
                      **kwargs)
    venv.seed(2)
    out = [venv.reset()]
    rng = np.random.default_rng(8)
    for t in range(40):
        if t == change_at:
            venv.core.num_threads = 1
        obs, reward, done, infos = venv.step(rng.uniform(-1, 1, (6, venv.action_space.shape[0])).astype(np.float32))
        out += [obs, reward, done, [sorted(i.items(), key=lambda kv: kv[0]).__repr__() for i in infos]]
    return out


@needs_two
@pytest.mark.parametrize("kwargs", [{"action_mode": "variable_impedance"},
                                    {"residual_energy_tank_j": 0.5, "force_error_integral_observation": True}])
def test_the_sb3_vec_env_gives_the_same_infos_with_threads(kwargs):
    one, two = _sb3_run(1, **kwargs), _sb3_run(THREADS, **kwargs)
    assert all(np.array_equal(a, b) for a, b in zip(one, two, strict=True))


@needs_two
def test_a_thread_count_changed_between_steps_keeps_the_numbers():
    assert all(np.array_equal(a, b) for a, b in zip(_sb3_run(1), _sb3_run(THREADS, change_at=17), strict=True))


@needs_two
def test_a_diverging_slot_among_threads_ends_alone():
    """A 1 g base driven by the largest action diverges (FSMMContact1D-v0); the other slots go on
    exactly as with one thread."""
    def run(num_threads):
        venv = gym.make_vec("FSMMContact1D-v0", num_envs=4, vectorization_mode="vector_entry_point",
                            controller=load_baseline("force_1d"), num_threads=num_threads)
        obs, _ = venv.reset(seed=0, options={"base_mass": 1e-3})
        venv.reset(options={"reset_mask": np.array([False, True, False, False])})  # slot 1 keeps a normal base
        out = []
        for _ in range(60):
            obs, reward, terminated, _, info = venv.step(np.ones((4, 1)))
            out += [obs, reward, terminated, info["diverged"]]
        return out

    one, two = run(1), run(THREADS)
    assert any(t.any() for t in one[2::4]), "no slot diverged: the case tests nothing"
    assert all(np.array_equal(a, b) for a, b in zip(one, two, strict=True))


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2", None, available_threads() + 1])
def test_a_bad_thread_count_is_refused_by_name(bad):
    with pytest.raises(InvalidParameterError, match="num_threads"):
        FSMMVecEnv("FSMMContact-v0", 2, num_threads=bad)
    with pytest.raises(InvalidParameterError, match="num_threads"):
        gym.make_vec("FSMMContact-v0", num_envs=2, vectorization_mode="vector_entry_point", num_threads=bad)
    venv = FSMMVecEnv("FSMMContact-v0", 2)
    with pytest.raises(InvalidParameterError, match="num_threads"):
        venv.core.num_threads = bad
    assert venv.core.num_threads == 1  # the refused value left the core as it was


def test_the_single_env_has_no_thread_count():
    """One slot has nothing to share: the kwarg is not the single env's (nor in its spec)."""
    with pytest.raises(UnknownParameterError, match="num_threads"):
        gym.make("FSMMContact-v0", num_threads=2)
    venv = FSMMVecEnv("FSMMContact-v0", 2, num_threads=THREADS)
    assert "num_threads" not in venv.get_attr("spec")[0].kwargs
