"""The vector faces (Gymnasium's ``make_vec`` and SB3's ``FSMMVecEnv``) refuse bad input as the
single env does (issue 16, items 9 and 11-14): a named error naming the value, nothing reshaped."""

from __future__ import annotations

import time

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded

import fsmm_gym  # noqa: F401  (registers the ids)
from fsmm_gym.baselines import load_baseline
from fsmm_gym.batch.core import MAX_PHYSICS_STEPS_PER_CALL, MAX_SLOTS
from fsmm_gym.envs.base import MAX_REWARD_WEIGHT
from fsmm_gym.errors import InvalidActionError, InvalidParameterError

pytest.importorskip("stable_baselines3", reason="the SB3 face needs the train extra")
from fsmm_gym.envs.sb3 import FSMMVecEnv  # noqa: E402

N, D = 2, 2  # FSMMContact-v0's action: one force per base axis


def vector_env(**kwargs):
    return gym.make_vec("FSMMContact-v0", num_envs=N, vectorization_mode="vector_entry_point", **kwargs)


def sb3_env(**kwargs):
    return FSMMVecEnv("FSMMContact-v0", num_envs=N, **kwargs)


def vector_reset(env):
    env.reset(seed=0)


def sb3_reset(env):
    env.seed(0)
    env.reset()


FACES = {"vector": (vector_env, vector_reset), "sb3": (sb3_env, sb3_reset)}


@pytest.fixture(params=sorted(FACES))
def face(request):
    return FACES[request.param]


# -- item 11: actions ---------------------------------------------------------------------------
@pytest.mark.parametrize("shape", [(N * D,), (1, N * D), (N, D, 1), (N + 1, D), (N, D + 1)])
def test_a_batch_of_another_shape_than_n_by_d_is_refused_not_reshaped(face, shape):
    make, reset = face
    env = make()
    reset(env)
    with pytest.raises(InvalidActionError, match=rf"shape \({', '.join(map(str, shape))},?\), expected \({N}, {D}\)"):
        env.step(np.zeros(shape, np.float32))


@pytest.mark.parametrize("bad", ["ab", None, [["x", "y"]] * N, np.full((N, D), 1j), [[10**400] * D] * N],
                         ids=["str", "None", "strings", "complex", "int_beyond_float"])
def test_a_batch_of_non_numbers_or_huge_ints_is_refused(face, bad):
    make, reset = face
    env = make()
    reset(env)
    with pytest.raises(InvalidActionError, match="not an array of real numbers"):
        env.step(bad)


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_nan_or_inf_in_one_sub_env_is_refused(face, value):
    make, reset = face
    env = make()
    reset(env)
    actions = np.zeros((N, D))
    actions[1, 0] = value
    with pytest.raises(InvalidActionError, match="NaN or inf"):
        env.step(actions)


def test_valid_actions_give_the_same_steps_on_both_faces_as_before_the_check():
    """float32 (N, d) actions, SB3's own kind, step both faces as the single envs do, bit for bit."""
    controller = load_baseline("robust_force_fig4_7")
    vec, sb3 = vector_env(controller=controller), sb3_env(controller=controller)
    singles = [gym.make("FSMMContact-v0", controller=controller) for _ in range(N)]
    vec.reset(seed=7)
    sb3.seed(7)
    sb3.reset()
    for i, single in enumerate(singles):
        single.reset(seed=7 + i)
    rng = np.random.default_rng(1)
    for _ in range(5):
        actions = rng.uniform(-1, 1, (N, D)).astype(np.float32)
        obs_v, reward_v, *_ = vec.step(actions)
        obs_s, reward_s, _, _ = sb3.step(actions)
        for i, single in enumerate(singles):
            o, r, *_ = single.step(actions[i])
            assert np.array_equal(obs_v[i], o) and np.array_equal(obs_s[i], o)
            assert reward_v[i] == r and reward_s[i] == np.float32(r)


# -- item 12: step before reset -------------------------------------------------------------------
@pytest.mark.parametrize("sensor_noise", [True, False])
def test_step_before_reset_raises_reset_needed(face, sensor_noise):
    make, _ = face
    env = make(sensor_noise=sensor_noise)
    with pytest.raises(ResetNeeded, match=r"reset\(\)"):
        env.step(np.zeros((N, D), np.float32))


def test_a_refused_first_reset_still_needs_a_reset(face):
    make, _ = face
    env = make()
    with pytest.raises(InvalidParameterError, match="base_mass"):
        if isinstance(env, FSMMVecEnv):
            env.set_options({"base_mass": -1.0})
            env.reset()
        else:
            env.reset(seed=0, options={"base_mass": -1.0})
    with pytest.raises(ResetNeeded):
        env.step(np.zeros((N, D), np.float32))


