"""The batched core and its faces: independent of the batch, a native Gymnasium vector env with
NEXT_STEP autoreset, an SB3 VecEnv, named errors. The equalities here are between two runs on one
machine (exact); recorded references are in test_reference_trajectories.py (tolerances off the
recording platform)."""

from __future__ import annotations


import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym
from fsmm_gym.baselines import load_baseline
from fsmm_gym.errors import BatchMismatchError, ControllerMismatchError, InvalidActionError
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import EpisodeSpec



def _episodes(n: int, seed: int = 40, **options) -> list[EpisodeSpec]:
    return [EpisodeSpec("t", "p", i, seed + i, dict(options)) for i in range(n)]


@pytest.mark.parametrize("baseline", ["robust_force_fig4_7", "position_fig4_8"])
def test_an_episode_is_bit_identical_in_any_batch_on_one_machine(baseline):
    """The same episode alone, and third in a batch of five others, gives the same trace."""
    kwargs = {"controller": load_baseline(baseline)}
    policy = _NoisyPolicy()
    episodes = _episodes(5)
    batch = lockstep_rollouts("FSMMContact-v0", kwargs, episodes, policy)
    alone = lockstep_rollouts("FSMMContact-v0", kwargs, episodes[2:3], policy)[0]
    for field in ("contact_force", "base_acceleration", "target_force", "actuator_saturated"):
        assert np.array_equal(getattr(batch[2][1], field), getattr(alone[1], field)), field
    assert batch[2][0] == alone[0]


class _NoisyPolicy:
    """A deterministic policy whose action depends only on each observation row."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float64)
        return np.tanh(np.stack([obs[:, 4] + 0.3 * obs[:, 8], 0.5 * obs[:, 1]], axis=1)).astype(np.float32), state


class _PushPolicy:
    """Always the largest action (drives a 1 g base of the 1-D model to a divergence)."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.ones((np.asarray(observation).shape[0], 1), np.float32), state


