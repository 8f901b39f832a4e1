"""The compiled loops pause MuJoCo's profiling timers and leave them as they found them.

The Python bindings install a timer callback (``mjcb_time``) that reads the clock about thirty
times a ``mj_step``; the batched core steps with it unset (``fsmm_gym.sim.native``). The timers
feed ``mjData.timer`` only, never the physics: an env's trajectory is the same bits either way,
and a user's own ``mujoco.mj_step`` keeps counting time after an env has stepped.
"""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import fsmm_gym  # noqa: F401 (registers the envs)
from fsmm_gym.sim import native
from fsmm_gym.sim.native import MujocoTimersPaused


def _trajectory(steps: int = 40, after_reset=lambda: None) -> np.ndarray:
    env = gym.make("FSMMContact-v0", controller="robust_force_fig4_7")
    obs, _ = env.reset(seed=3)
    after_reset()
    rows = [obs]
    rng = np.random.default_rng(0)
    for _ in range(steps):
        obs, *_ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        rows.append(obs)
    return np.array(rows)


def test_the_callback_is_unset_inside_and_restored_after_also_on_an_exception():
    before = native._MJCB_TIME.value
    assert before is not None  # the bindings install one (else this test proves nothing)
    with MujocoTimersPaused():
        assert native._MJCB_TIME.value is None
        with MujocoTimersPaused():  # nested: the outer one still restores the bindings' callback
            assert native._MJCB_TIME.value is None
        assert native._MJCB_TIME.value is None
    assert native._MJCB_TIME.value == before
    with pytest.raises(ZeroDivisionError):
        with MujocoTimersPaused():
            1 / 0  # noqa: B018
    assert native._MJCB_TIME.value == before


def test_an_env_step_leaves_a_users_mj_step_timed():
    _trajectory(3)
    model = mujoco.MjModel.from_xml_string("<mujoco><worldbody><body><joint/><geom size='0.1'/></body></worldbody></mujoco>")
    data = mujoco.MjData(model)
    for _ in range(200):
        mujoco.mj_step(model, data)
    step_timer = data.timer[mujoco.mjtTimer.mjTIMER_STEP]
    assert step_timer.number == 200 and step_timer.duration > 0.0


def test_the_timers_do_not_touch_the_physics():
    paused = _trajectory()
    saved = native._MJCB_TIME.value
    calls = []

    def counting_clock() -> float:  # a timer callback of our own, seen by every mj_step not paused
        calls.append(1)
        return 0.0

    try:
        again = _trajectory(after_reset=lambda: mujoco.set_mjcb_time(counting_clock))
    finally:
        mujoco.set_mjcb_time(None)
        native._MJCB_TIME.value = saved
    np.testing.assert_array_equal(paused, again)
    assert not calls  # the env's steps never called the clock (its reset, mj_forward, may)
