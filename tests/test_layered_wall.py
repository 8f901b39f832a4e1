"""FSMMLayeredWall-v0 (issue 18, task 4): the layered wall's law against its formula, tick by tick.

* a soft layer on a plate: ``F = k_s d`` down to the depth ``h``, ``k_s h + k_l (d - h)`` beyond;
* a punctured skin: ``F = k_s d`` until the tip first reaches ``h``, then only ``k_l (d - h)`` for the
  rest of the episode, the tip held at ``h + F / k_l`` (the plunge);
* the explicit step's integrability check counts the layer (a plate it cannot hold ends the episode
  as diverged), and the layer's depth is where the task's docstring puts it.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.sim.wall import S_BROKEN, W_LAYER_DEPTH, W_LAYER_STIFFNESS
from fsmm_gym.tasks.layered_wall import LayeredWallTask

K_S, F_PRE, F_STAR = 2e4, 10.0, 25.0


def _episode(kind: float, decades: float, fraction: float = 0.5, **options):
    env = gym.make("FSMMLayeredWall-v0", controller="robust_force_fig4_7", sensor_noise=False, record_trace=True)
    _, info = env.reset(seed=3, options={"wall_stiffness": K_S, "wall_damping": 0.0, "preload_force": F_PRE,
                                          "target_force": F_STAR, "layer_kind": kind,
                                          "layer_ratio_decades": decades, "layer_force_fraction": fraction,
                                          **options})
    core = env.unwrapped.core
    force, depth, broken, diverged = [], [], [], False
    for _ in range(env.spec.max_episode_steps):
        _, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        n = len(info["trace"]["contact_force"])
        force.append(core.trace_force[0, :n].copy())
        # penetration of every tick, from the tip's X (the wall is static and flat here)
        depth.append(core.trace_tip[0, :n, 0] - env.unwrapped.physics.wall_x)
        broken.append(float(core.states[0, S_BROKEN]))
        diverged = diverged or info["diverged"]
        if terminated or truncated:
            break
    wall = core.walls[0]
    return np.concatenate(force), np.concatenate(depth), broken, diverged, float(wall[W_LAYER_DEPTH]), \
        float(wall[W_LAYER_STIFFNESS])


def test_the_layer_sits_where_the_task_puts_it():
    _, _, _, _, h, k_l = _episode(1.0, 2.0, fraction=0.4)
    assert h == pytest.approx((F_PRE + 0.4 * (F_STAR - F_PRE)) / K_S, rel=1e-12)
    assert k_l == pytest.approx(K_S * 100.0, rel=1e-12)


def test_a_soft_layer_on_a_plate_follows_the_two_slopes():
    force, d, broken, diverged, h, k_l = _episode(1.0, 2.0)
    assert not diverged and not any(broken)
    inside, beyond = (d > 0) & (d <= h), d > h
    assert inside.any() and beyond.any()  # the step crossed the depth
    assert force[inside] == pytest.approx(K_S * d[inside], rel=1e-9, abs=1e-9)  # the wall is undamped here
    assert force[beyond] == pytest.approx(K_S * h + k_l * (d[beyond] - h), rel=1e-9)


def test_a_punctured_skin_gives_way_for_good_and_the_tip_plunges_to_the_core():
    force, d, broken, diverged, h, k_l = _episode(0.0, 2.0)
    assert not diverged and broken[-1] == 1.0
    first = int(np.argmax(d > h))  # the tick the skin broke
    assert force[:first][d[:first] > 0] == pytest.approx(K_S * d[:first][d[:first] > 0], rel=1e-9)
    after = np.arange(d.size) >= first
    expected = np.where(d > h, k_l * (d - h), 0.0)
    assert force[after] == pytest.approx(expected[after], rel=1e-9, abs=1e-9)
    assert force[first] < K_S * h  # the force dropped at the puncture
    # the tip plunged into the core (the law's set-point spring stops it near wall + F*/k_d = 12.7 mm, where the
    # core of 200 N/m holds only 2 N: the fixed law cannot follow a wall 100x softer than the one it met)
    assert d.max() > h + 0.005


def test_a_plate_the_explicit_step_cannot_hold_ends_the_episode_as_diverged():
    # (w h)² = 1e9 / 3.85 kg · (0.5 ms)² = 65 > 4: the plate (capped at MAX_LAYER_STIFFNESS) is fine, 1e9 is not
    task = type("HardPlate", (LayeredWallTask,), {"layer": lambda self, p: (0.5 * F_PRE / K_S, 1e9, False)})
    env = gym.make("FSMMContact-v0", task=task, controller="robust_force_fig4_7", sensor_noise=False)
    env.reset(seed=0, options={"wall_stiffness": K_S, "preload_force": F_PRE, "target_force": F_STAR})
    for _ in range(300):
        _, _, terminated, _, info = env.step(np.zeros(2, np.float32))
        if terminated:
            break
    assert terminated and info["diverged"]


def test_the_target_ramps_from_the_preload_to_the_target_and_the_layer_is_met_inside_the_scored_window():
    from fsmm_gym.evaluation.metrics import FORCE_ERROR_DELAY_S
    from fsmm_gym.tasks.layered_wall import RAMP_S

    env = gym.make("FSMMLayeredWall-v0", controller="robust_force_fig4_7", sensor_noise=False, record_trace=True)
    env.reset(seed=3, options={"wall_stiffness": K_S, "preload_force": F_PRE, "target_force": F_STAR,
                               "layer_kind": 1.0, "layer_force_fraction": 0.5})
    t_s = env.unwrapped.force_step_time_s
    targets, depth = [], []
    for _ in range(env.spec.max_episode_steps):
        _, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        targets += list(info["trace"]["target_force"])
        depth.append(info["penetration"])
        if terminated or truncated:
            break
    dt = env.unwrapped.control_dt
    targets = np.array(targets)
    times = np.arange(1, targets.size + 1) * dt  # a tick's target is the one at its end
    expected = F_PRE + np.clip((times - t_s) / RAMP_S, 0.0, 1.0) * (F_STAR - F_PRE)
    np.testing.assert_allclose(targets, expected, rtol=1e-12, atol=1e-12)
    met = np.flatnonzero(np.array(depth) >= (F_PRE + 0.5 * (F_STAR - F_PRE)) / K_S)[0]
    assert t_s + FORCE_ERROR_DELAY_S < (met + 1) * env.unwrapped.dt < t_s + RAMP_S + 0.5