@pytest.mark.parametrize("env_id, baseline, options, policy", [
    ("FSMMContact-v0", "robust_force_fig4_7", {}, _NoisyPolicy()),
    ("FSMMContact1D-v0", "force_1d", {"base_mass": 1e-3}, _PushPolicy()),  # diverges
])
def test_lockstep_rollout_is_bit_identical_to_the_single_env_on_one_machine(env_id, baseline, options, policy):
    ep = EpisodeSpec("t", "p", 0, 77, options)
    (params, trace), = lockstep_rollouts(env_id, {"controller": load_baseline(baseline)}, [ep], policy)
    env = gym.make(env_id, controller=load_baseline(baseline), record_trace=True)
    obs, info = env.reset(seed=ep.seed, options=options)
    forces, done, terminated = [], False, False
    while not done:
        action, _ = policy.predict(obs[None, :])
        obs, _, terminated, truncated, step_info = env.step(action[0])
        forces += step_info["trace"]["contact_force"]
        done = terminated or truncated
    assert info["params"] == params and np.array_equal(forces, trace.contact_force)
    assert trace.diverged == terminated == bool(options)


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_vector_env_is_n_single_envs_bit_for_bit_with_next_step_autoreset(env_id):
    n, controller = 3, ("robust_force_fig4_7" if env_id == "FSMMContact-v0" else "robust_force_1d")
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point",
                        controller=load_baseline(controller), max_episode_steps=20)
    assert venv.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    singles = [gym.make(env_id, controller=load_baseline(controller), max_episode_steps=20) for _ in range(n)]
    obs, _ = venv.reset(seed=9)
    assert np.array_equal(obs, np.stack([e.reset(seed=9 + i)[0] for i, e in enumerate(singles)]))
    rng = np.random.default_rng(0)
    for t in range(21):
        actions = rng.uniform(-1, 1, venv.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = venv.step(actions)
        if t < 20:
            for i, env in enumerate(singles):
                o, r, te, tr, inf = env.step(actions[i])
                assert np.array_equal(o, obs[i]) and r == reward[i] and te == terminated[i] and tr == truncated[i]
                assert inf["contact_force"] == info["contact_force"][i] and inf["cost"] == info["cost"][i]
        else:  # the step after truncation resets every sub-env, ignoring the actions
            assert not truncated.any() and not terminated.any() and np.all(reward == 0.0)
            assert np.array_equal(obs, np.stack([e.reset()[0] for e in singles]))


def test_sb3_vec_env_resets_at_once_and_reports_the_terminal_observation():
    from fsmm_gym.envs.sb3 import FSMMVecEnv

    venv = FSMMVecEnv("FSMMContact-v0", num_envs=2, max_episode_steps=5, controller=load_baseline("robust_force_fig4_7"))
    venv.seed(3)
    obs = venv.reset()
    single = gym.make("FSMMContact-v0", controller=load_baseline("robust_force_fig4_7"), max_episode_steps=5)
    o, _ = single.reset(seed=4)
    assert np.array_equal(obs[1], o)
    for t in range(5):
        obs, rewards, dones, infos = venv.step(np.zeros((2, 2), np.float32))
        o, r, _, truncated, _ = single.step(np.zeros(2, np.float32))
        assert rewards[1] == np.float32(r)
    assert dones.all() and truncated and all(i["TimeLimit.truncated"] for i in infos)
    assert np.array_equal(infos[1]["terminal_observation"], o)
    assert not np.array_equal(obs[1], o)  # already the next episode's first observation


def test_ppo_learns_through_the_sb3_vec_env():
    from stable_baselines3 import PPO

    from fsmm_gym.envs.sb3 import FSMMVecEnv

    venv = FSMMVecEnv("FSMMContact-v0", num_envs=4, controller=load_baseline("robust_force_fig4_7"))
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu")
    model.learn(256)
    assert model.num_timesteps == 256


def test_one_controller_object_serves_several_envs():
    """The envs run the controller's law with their own states: sharing the object changes nothing."""
    shared = load_baseline("robust_force_fig4_7")
    a, b = (gym.make("FSMMContact-v0", controller=shared) for _ in range(2))
    c = gym.make("FSMMContact-v0", controller=load_baseline("robust_force_fig4_7"))
    for env in (a, b, c):
        env.reset(seed=5)
    for _ in range(30):
        action = np.full(2, 0.3, np.float32)
        ra, rb, rc = (env.step(action)[1] for env in (a, b, c))
        assert ra == rb == rc


def test_a_controller_that_cannot_run_batched_is_refused():
    class PerTick:
        def bind(self, spec):
            pass

        def reset(self):
            pass

        def command(self, measurement):
            return (0.0, 0.0)

    with pytest.raises(ControllerMismatchError, match="law"):
        gym.make("FSMMContact-v0", controller=PerTick())


def test_mismatched_batches_raise_named_errors():
    venv = gym.make_vec("FSMMContact-v0", num_envs=2, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    with pytest.raises(InvalidActionError):
        venv.step(np.zeros((3, 2), np.float32))
    core = venv.unwrapped.core
    with pytest.raises(BatchMismatchError):
        core.step(np.zeros((1, 2)), [None])


@pytest.mark.parametrize("algo, model", [("sac", "models/sac_robust_force_validated/seed0/model.zip"),
                                         ("ppo", "models/ppo_robust_force/seed0/model.zip")])
def test_mlp_actor_is_batch_invariant_and_is_the_sb3_actor(algo, model):
    from fsmm_gym.evaluation.entries import load_sb3_model, model_path
    from fsmm_gym.evaluation.policies import MLPActor

    env = gym.make("FSMMContact-v0", controller=load_baseline("robust_force_fig4_7"))
    sb3_model = load_sb3_model(algo, model_path(model), env)
    actor = MLPActor.from_sb3(sb3_model)
    obs = np.random.default_rng(0).normal(0.0, 1.0, (64, 9)).astype(np.float32)
    batch = actor.predict(obs)[0]
    assert np.array_equal(batch, np.stack([actor.predict(o)[0] for o in obs]))
    assert np.array_equal(batch[:7], actor.predict(obs[:7])[0])
    np.testing.assert_allclose(batch, sb3_model.predict(obs, deterministic=True)[0], atol=2e-6)


@pytest.mark.parametrize("env_id, controller", [("FSMMContact1D-v0", "force_1d"), ("FSMMContact-v0", None)])
def test_a_runaway_base_ends_the_episode_as_diverged(env_id, controller):
    """A 1 g base thrown around by the actuator's reaction (FSMMContact1D-v0) swung at hundreds of m/s
    unflagged when only the tip velocity was checked; every DOF is checked now."""
    env = gym.make(env_id, controller=load_baseline(controller) if controller else None)
    env.reset(seed=0, options={"base_mass": 1e-3})
    for _ in range(300):
        obs, _, terminated, _, info = env.step(np.ones(env.action_space.shape, np.float32))
        qvel = env.unwrapped.physics.data.qvel
        assert terminated or (np.all(np.abs(qvel) < 50.0) and np.all(np.abs(obs) < 1e4))
        if terminated:
            assert info["diverged"] and info["cost"] == 1.0
            break


def test_a_base_spring_the_timestep_cannot_integrate_diverges_at_once():
    env = gym.make("FSMMContact-v0")
    env.reset(seed=0, options={"base_mass": 1e-3, "base_natural_frequency_hz": 900.0})
    assert env.unwrapped.physics.base_stability_index >= 4.0
    assert env.step(np.zeros(2, np.float32))[2]
    env.reset(seed=0)
    assert env.unwrapped.physics.base_stability_index < 0.01


def test_the_integrated_force_error_observation_is_the_integral_of_the_measured_error():
    env = gym.make("FSMMContact-v0", controller=load_baseline("robust_force_fig4_7"), sensor_noise=False,
                   record_trace=True, force_error_integral_observation=True)
    obs, _ = env.reset(seed=2)
    assert obs.shape == (10,) and obs[-1] == 0.0
    errors = []
    for _ in range(150):
        obs, *_, info = env.step(np.zeros(2, np.float32))
        trace = info["trace"]
        errors += [(t - f) / 50.0 for t, f in zip(trace["target_force"], trace["contact_force"])]
    expected = np.clip(np.cumsum(errors) * env.unwrapped.control_dt, -2.0, 2.0)[-1]  # noise off: F/T = true force
    assert obs[-1] == pytest.approx(expected, rel=1e-5, abs=1e-6)  # float32 observation


class _TaskEntryPolicy:
    """A deterministic policy that reads the task's own observation entry (the last one)."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float64)
        return np.tanh(np.stack([3.0 * obs[:, -1] + 0.3 * obs[:, 4], 0.5 * obs[:, 1]], axis=1)).astype(np.float32), state


@pytest.mark.parametrize("env_id", ["FSMMForceTracking-v0", "FSMMSurfaceFollow-v0"])
def test_an_episode_does_not_depend_on_how_many_ticks_its_batch_evaluates_its_schedules_for(env_id):
    """A batch of one evaluates the task's schedules and observation entries for 3,200 ticks at a
    time, a batch of 40 for 640 (``schedule_ticks``): the same episode gives the same bits."""
    from fsmm_gym.batch.schedules import schedule_ticks

    assert schedule_ticks(1) > schedule_ticks(40)
    kwargs, policy = {"controller": load_baseline("robust_force_fig4_7")}, _TaskEntryPolicy()
    episodes = _episodes(40, seed=11)
    batch = lockstep_rollouts(env_id, kwargs, episodes, policy)
    alone = lockstep_rollouts(env_id, kwargs, episodes[2:3], policy)[0]
    for field in ("contact_force", "base_acceleration", "target_force", "actuator_saturated"):
        assert np.array_equal(getattr(batch[2][1], field), getattr(alone[1], field)), field
    assert batch[2][0] == alone[0]


def test_the_task_observation_entry_after_each_step_is_the_task_s_own_value_at_that_time():
    """The core serves the force-tracking preview from rows it evaluated with the schedules; each
    one equals ``observation()`` called on its own at the step's end time (autoresets included)."""
    env = gym.make("FSMMForceTracking-v0", controller=load_baseline("robust_force_fig4_7"), max_episode_steps=150)
    core, rng = env.unwrapped.core, np.random.default_rng(3)
    env.reset(seed=5)
    for _ in range(400):
        obs, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        time_s = np.array([[core.ticks[0] * core.timing.control_dt]])
        expected = core.task.observation(time_s, {k: v[:1] for k, v in core.rows.schedule_params.items()})
        assert obs[-1] == np.float32(expected[0, 0])
        if terminated or truncated:
            env.reset()
