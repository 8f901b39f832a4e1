"""Gymnasium / SB3 API contract of the registered FSMM envs."""

from __future__ import annotations

import copy
import math
import pickle
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import fsmm_gym
from fsmm_gym.envs.base import REWARD_TERMS
from fsmm_gym.sim.rig import LAB_ARM

CONFIG_DIR = Path(__file__).resolve().parents[1] / "configs" / "randomization"
YAML_FILES = {"FSMMContact-v0": "fsmm_contact_v0.yaml", "FSMMContact1D-v0": "fsmm_contact_1d_v0.yaml"}


def nominal_yaml(env_id: str) -> dict[str, float]:
    """The nominal values straight from the shipped YAML (not through ParameterSpace)."""
    data = yaml.safe_load((CONFIG_DIR / YAML_FILES[env_id]).read_text())
    return {name: float(entry["nominal"]) for name, entry in data.items()}


def assert_identical(a, b, where="") -> None:
    """Exact, recursive equality of obs / infos (dicts, sequences, arrays, floats)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a:
            assert_identical(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert isinstance(b, (list, tuple)) and len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            assert_identical(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape, where
        assert np.array_equal(a, b), where
    else:
        assert type(a) is type(b) and a == b, f"{where}: {a!r} != {b!r}"


def rollout(env, actions):
    out = []
    for a in actions:
        out.append(env.step(a))
    return out


def actions_for(env, n: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.uniform(-1.0, 1.0, size=env.action_space.shape).astype(np.float32) for _ in range(n)]


def test_registered_ids():
    assert set(fsmm_gym.ENV_IDS) == {"FSMMContact-v0", "FSMMContact1D-v0"}
    for env_id in fsmm_gym.ENV_IDS:
        assert env_id in gym.registry


# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("privileged", [False, True])
@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_env_checkers(env_id, privileged):
    """Gymnasium's and SB3's env checkers pass. The only warnings allowed are the checkers'
    remarks on the observation bounds being infinite (the signals are unbounded)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(gym.make(env_id, privileged_observation=privileged).unwrapped)
        sb3_check_env(gym.make(env_id, privileged_observation=privileged).unwrapped, warn=True)
    other = [str(w.message) for w in caught if "infinity" not in str(w.message)]
    assert not other, other


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_privileged_observation_appends_true_parameters(env_id):
    plain = gym.make(env_id)
    priv = gym.make(env_id, privileged_observation=True)
    o1, _ = plain.reset(seed=2)
    o2, info = priv.reset(seed=2)
    assert o2.shape[0] == o1.shape[0] + 5
    np.testing.assert_array_equal(o1, o2[: o1.shape[0]])
    p = info["params"]
    expected = [(math.log10(p["wall_stiffness"]) - 4.5) / 1.5, p["wall_position_offset"] / 1e-3,
                p["base_mass"] / nominal_yaml(env_id)["base_mass"] - 1.0,
                (p["base_natural_frequency_hz"] - 7.5) / 2.5, p["base_damping_ratio"] / 0.1]
    np.testing.assert_allclose(o2[o1.shape[0]:], expected, rtol=1e-6, atol=1e-6)


# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_same_seed_same_trajectory_bit_for_bit_on_one_machine(env_id):
    env_a, env_b = gym.make(env_id), gym.make(env_id)
    acts = actions_for(env_a, 50)
    obs_a, info_a = env_a.reset(seed=123)
    obs_b, info_b = env_b.reset(seed=123)
    assert_identical((obs_a, info_a), (obs_b, info_b))
    first = rollout(env_a, acts)
    assert_identical(first, rollout(env_b, acts))
    assert any(step[1] != first[0][1] for step in first)  # the trajectory is not trivially constant
    # the same env re-seeded repeats itself
    assert_identical(env_a.reset(seed=123), (obs_a, info_a))
    assert_identical(rollout(env_a, acts), first)


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_different_seeds_differ(env_id):
    env = gym.make(env_id)
    acts = actions_for(env, 20)
    obs1, info1 = env.reset(seed=1)
    traj1 = rollout(env, acts)
    obs2, info2 = env.reset(seed=2)
    traj2 = rollout(env, acts)
    names = nominal_yaml(env_id)
    assert all(info1["params"][n] != info2["params"][n] for n in names)
    assert not all(np.array_equal(s1[0], s2[0]) for s1, s2 in zip(traj1, traj2))


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_reset_options_pin_parameters(env_id):
    env = gym.make(env_id).unwrapped
    pins = {"wall_stiffness": 12345.0, "base_mass": 13.0, "target_force": 30.0, "wall_damping_ratio": 0.05}
    _, info = env.reset(seed=0, options=pins)
    p = info["params"]
    for name, value in pins.items():
        assert p[name] == value
    # the physics runs with them: MuJoCo's platform/base mass, and the derived wall damping
    base_body = "platform" if env_id == "FSMMContact-v0" else "base"
    assert env.physics.model.body(base_body).mass[0] == 13.0
    m_tip = env.contact_model.wall_reference_mass(env.space)  # 1-D: nominal ee_mass; 2-DOF: 1/(M~^-1)_xx
    assert m_tip == pytest.approx(10.0 if env_id == "FSMMContact1D-v0" else 3.85, rel=2e-3)
    assert p["wall_damping"] == pytest.approx(2 * 0.05 * math.sqrt(12345.0 * m_tip), rel=1e-12)
    # a pinned derived value wins and its primary is reported consistently
    _, info = env.reset(seed=0, options={"base_stiffness": 30000.0})
    p = info["params"]
    carried = p["base_mass"] + (sum(LAB_ARM.link_masses_kg) if env_id == "FSMMContact-v0" else 0.0)
    assert p["base_stiffness"] == 30000.0
    assert p["base_natural_frequency_hz"] == pytest.approx(math.sqrt(30000.0 / carried) / (2 * math.pi), rel=1e-12)
    # pins last one reset only
    _, info = env.reset(seed=0)
    assert info["params"]["wall_stiffness"] != 12345.0


@pytest.mark.parametrize("pin", ["wall_stiffness", "base_mass", "target_force", "base_natural_frequency_hz"])
@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_pinning_one_parameter_leaves_the_other_draws(env_id, pin):
    env = gym.make(env_id)
    _, free = env.reset(seed=42)
    _, pinned = env.reset(seed=42, options={pin: free["params"][pin] * 1.1})
    assert pinned["params"][pin] == pytest.approx(free["params"][pin] * 1.1)
    for name in nominal_yaml(env_id):
        if name != pin:
            assert pinned["params"][name] == free["params"][name], name


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_randomize_false_gives_yaml_nominals(env_id):
    env = gym.make(env_id, randomize=False)
    nominal = nominal_yaml(env_id)
    for seed in (0, 1):
        _, info = env.reset(seed=seed)
        p = info["params"]
        for name, value in nominal.items():
            assert p[name] == value, name
    if env_id == "FSMMContact1D-v0":  # the report's example: k_b = 37500 N/m, b_b = 150 N s/m
        assert p["base_stiffness"] == pytest.approx(37500.0, rel=1e-12)
        assert p["base_damping"] == pytest.approx(150.0, rel=1e-12)
    else:  # 7 Hz with platform + both arms on the springs
        carried = 11.97 + 6.97 + 2.76  # Table 4.1
        assert p["base_stiffness"] == pytest.approx(carried * (2 * math.pi * 7.0) ** 2, rel=1e-12)


# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_reward_is_sum_of_terms(env_id):
    env = gym.make(env_id)
    env.reset(seed=3)
    seen_nonzero = set()
    for a in actions_for(env, 60, seed=3):
        _, reward, terminated, _, info = env.step(a)
        assert reward == sum(info[t] for t in REWARD_TERMS)
        seen_nonzero |= {t for t in REWARD_TERMS if info[t] != 0.0}
        assert not terminated
    assert seen_nonzero == set(REWARD_TERMS)  # each term is exercised
    # on a diverged step as well
    env.reset(seed=3, options={"wall_stiffness": 1e9, "wall_damping": 1e7, **(
        {"ee_mass": 0.1} if env_id == "FSMMContact1D-v0" else {})})
    push = np.zeros(env.action_space.shape, dtype=np.float32)
    push[0] = 1.0
    for _ in range(300):
        _, reward, terminated, _, info = env.step(push)
        assert reward == sum(info[t] for t in REWARD_TERMS)
        if terminated:
            break
    assert info["diverged"]


# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("clone", ["pickle", "deepcopy"])
@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_clone_mid_episode_continues_bit_identically_on_one_machine(env_id, clone):
    env = gym.make(env_id, record_trace=True).unwrapped
    env.reset(seed=9)
    acts = actions_for(env, 40, seed=9)
    rollout(env, acts[:15])
    twin = pickle.loads(pickle.dumps(env)) if clone == "pickle" else copy.deepcopy(env)
    assert twin.physics.model is not env.physics.model and twin.physics.data is not env.physics.data
    third = copy.deepcopy(env)
    # stepping the twin first must not disturb the original (no shared MuJoCo state)
    from_twin = rollout(twin, acts[15:])
    from_env = rollout(env, acts[15:])
    assert_identical(from_twin, from_env)
    assert_identical(from_env, rollout(third, acts[15:]))
    # the twin also resets like the original
    assert_identical(twin.reset(seed=5), env.reset(seed=5))


# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_time_limit_truncates_at_300_steps(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    push = np.zeros(env.action_space.shape, dtype=np.float32)
    push[0] = 0.2
    for i in range(1, 301):
        _, _, terminated, truncated, info = env.step(push)
        assert not terminated
        assert truncated == (i == 300)
    assert info["time_s"] == pytest.approx(3.0)
    assert info["in_contact"]  # it did press on the wall, and no divergence ended it early


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_out_of_range_actions_are_clipped_and_counted(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=4)
    twin = copy.deepcopy(env)
    n = env.action_space.shape[0]
    wild = np.array([3.0, -7.5][:n], dtype=np.float32)
    obs, reward, _, _, info = env.step(wild)
    assert info["action_clipped"] == n
    obs_c, reward_c, _, _, info_c = twin.step(np.clip(wild, -1, 1))
    assert info_c["action_clipped"] == 0
    np.testing.assert_array_equal(obs, obs_c)
    info.pop("action_clipped"), info_c.pop("action_clipped")
    # the effort term is computed from the clipped action too
    assert reward == reward_c
    assert_identical(info, info_c)
    # exactly +-1 is inside the box, a hair outside is clipped
    _, _, _, _, info = env.step(np.array([1.0, -1.0][:n], dtype=np.float32))
    assert info["action_clipped"] == 0
    _, _, _, _, info = env.step(np.array([1.0001] + [0.0] * (n - 1), dtype=np.float32))
    assert info["action_clipped"] == 1


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_randomization_override_changes_the_draws(env_id):
    env = gym.make(env_id, randomization={"wall_stiffness": {"low": 2e4, "high": 3e4, "distribution": "uniform"},
                                          "base_mass": {"nominal": 14.0}})
    for seed in range(5):
        _, info = env.reset(seed=seed)
        assert 2e4 <= info["params"]["wall_stiffness"] <= 3e4
    _, info = gym.make(env_id, randomize=False, randomization={"base_mass": {"nominal": 14.0}}).reset(seed=0)
    assert info["params"]["base_mass"] == 14.0


@pytest.mark.parametrize("baseline", ["robust_force_fig4_7", "robust_position_fig4_9", None])
def test_env_checkers_on_the_residual_env_id(baseline):
    """FSMMContactResidual-v0 (registered by fsmm_gym.agents.zoo for rl-zoo3) passes both checkers."""
    import fsmm_gym.agents.zoo  # noqa: F401  (registers the id)

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym_check_env(gym.make("FSMMContactResidual-v0", baseline=baseline).unwrapped)
        sb3_check_env(gym.make("FSMMContactResidual-v0", baseline=baseline).unwrapped, warn=True)
    other = [str(w.message) for w in caught if "infinity" not in str(w.message)]
    assert not other, other
