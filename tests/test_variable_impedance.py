"""The variable-impedance action mode (fsmm_gym.control.impedance) against independent calculations:
the rate bounds tick by tick, the closed-form stiffness ramp, the static force of a set impedance,
the frozen-impedance box check, the Gymnasium/SB3 faces and named errors."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.baselines import load_baseline
from fsmm_gym.errors import InvalidParameterError, UnknownParameterError
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.impedance_bounds import analyze_impedance_bounds
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import EpisodeSpec
from fsmm_gym.control.impedance import ImpedanceBounds

BOUNDS = ImpedanceBounds()


def _action(b_d: float, k_d: float) -> np.ndarray:
    """The normalized action whose targets are (b_d, k_d) (the inverse of ImpedanceBounds.targets)."""
    (b_lo, b_hi), (k_lo, k_hi) = BOUNDS.damping_n_s_per_m, BOUNDS.stiffness_n_per_m
    return np.array([2 * (b_d - b_lo) / (b_hi - b_lo) - 1, 2 * (k_d - k_lo) / (k_hi - k_lo) - 1])


def _env(env_id="FSMMContact-v0", baseline="robust_force_fig4_7", **kwargs):
    return gym.make(env_id, controller=load_baseline(baseline), action_mode="variable_impedance", **kwargs)


def test_the_applied_impedance_obeys_the_rate_bounds_at_every_tick():
    env = _env(agent_frequency_hz=1000.0, max_episode_steps=3000)  # one control tick per step
    env.reset(seed=3)
    m_d = env.unwrapped.core.law.m_d
    alpha, dt = BOUNDS.alpha(m_d), env.unwrapped.control_dt
    rng = np.random.default_rng(0)
    b, k = 439.8, 1974.0
    for i in range(600):
        action = rng.uniform(-1, 1, 2).astype(np.float32) if i % 50 == 0 else action
        info = env.step(action)[4]
        b1, k1 = info["desired_damping"], info["desired_stiffness"]
        db, dk = b1 - b, k1 - k
        assert abs(db) <= BOUNDS.max_damping_rate * dt * (1 + 1e-12)
        assert dk <= alpha * (2 * (k + BOUNDS.min_wall_stiffness_n_per_m) * dt - db) + 1e-9  # Kronander-Billard
        assert 100.0 - 1e-9 <= b1 <= 1000.0 + 1e-9 and 10.0 - 1e-9 <= k1 <= 2000.0 + 1e-9
        b, k = b1, k1


def test_a_stiffness_ramp_follows_the_closed_form_of_the_rate_bound():
    """At constant damping the bound makes k_d + k_w,min grow by (1 + 2 α dt) per tick, ~ e^{2 α t}."""
    env = _env("FSMMContact1D-v0", "robust_force_1d", sensor_noise=False, randomize=False)
    env.reset(seed=0)
    law = env.unwrapped.core.law
    alpha, dt, k_w = BOUNDS.alpha(law.m_d), env.unwrapped.control_dt, BOUNDS.min_wall_stiffness_n_per_m
    env.unwrapped.core.law_state[0, 3:5] = law.b_d, 10.0  # start at the box's softest corner
    action = _action(law.b_d, 2000.0)
    info = env.step(action)[4]  # 10 ticks
    ticks = 10
    expected = (10.0 + k_w) * (1 + 2 * alpha * dt) ** ticks - k_w
    assert info["desired_damping"] == pytest.approx(law.b_d, abs=1e-9)
    assert info["desired_stiffness"] == pytest.approx(expected, rel=1e-9)
    assert info["desired_stiffness"] == pytest.approx((10.0 + k_w) * math.exp(2 * alpha * ticks * dt) - k_w, rel=1e-3)


@pytest.mark.parametrize("k_d", (10.0, 2000.0))
def test_a_held_impedance_settles_at_the_static_force_of_theory(k_d):
    """Force-based impedance at rest on a wall k_w, its set-point carried by a base spring k_b (the law
    measures the tip relative to the base, which the contact force deflects):
    F = F* - k_d (F/k_w + F/k_b), i.e. F = F* / (1 + k_d / k_w + k_d / k_b)."""
    k_w = 1e4
    env = _env("FSMMContact1D-v0", "robust_force_1d", sensor_noise=False, randomize=False, initial_gap_m=0.0)
    params = env.reset(seed=0, options={"wall_stiffness": k_w})[1]["params"]
    b_d, k_b = env.unwrapped.core.law.b_d, params["base_stiffness"]
    for _ in range(300):
        info = env.step(_action(b_d, k_d))[4]
    assert info["desired_stiffness"] == pytest.approx(k_d, rel=1e-6)
    assert info["contact_force"] == pytest.approx(info["target_force"] / (1 + k_d / k_w + k_d / k_b), rel=1e-3)


def test_holding_the_laws_own_impedance_reproduces_the_fixed_law():
    fixed = gym.make("FSMMContact-v0", controller=load_baseline("robust_force_fig4_7"), record_trace=True)
    variable = _env(record_trace=True)
    fixed.reset(seed=4)
    variable.reset(seed=4)
    for _ in range(300):
        f, v = fixed.step(np.zeros(2, np.float32))[4], variable.step(_action(439.8, 1974.0))[4]
        np.testing.assert_allclose(v["trace"]["contact_force"], f["trace"]["contact_force"], rtol=1e-7, atol=1e-9)


def test_the_mode_passes_the_gymnasium_and_sb3_checkers_and_every_face_has_its_action_space():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    from fsmm_gym.envs.sb3 import FSMMVecEnv

    for env_id, base in (("FSMMContact-v0", "robust_force_fig4_7"), ("FSMMContact1D-v0", "robust_force_1d")):
        env = _env(env_id, base)
        assert env.action_space.shape == (2,)
        check_env(env.unwrapped, skip_render_check=True)
        sb3_check_env(_env(env_id, base).unwrapped)
    vec = gym.make_vec("FSMMContact-v0", num_envs=3, vectorization_mode="vector_entry_point",
                       controller=load_baseline("robust_force_fig4_7"), action_mode="variable_impedance")
    assert vec.single_action_space.shape == (2,) and vec.single_observation_space.shape == (11,)
    vec.reset(seed=0)
    info = vec.step(np.zeros((3, 2), np.float32))[4]
    assert info["desired_stiffness"].shape == (3,)
    sb3 = FSMMVecEnv("FSMMContact-v0", 2, controller=load_baseline("robust_force_fig4_7"),
                     action_mode="variable_impedance")
    assert sb3.action_space.shape == (2,) and sb3.reset().shape == (2, 11)


@pytest.mark.parametrize("kwargs, error, name", [
    ({"action_mode": "impedance"}, InvalidParameterError, "action_mode"),
    ({"action_mode": "variable_impedance", "controller": None}, InvalidParameterError, "action_mode"),
    ({"action_mode": "variable_impedance", "controller": "robust_position_fig4_9"}, InvalidParameterError,
     "action_mode"),
    ({"action_mode": "variable_impedance", "impedance_bounds": {"damping": (1, 2)}}, UnknownParameterError,
     "damping"),
    ({"action_mode": "variable_impedance", "impedance_bounds": {"damping_n_s_per_m": (500, 900)}},
     InvalidParameterError, "impedance_bounds"),
    ({"action_mode": "variable_impedance", "impedance_bounds": {"stiffness_n_per_m": (10, float("nan"))}},
     InvalidParameterError, "stiffness_n_per_m"),
    ({"action_mode": "variable_impedance", "impedance_bounds": {"max_damping_rate": 5000.0}},
     InvalidParameterError, "max_damping_rate"),
    ({"action_mode": "variable_impedance", "impedance_bounds": {"alpha_fraction": 1.0}},
     InvalidParameterError, "alpha_fraction"),
    ({"impedance_bounds": {}}, InvalidParameterError, "impedance_bounds"),
    ({"action_mode": "variable_impedance", "residual_lowpass_hz": 20.0}, InvalidParameterError,
     "residual_lowpass_hz"),
])
def test_bad_variable_impedance_kwargs_raise_named_errors(kwargs, error, name):
    kwargs = {"controller": "robust_force_fig4_7", **kwargs}
    if isinstance(kwargs["controller"], str):
        kwargs["controller"] = load_baseline(kwargs["controller"])
    with pytest.raises(error) as caught:
        gym.make("FSMMContact-v0", **kwargs)
    assert name in str(caught.value)


def test_the_box_check_passes_the_robust_law_and_catches_the_law_without_q():
    robust = analyze_impedance_bounds(load_baseline("robust_force_fig4_7"), n_grid=3)
    assert robust.stable and np.isinf(robust.lowest_unstable_wall()).all()
    plain = analyze_impedance_bounds(load_baseline("force_fig4_5"), n_grid=3)
    assert not plain.stable
    lows = [r[0][0] for _, _, r in plain.unstable_points()]
    assert all(1e4 < lo < 3e4 for lo in lows)  # the base-coupled band of force_fig4_5 (2.1e4-7e4 at its own b_d, k_d)


def test_the_bounds_script_writes_its_tables_and_plots(tmp_path):
    path = Path(__file__).resolve().parents[1] / "scripts" / "impedance_bounds.py"
    spec = importlib.util.spec_from_file_location("impedance_bounds_script", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.main(["--out", str(tmp_path), "--n-grid", "2"]) == 0
    data = json.loads((tmp_path / "bounds.json").read_text())
    assert [c["stable"] for c in data["cases"]] == [True, True, False]
    assert (tmp_path / "bounds_robust_force_fig4_7.png").stat().st_size > 0
    assert "robust_force_fig4_7 | FSMMContact-v0 | yes" in (tmp_path / "bounds.md").read_text()


class _ObservingPolicy:
    """Impedance targets that depend on the observation (as a learned policy's do)."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        return np.tanh(np.stack([obs[:, 4] * 3.0, obs[:, 8] - 0.5], axis=1)).astype(np.float32), state


def test_lockstep_episodes_are_bit_identical_to_single_env_episodes_in_the_variable_impedance_mode():
    kwargs = {"controller": load_baseline("robust_force_fig4_7"), "action_mode": "variable_impedance"}
    episodes = [EpisodeSpec("t", "p", i, 300 + i, {}) for i in range(3)]
    policy = _ObservingPolicy()
    results = lockstep_rollouts("FSMMContact-v0", kwargs, episodes, policy)
    for ep, (params, trace) in zip(episodes, results):
        env = gym.make("FSMMContact-v0", record_trace=True, **kwargs)
        obs, info = env.reset(seed=ep.seed)
        forces, done = [], False
        while not done:
            obs, _, terminated, truncated, step_info = env.step(policy.predict(obs[None, :])[0][0])
            forces += step_info["trace"]["contact_force"]
            done = terminated or truncated
        assert info["params"] == params and np.array_equal(forces, trace.contact_force)


def test_the_schedules_script_records_the_applied_impedance(tmp_path):
    path = Path(__file__).resolve().parents[1] / "scripts" / "impedance_schedules.py"
    spec = importlib.util.spec_from_file_location("impedance_schedules_script", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    data = module.schedules(load_entry("sac_variable_impedance_robust_force"), walls=(1e4,))
    rows = data["members"]["seed0"]["10000"]
    assert len(rows["desired_stiffness"]) == len(data["time_s"]) == 300
    assert all(10.0 - 1e-9 <= k <= 2000.0 + 1e-9 for k in rows["desired_stiffness"])
    assert module.plot_schedules(data, tmp_path / "s.png").stat().st_size > 0
    with pytest.raises(ValueError, match="variable_impedance"):
        module.schedules(load_entry("robust_force_fig4_7"))