def test_a_partial_first_reset_names_the_sub_envs_never_reset():
    env = vector_env()
    env.reset(seed=0, options={"reset_mask": np.array([True, False])})
    with pytest.raises(ResetNeeded, match=r"\[1\]"):
        env.step(np.zeros((N, D), np.float32))
    env.reset(seed=0, options={"reset_mask": np.array([False, True])})
    obs, *_ = env.step(np.zeros((N, D), np.float32))
    assert np.isfinite(obs).all()


# -- item 13: reset mask and seeds ----------------------------------------------------------------
@pytest.mark.parametrize("mask", ["ab", None, np.ones(N + 1, np.bool_), np.array([1, 0]), [True, None],
                                  np.zeros(N, np.bool_)],
                         ids=["str", "None", "too_long", "ints", "object", "all_false"])
def test_a_bad_reset_mask_is_named_and_changes_nothing(mask):
    env = vector_env()
    obs, _ = env.reset(seed=0)
    with pytest.raises(InvalidParameterError, match="reset_mask") as exc:
        env.reset(seed=5, options={"reset_mask": mask})
    assert exc.value.name == "reset_mask"
    assert np.array_equal(env.unwrapped.core.obs, obs)  # nothing was reset


def test_a_valid_reset_mask_resets_only_its_sub_envs():
    env = vector_env()
    first, _ = env.reset(seed=0)
    obs, info = env.reset(seed=5, options={"reset_mask": [False, True]})
    assert np.array_equal(obs[0], first[0]) and not np.array_equal(obs[1], first[1])
    assert info["_params"].tolist() == [False, True]


@pytest.mark.parametrize("seed, name", [(1.5, "seed"), ("1", "seed"), (-1, "seed"), (True, "seed"),
                                        ([1, 2, 3], "seed"), ([1, 1.5], "seed[1]"), ([0, -4], "seed[1]")])
def test_a_bad_vector_seed_is_named(seed, name):
    with pytest.raises(InvalidParameterError) as exc:
        vector_env().reset(seed=seed)
    assert exc.value.name == name


@pytest.mark.parametrize("seed", [1.5, "1", -1, True])
def test_a_bad_sb3_seed_is_named_as_the_single_envs(seed):
    with pytest.raises(InvalidParameterError, match="seed") as sb3:
        sb3_env().seed(seed)
    with pytest.raises(InvalidParameterError, match="seed") as single:
        gym.make("FSMMContact-v0").reset(seed=seed)
    assert str(sb3.value) == str(single.value)


@pytest.mark.parametrize("options, reason", [("x", "dict"), ([{}, 3], "mapping"), ([{}], "one mapping per sub-env")])
def test_bad_sb3_options_are_named_when_set(options, reason):
    env = sb3_env()
    with pytest.raises(InvalidParameterError, match=reason):
        env.set_options(options)
    env.reset()  # the refused options were not kept


# -- item 14: reward weights ------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["force_weight", "vibration_weight", "effort_weight", "contact_loss_weight"])
def test_a_reward_weight_beyond_the_bound_is_named_with_the_bound(face, name):
    make, _ = face
    with pytest.raises(InvalidParameterError, match=f"{name}=1e\\+39: must be <= 1e\\+06") as exc:
        make(**{name: 1e39})
    assert exc.value.name == name


def test_the_largest_reward_weights_keep_the_float32_reward_finite():
    weights = dict.fromkeys(("force_weight", "vibration_weight", "effort_weight", "contact_loss_weight"),
                            MAX_REWARD_WEIGHT)
    env = sb3_env(**weights)
    env.reset()
    rewards = [env.step(np.ones((N, D), np.float32))[1] for _ in range(30)]
    assert all(r.dtype == np.float32 and np.isfinite(r).all() for r in rewards)
    assert min(r.min() for r in rewards) >= -4 * MAX_REWARD_WEIGHT


# -- item 9: num_envs and the work of one call ----------------------------------------------------
@pytest.mark.parametrize("make", [
    lambda n, **kw: gym.make_vec("FSMMContact-v0", num_envs=n, vectorization_mode="vector_entry_point", **kw),
    lambda n, **kw: FSMMVecEnv("FSMMContact-v0", num_envs=n, **kw)], ids=["vector", "sb3"])
def test_num_envs_beyond_the_caps_is_named_before_anything_is_built(make):
    t0 = time.perf_counter()
    with pytest.raises(InvalidParameterError, match=f"num_envs={MAX_SLOTS + 1}: must be <= {MAX_SLOTS}"):
        make(MAX_SLOTS + 1)
    # 1 Hz agent, 1 kHz control, 100 physics steps per tick: 1e5 physics steps per agent step
    slow = {"agent_frequency_hz": 1.0, "physics_timestep_s": 1e-5}
    most = MAX_PHYSICS_STEPS_PER_CALL // 100_000
    with pytest.raises(InvalidParameterError, match=f"at most {most} sub-envs") as exc:
        make(most + 1, **slow)
    assert exc.value.name == "num_envs"
    assert time.perf_counter() - t0 < 5.0  # refused before building thousands of slots
