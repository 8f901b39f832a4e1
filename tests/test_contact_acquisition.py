"""FSMMContactAcquisition-v0 (issue 18, task 2): the start in free space, the touch, and the faces."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.envs.sb3 import FSMMVecEnv

ID = "FSMMContactAcquisition-v0"
BASELINE = "robust_force_fig4_7"


def _approach(gap_m):
    env = gym.make(ID, controller=BASELINE, sensor_noise=False)
    _, info = env.reset(seed=1, options={"approach_gap_m": gap_m, "wall_position_offset": 2e-4})
    start = env.unwrapped.physics.penetration
    touch, peak = None, 0.0
    for _ in range(400):
        _, _, terminated, truncated, step = env.step(np.zeros(2, np.float32))
        if touch is None and step["step_contact_start_s"] >= 0:
            touch = step["step_contact_start_s"]
            assert step["contact_force"] > 0.0 or step["time_s"] > touch  # in contact at (or after) that tick
        peak = max(peak, step["contact_force"])
        if terminated or truncated:
            break
    return info["params"], start, touch, peak, truncated


def test_each_episode_starts_its_drawn_gap_from_the_wall_and_the_farther_start_hits_later_and_harder():
    results = [_approach(gap) for gap in (0.005, 0.02, 0.05)]
    for (p, start, *_), gap in zip(results, (0.005, 0.02, 0.05)):
        assert p["approach_gap_m"] == gap
        assert start == pytest.approx(-(gap + 2e-4), abs=1e-9)  # the wall is 0.2 mm farther than nominal
    touches, peaks = [r[2] for r in results], [r[3] for r in results]
    assert all(r[4] for r in results)  # every episode ran its 4 s
    assert touches == sorted(touches) and touches[0] > 0 and peaks == sorted(peaks)


def test_the_gap_is_drawn_in_its_range_and_every_face_runs_the_task():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make(ID, controller=BASELINE)
    gaps = [env.reset(seed=s)[1]["params"]["approach_gap_m"] for s in range(20)]
    assert 0.005 <= min(gaps) and max(gaps) <= 0.05 and max(gaps) - min(gaps) > 0.02
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(env.unwrapped, warn=False)
    assert gym.spec(ID).max_episode_steps == 400
    env.reset(seed=6)
    single = [env.step(np.zeros(2, np.float32))[4]["contact_force"] for _ in range(80)]
    vec = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", controller=BASELINE)
    vec.reset(seed=[6, 7])
    assert [vec.step(np.zeros((2, 2), np.float32))[4]["contact_force"][0] for _ in range(80)] == single
    sb3 = FSMMVecEnv(ID, num_envs=1, controller=BASELINE)
    sb3.seed(6)
    sb3.reset()
    assert [sb3.step(np.zeros((1, 2), np.float32))[3][0]["contact_force"] for _ in range(80)] == single


def test_the_metrics_score_the_impact_the_step_being_at_reset():
    """The target is on from reset (force_step_time_s 0), so the metrics see the impact: the overshoot is
    the impact's peak over the target, which comes before 1 s (the default step time of the other tasks)."""
    from fsmm_gym.evaluation.metrics import episode_metrics
    from fsmm_gym.evaluation.policies import ZeroPolicy
    from fsmm_gym.evaluation.rollout import lockstep_rollouts
    from fsmm_gym.evaluation.suites import EpisodeSpec

    env = gym.make(ID, controller=BASELINE, sensor_noise=False, force_step_time_s=2.0)
    assert env.unwrapped.force_step_time_s == 0.0  # the option is ignored: there is no step to place
    episode = EpisodeSpec("t", "p", 0, 1, {"approach_gap_m": 0.05, "wall_stiffness": 1e5})
    (_, trace), = lockstep_rollouts(ID, {"controller": BASELINE, "sensor_noise": False}, [episode],
                                    ZeroPolicy(env.action_space))
    assert trace.step_time_s == 0.0
    peak = int(np.argmax(trace.contact_force))
    assert 0.0 < trace.time_s[peak] < 1.0
    target = trace.target_force[peak]
    overshoot = 100.0 * (trace.contact_force[peak] - target) / target
    assert overshoot > 10.0  # a real impact, which the metrics must not miss
    assert episode_metrics(trace).overshoot_pct == pytest.approx(overshoot, rel=1e-12)
