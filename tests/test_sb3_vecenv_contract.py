"""``FSMMVecEnv`` keeps SB3's ``VecEnv`` contract as ``DummyVecEnv`` of ``gym.make`` envs does (issue 21).

Ports of SB3's own vec-env tests (``tests/test_vec_envs.py``: ``test_vecenv_custom_calls``,
``test_vecenv_terminal_obs``, ``test_vec_seeding``, ``test_vec_deterministic``) to the batched
face, each checked against a ``DummyVecEnv`` of ``gym.make("FSMMContact-v0", **same kwargs)``,
plus ``reset_infos`` and ``set_options`` (next reset only).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401  (registers the ids)
from fsmm_gym.errors import InvalidParameterError, SubEnvAttributeError

pytest.importorskip("stable_baselines3", reason="the SB3 face needs the train extra")
from stable_baselines3.common.monitor import Monitor  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack, VecNormalize  # noqa: E402

from fsmm_gym.envs.sb3 import FSMMVecEnv  # noqa: E402

N = 3
KWARGS = {"sensor_noise": True, "agent_frequency_hz": 50.0}  # noise: the generators matter; 50 Hz: dt is not a default


def both(max_episode_steps: int = 300, **kwargs) -> tuple[FSMMVecEnv, DummyVecEnv]:
    """The batched face and its reference, a DummyVecEnv of N single envs with the same kwargs."""
    kw = {**KWARGS, **kwargs}
    fast = FSMMVecEnv("FSMMContact-v0", num_envs=N, max_episode_steps=max_episode_steps, **kw)
    ref = DummyVecEnv([lambda: gym.make("FSMMContact-v0", max_episode_steps=max_episode_steps, **kw)] * N)
    return fast, ref


def actions(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(-0.3, 0.3, (N, 2)).astype(np.float32)


def assert_same_reset_infos(a: list[dict], b: list[dict]) -> None:
    assert len(a) == len(b) == N
    for x, y in zip(a, b):
        assert x.keys() == y.keys() == {"params", "time_s", "target_force"}
        assert x == y


# -- reset_infos and set_options -----------------------------------------------------------------
def test_reset_infos_are_the_single_envs_at_reset_and_every_autoreset():
    fast, ref = both(max_episode_steps=4)
    assert fast.reset_infos == [{}] * N  # nothing before the first reset, as DummyVecEnv
    for venv in (fast, ref):
        venv.seed(11)
        venv.reset()
    assert_same_reset_infos(fast.reset_infos, ref.reset_infos)
    first = [dict(i["params"]) for i in fast.reset_infos]
    rng = np.random.default_rng(0)
    for t in range(9):  # two autoresets
        a = actions(rng)
        _, _, done_f, _ = fast.step(a)
        _, _, done_r, _ = ref.step(a)
        assert np.array_equal(done_f, done_r)
        assert_same_reset_infos(fast.reset_infos, ref.reset_infos)
    assert all(i["params"] != p for i, p in zip(fast.reset_infos, first))  # new episodes were drawn


def test_set_options_apply_to_the_next_reset_only():
    fast, ref = both(max_episode_steps=3)
    for venv in (fast, ref):
        venv.seed(2)
        venv.set_options({"wall_stiffness": 2e5})
        venv.reset()
    assert [i["params"]["wall_stiffness"] for i in fast.reset_infos] == [2e5] * N
    assert_same_reset_infos(fast.reset_infos, ref.reset_infos)
    for venv in (fast, ref):  # options pending, then an autoreset: it does not use them
        venv.set_options([{"wall_stiffness": 3e5}, {}, {"wall_stiffness": 4e5}])
        for _ in range(3):
            venv.step(np.zeros((N, 2), np.float32))
    assert 3e5 != fast.reset_infos[0]["params"]["wall_stiffness"] != 2e5
    assert_same_reset_infos(fast.reset_infos, ref.reset_infos)
    for venv in (fast, ref):
        venv.reset()  # the pending list, per sub-env
    assert [i["params"]["wall_stiffness"] for i in fast.reset_infos][::2] == [3e5, 4e5]
    assert_same_reset_infos(fast.reset_infos, ref.reset_infos)
    for venv in (fast, ref):
        venv.reset()  # used once
    assert all(i["params"]["wall_stiffness"] not in (2e5, 3e5, 4e5) for i in fast.reset_infos)
    assert_same_reset_infos(fast.reset_infos, ref.reset_infos)


# -- port of test_vecenv_custom_calls --------------------------------------------------------------
@pytest.mark.parametrize("name", ["spec", "dt", "control_dt", "render_mode", "metadata", "residual_scale",
                                  "max_command_force", "controller", "action_space", "observation_space"])
def test_get_attr_answers_as_the_single_envs(name):
    fast, ref = both(render_mode="rgb_array", width=40)
    for indices in (None, 1, [0, 2], [-1]):
        assert fast.get_attr(name, indices) == ref.get_attr(name, indices)
    assert fast.env_method("get_wrapper_attr", name, indices=[0, 2]) == ref.env_method("get_wrapper_attr", name,
                                                                                     indices=[0, 2])


def test_spec_records_the_kwargs_and_the_time_limit():
    fast, ref = both(max_episode_steps=7, residual_scale=5.0)
    spec = fast.get_attr("spec", 0)[0]
    assert spec.id == "FSMMContact-v0" and spec.max_episode_steps == 7
    assert spec.kwargs == {**KWARGS, "residual_scale": 5.0}
    assert spec == ref.get_attr("spec", 0)[0]
    assert fast.get_attr("residual_scale") == [5.0] * N


def test_the_slot_readouts_are_per_sub_env():
    fast, ref = both()
    for venv in (fast, ref):
        venv.seed(4)
        venv.reset()
    assert fast.get_attr("params") == ref.get_attr("params")
    models, datas = fast.get_attr("model"), fast.get_attr("data")
    assert len({id(m) for m in models}) == N and len({id(d) for d in datas}) == N  # one slot each
    assert [type(m) for m in models] == [type(m) for m in ref.get_attr("model")]
    assert fast.get_attr("contact_model", 0) == [fast.core.model]


def test_np_random_is_each_sub_envs_own_generator():
    fast, ref = both()
    before = fast.get_attr("np_random")  # read before any reset: made from entropy, kept by an unseeded reset
    fast.reset()
    assert all(a is b for a, b in zip(before, fast.get_attr("np_random")))
    for venv in (fast, ref):
        venv.seed(8)
        venv.reset()
    assert fast.get_attr("np_random_seed") == ref.get_attr("np_random_seed") == [8, 9, 10]
    # the same state as the single envs' generators (both drew the episode's parameters)
    assert [g.random() for g in fast.get_attr("np_random")] == [g.random() for g in ref.get_attr("np_random")]
    for venv in (fast, ref):  # a replaced generator drives the sub-env's sensor noise from then on
        venv.set_attr("np_random", np.random.default_rng(123), indices=1)
    assert fast.get_attr("np_random_seed", 1) == [-1]
    obs_f, _, _, _ = fast.step(np.zeros((N, 2), np.float32))
    obs_r, _, _, _ = ref.step(np.zeros((N, 2), np.float32))
    assert np.array_equal(obs_f, obs_r)
    with pytest.raises(InvalidParameterError, match="np_random"):
        fast.set_attr("np_random", 5)


def test_set_attr_and_get_attr_per_index_as_sb3_tests_them():
    fast, _ = both()
    for i in range(N):  # a name a single env lacks: kept per sub-env, as on DummyVecEnv's envs
        fast.set_attr("current_step", i, indices=i)
    assert fast.get_attr("current_step") == [0, 1, 2]
    fast.set_attr("current_step", 12, indices=[0, -1])
    assert fast.get_attr("current_step") == [12, 1, 12]
    assert fast.get_attr("current_step", indices=[-1]) == [12]
    assert fast.env_method("has_wrapper_attr", "current_step", indices=[1]) == [True]
    assert fast.has_attr("dt") and not fast.has_attr("no_such_attribute")


@pytest.mark.parametrize("name, reason", [("dt", "fixed when the FSMMVecEnv is made"),
                                          ("sensor_noise", "fixed when the FSMMVecEnv is made"),
                                          ("core", "one batched core"), ("_elapsed", "not a public")])
def test_set_attr_refuses_what_is_fixed_with_a_named_error(name, reason):
    fast, _ = both()
    with pytest.raises(SubEnvAttributeError, match=rf"'{name}': .*{reason}"):
        fast.set_attr(name, 1.0)
    assert fast.get_attr("dt") == [0.02] * N  # unchanged


@pytest.mark.parametrize("name, reason", [("no_such_attribute", "not an attribute of a single FSMMContact-v0"),
                                          ("sensor_noise", r"constructor kwarg.*spec"),
                                          ("core", "read the VecEnv's `core`"), ("record_trace", "no traces")])
def test_get_attr_refuses_what_a_sub_env_cannot_answer(name, reason):
    fast, _ = both()
    with pytest.raises(SubEnvAttributeError, match=rf"'{name}': .*{reason}") as err:
        fast.get_attr(name)
    assert isinstance(err.value, AttributeError) and err.value.name == name  # SB3's has_attr catches it


@pytest.mark.parametrize("name", ["step", "reset", "close", "custom_method", "dt"])
def test_env_method_refuses_what_a_sub_env_does_not_run(name):
    fast, _ = both()
    with pytest.raises(SubEnvAttributeError, match=rf"'{name}'"):
        fast.env_method(name)


def test_env_is_wrapped_answers_as_for_gym_make_envs():
    fast, ref = both()
    for wrapper in (Monitor, gym.wrappers.TimeLimit, gym.wrappers.OrderEnforcing, gym.wrappers.ClipAction):
        assert fast.env_is_wrapped(wrapper) == ref.env_is_wrapped(wrapper)
    assert fast.env_is_wrapped(gym.wrappers.TimeLimit, indices=[0, 2]) == [True, True]
    with pytest.raises(InvalidParameterError, match="wrapper_class"):
        fast.env_is_wrapped("Monitor")


# -- port of test_vecenv_terminal_obs --------------------------------------------------------------
@pytest.mark.parametrize("wrapper", [None, VecNormalize, VecFrameStack])
def test_terminal_observation_and_reset_observation_as_dummy_vec_env(wrapper):
    fast, ref = both(max_episode_steps=5)
    if wrapper is VecFrameStack:
        fast, ref = (VecFrameStack(v, n_stack=2) for v in (fast, ref))
    elif wrapper is VecNormalize:
        fast, ref = (VecNormalize(v) for v in (fast, ref))
    for venv in (fast, ref):
        venv.seed(0)
    obs_f, obs_r = fast.reset(), ref.reset()
    rng = np.random.default_rng(1)
    for step in range(1, 12):
        a = actions(rng)
        obs_f, rew_f, done_f, info_f = fast.step(a)
        obs_r, rew_r, done_r, info_r = ref.step(a)
        assert list(done_f) == [step % 5 == 0] * N == list(done_r)
        np.testing.assert_allclose(obs_f, obs_r, rtol=1e-6)
        np.testing.assert_allclose(rew_f, rew_r, rtol=1e-6)
        for i_f, i_r in zip(info_f, info_r):
            assert ("terminal_observation" in i_f) == bool(done_f[0]) == ("terminal_observation" in i_r)
            if done_f[0]:
                np.testing.assert_allclose(i_f["terminal_observation"], i_r["terminal_observation"], rtol=1e-6)
                assert i_f["TimeLimit.truncated"] and i_r["TimeLimit.truncated"]


# -- ports of test_vec_seeding and test_vec_deterministic ------------------------------------------
def test_seed_without_argument_gives_each_sub_env_its_own_episodes():
    fast, _ = both()
    seeds = fast.seed()
    assert seeds == list(range(seeds[0], seeds[0] + N))
    obs = fast.reset()
    params = [i["params"] for i in fast.reset_infos]
    for i in range(N - 1):
        assert not np.allclose(obs[i], obs[i + 1]) and params[i] != params[i + 1]


def test_same_seed_same_episodes():
    fast, _ = both()
    fast.seed(3)
    obs = fast.reset()
    fast.seed(3)
    assert np.array_equal(fast.reset(), obs)
    one, two = both()[0], both()[0]
    for venv in (one, two):
        venv.seed(0)
    assert np.array_equal(one.reset(), two.reset())
    a = actions(np.random.default_rng(5))
    assert np.array_equal(one.step(a)[0], two.step(a)[0])
    assert one.reset_infos == two.reset_infos
