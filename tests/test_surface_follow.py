"""FSMMSurfaceFollow-v0 (issue 18, task 5) against independent calculations, tick by tick.

* the tilted, wavy wall: on an undamped wall ``F = k_p (x_tip - x_s(y_tip))`` with
  ``x_s(y) = x_w + tan θ (y - y0) + A sin(2π (y - y0) / λ)`` and ``k_p`` the stiffness of the patch
  under the tip (the patch index computed here from the tip's Y);
* steady sliding: ``F_t = -μ_p F_n sgn(v_t)`` with ``μ_p`` the friction of that patch;
* the set-point slides as the triangle the task's docstring states, and ``info["tangential_error_m"]``
  is the tip's Y minus the commanded one.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.sim.wall import N_PATCHES, W_PATCH_Y0, W_X
from fsmm_gym.tasks.surface_follow import CONTACT_Y_M, SLIDE_START_S, SPAN_M

K, MU, TILT_DEG, WAVE_M, WAVE_LENGTH_M, SPEED = 5e4, 0.4, 1.5, 3e-4, 0.03, 0.05
FRICTION = [0.8, 1.2, 0.9, 1.1, 1.0, 0.7, 1.3, 1.0]
STIFFNESS = [1.0, 2.0, 0.5, 1.5, 0.8, 1.2, 0.6, 1.9]


def _episode():
    env = gym.make("FSMMSurfaceFollow-v0", controller="robust_force_fig4_7", sensor_noise=False, record_trace=True)
    options = {"wall_stiffness": K, "wall_damping": 0.0, "friction_coefficient": MU, "wall_tilt_deg": TILT_DEG,
               "wave_amplitude_m": WAVE_M, "wave_length_m": WAVE_LENGTH_M, "slide_speed_m_s": SPEED,
               "hold_force_n": 20.0,
               **{f"patch_friction_scale_{i + 1}": v for i, v in enumerate(FRICTION)},
               **{f"patch_stiffness_scale_{i + 1}": v for i, v in enumerate(STIFFNESS)}}
    env.reset(seed=5, options=options)
    core = env.unwrapped.core
    ticks = {"tip": [], "fn": [], "ft": [], "t": []}
    infos = []
    for _ in range(env.spec.max_episode_steps):
        _, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        n = len(info["trace"]["contact_force"])
        ticks["tip"].append(core.trace_tip[0, :n].copy())
        ticks["fn"].append(core.trace_force[0, :n].copy())
        ticks["ft"].append(core.trace_tangential[0, :n].copy())
        infos.append(info)
        assert not terminated
        if truncated:
            break
    wall = core.walls[0]
    return ({k: np.concatenate(v) for k, v in ticks.items() if v and k != "t"}, infos, float(wall[W_X]),
            float(wall[W_PATCH_Y0]), env.unwrapped.control_dt)


@pytest.fixture(scope="module")
def episode():
    return _episode()


def _patch(y, y0):
    return np.clip(np.floor((y - y0) / (SPAN_M / N_PATCHES)), 0, N_PATCHES - 1).astype(int)


def test_the_tilted_wavy_patchy_wall_obeys_its_formula(episode):
    ticks, _, x_w, y0, _ = episode
    x, y = ticks["tip"][:, 0], ticks["tip"][:, 1]
    u = y - y0
    surface = x_w + math.tan(math.radians(TILT_DEG)) * u + WAVE_M * np.sin(2 * math.pi * u / WAVE_LENGTH_M)
    d = x - surface
    k = K * np.asarray(STIFFNESS)[_patch(y, y0)]
    touching = d > 0
    assert touching.mean() > 0.9
    assert ticks["fn"][touching] == pytest.approx(k[touching] * d[touching], rel=1e-9)
    assert np.all(ticks["fn"][~touching] == 0.0)
    assert np.unique(_patch(y, y0)).size >= 6  # the slide crosses most patches


def test_steady_sliding_gives_each_patch_its_mu_times_the_normal_force(episode):
    ticks, _, _, y0, dt = episode
    y = ticks["tip"][:, 1]
    v = np.gradient(y, dt)
    sliding = np.abs(v) > 0.01  # 10x the 1 mm/s breakaway speed
    assert sliding.mean() > 0.5
    mu = MU * np.asarray(FRICTION)[_patch(y, y0)]
    expected = -mu * ticks["fn"] * np.sign(v)
    assert ticks["ft"][sliding] == pytest.approx(expected[sliding], rel=1e-9, abs=1e-9)


def test_the_set_point_slides_as_a_triangle_and_the_tangential_error_is_reported(episode):
    ticks, infos, _, _, _ = episode
    task = gym.make("FSMMSurfaceFollow-v0").unwrapped.core.task
    t = np.array([[0.5, SLIDE_START_S + 0.5, SLIDE_START_S + SPAN_M / SPEED + 0.4]])
    offsets = task.setpoint_offsets({"slide_speed_m_s": np.array([[SPEED]])}, t)[0]
    assert offsets == pytest.approx([0.0, 0.5 * SPEED, SPAN_M - 0.4 * SPEED], abs=1e-12)
    for step, info in enumerate(infos[-3:]):
        last = len(infos) - 3 + step
        tip_y = ticks["tip"][(last + 1) * 10 - 1, 1]
        commanded = CONTACT_Y_M + task.setpoint_offsets({"slide_speed_m_s": np.array([[SPEED]])},
                                                        np.array([[info["time_s"]]]))[0, 0]
        assert info["tangential_error_m"] == pytest.approx(tip_y - commanded, abs=1e-12)


def test_the_episode_trace_carries_the_tangential_error_in_both_faces():
    from fsmm_gym.evaluation.policies import ZeroPolicy
    from fsmm_gym.evaluation.rollout import lockstep_rollouts
    from fsmm_gym.evaluation.suites import EpisodeSpec
    from fsmm_gym.evaluation.trace import EpisodeTrace

    env = gym.make("FSMMSurfaceFollow-v0", controller="robust_force_fig4_7", record_trace=True)
    env.reset(seed=9)
    infos = [env.step(np.zeros(2, np.float32))[4] for _ in range(env.spec.max_episode_steps)]
    single = EpisodeTrace.from_step_infos(infos, env.unwrapped.control_dt, env.unwrapped.force_step_time_s)
    # the task's own info (from the nominal contact point) agrees with the trace's (from the tip at reset)
    assert single.tangential_error_m[9::10] == pytest.approx([i["tangential_error_m"] for i in infos], abs=1e-9)
    assert np.abs(single.tangential_error_m).max() > 1e-3  # it slid, and lagged
    (_, lock), = lockstep_rollouts("FSMMSurfaceFollow-v0", {"controller": "robust_force_fig4_7"},
                                   [EpisodeSpec("s", "p", 0, 9)], ZeroPolicy(env.action_space))
    assert np.array_equal(lock.tangential_error_m, single.tangential_error_m)
    assert np.array_equal(lock.contact_force, single.contact_force)
