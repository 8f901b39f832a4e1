"""Training throughput of SB3 on the FSMM rig: one env (as ``fsmm train`` with ``n_envs: 1``) against
the batched core's VecEnv (``n_envs: 8``), for PPO and SAC, in one run.

Each case builds the training env as ``fsmm train`` does (``fsmm_gym.agents.envs``: Monitor and
episode statistics included), warms up, and times ``model.learn`` over ``--steps`` env steps
(median of ``--repeats``). PPO uses ``configs/agents/ppo.yaml`` (one env) and ``ppo_vec.yaml``
(8 envs, minibatches of 512); SAC uses ``sac.yaml`` and ``sac_vec.yaml`` (same update-to-data
ratio). Issue 8's target: PPO through the vector env >= 3x the one-env steps/s.

The vector configs step their 8 sub-envs with ``env_threads`` threads (``FSMMVecEnv(num_threads=)``);
``steps_per_s(..., env_threads=1)`` times the same config on one thread.

``bound_steps_per_s`` is what no env-side work can pass: SB3's ``learn`` on a VecEnv of the same
spaces whose step costs nothing, plus the physics alone (each transition's ``mj_step`` calls at the
compiled, timer-free step's speed, shared by the env's threads: timed in as many processes at once
and divided by their number), timed in turn with the training env in one process;
``bench/training_pairs.py --bound`` sets it beside the before/after pairs.

Usage: ``python bench/training_throughput.py [--steps 8192] [--repeats 3] [--json out.json]``
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

import gymnasium as gym
import numpy as np
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.vec_env import VecEnv

from fsmm_gym.agents.config import load_agent_config, sb3_class
from fsmm_gym.agents.envs import make_env, make_vec_env
from fsmm_gym.config import config_path
from fsmm_gym.evaluation.work import parallel_compiled_mj_step_s

BASELINE = "robust_force_fig4_7"


class FreeVecEnv(VecEnv):
    """A VecEnv with ``like``'s spaces whose step costs nothing: its first observation again, zero
    reward, and every sub-env's episode ending after ``episode_steps`` steps (SB3's bootstrap of a
    truncated episode included)."""

    def __init__(self, like: VecEnv, episode_steps: int) -> None:
        super().__init__(like.num_envs, like.observation_space, like.action_space)
        self._obs = like.reset()
        self._episode_steps, self._elapsed = episode_steps, 0

    def reset(self):
        self._elapsed = 0
        return self._obs.copy()

    def step_async(self, actions) -> None:
        """Nothing to hand over: every step is the same."""

    def step_wait(self):
        self._elapsed += 1
        done = self._elapsed % self._episode_steps == 0
        infos = [{"terminal_observation": o, "TimeLimit.truncated": True} if done else {} for o in self._obs]
        return self._obs.copy(), np.zeros(self.num_envs, np.float32), np.full(self.num_envs, done), infos

    def close(self) -> None:
        """Nothing to free: the env holds only its first observation."""

    def get_attr(self, attr_name, indices=None):
        return [None] * self.num_envs

    def set_attr(self, attr_name, value, indices=None) -> None:
        """Ignored: the free env has no sub-env attributes."""

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return [None] * self.num_envs

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * self.num_envs


def _timed_model(model, steps: int):
    """``model`` without log output, warmed up; and a function timing one ``learn(steps)`` (steps/s)."""
    model.set_logger(Logger(None, []))  # no output: without it every learn() makes an empty /tmp/SB3-<time> folder
    model.learn(min(steps, 2048))

    def rate() -> float:
        t0 = time.perf_counter()
        model.learn(steps, reset_num_timesteps=False)
        return steps / (time.perf_counter() - t0)

    return rate


def _training_env(cfg):
    return (make_env(cfg.env_id, BASELINE, cfg.env_kwargs) if cfg.n_envs == 1
            else make_vec_env(cfg.env_id, BASELINE, cfg.env_kwargs, cfg.n_envs, num_threads=cfg.env_threads))


def bound_steps_per_s(config: str, algo: str, steps: int, repeats: int) -> dict[str, float]:
    """What no env-side work can pass for a vector config, measured in one process: the training env
    (``steps_per_s``) and SB3 on ``FreeVecEnv`` timed in turn, ``repeats`` times each (medians), and
    each transition's physics alone at the compiled, timer-free ``mj_step``. ``headroom`` is the
    training env's time over the free env's plus the physics: the most that any env-side change could
    still gain; ``bound_steps_per_s`` is the free env's rate with the physics added."""
    cfg = load_agent_config(config_path("agents", config), algo)
    if cfg.n_envs < 2:
        raise SystemExit(f"{config} trains one env; the bound is for a vector config (n_envs >= 2)")
    cfg.apply_torch_settings()
    env = _training_env(cfg)
    timing = env.unwrapped.core.timing
    real = _timed_model(sb3_class(algo)(cfg.policy, env, seed=0, device="cpu", **cfg.sb3_kwargs()), steps)
    free_env = FreeVecEnv(env, gym.spec(cfg.env_id).max_episode_steps)
    free = _timed_model(sb3_class(algo)(cfg.policy, free_env, seed=0, device="cpu", **cfg.sb3_kwargs()), steps)
    real_rates, free_rates = [], []
    for _ in range(repeats):
        real_rates.append(real())
        free_rates.append(free())
    core = env.unwrapped.core
    xml, threads = core.physics[0].model_xml(), core.num_threads  # the training env's own model and threads
    env.close()
    physics_s = timing.ticks_per_step * timing.substeps * parallel_compiled_mj_step_s(xml, threads) / threads
    real_rate, free_rate = statistics.median(real_rates), statistics.median(free_rates)
    bound = 1.0 / (1.0 / free_rate + physics_s)
    return {"steps_per_s": real_rate, "free_env_steps_per_s": free_rate, "physics_s_per_step": physics_s,
            "bound_steps_per_s": bound, "headroom": bound / real_rate}


def steps_per_s(config: str, algo: str, steps: int, repeats: int, env_threads: int | None = None) -> float:
    """Median steps/s of ``repeats`` timed ``learn(steps)`` calls of ``config`` (with ``env_threads``
    instead of the config's own, where given)."""
    cfg = load_agent_config(config_path("agents", config), algo)
    if env_threads is not None:
        cfg = dataclasses.replace(cfg, env_threads=env_threads)
    cfg.apply_torch_settings()
    env = _training_env(cfg)
    kwargs = cfg.sb3_kwargs()
    if algo == "sac":
        kwargs["learning_starts"] = 0
    rate = _timed_model(sb3_class(algo)(cfg.policy, env, seed=0, device="cpu", **kwargs), steps)
    rates = [rate() for _ in range(repeats)]
    env.close()
    return statistics.median(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=8192, help="env steps per timed learn call (default 8192)")
    parser.add_argument("--repeats", type=int, default=3, help="timed repeats; medians are reported (default 3)")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    args = parser.parse_args()
    results = {}
    for algo in ("ppo", "sac"):
        steps = args.steps if algo == "ppo" else args.steps // 4
        one = steps_per_s(f"{algo}.yaml", algo, steps, args.repeats)
        vec = steps_per_s(f"{algo}_vec.yaml", algo, steps, args.repeats)
        results[algo] = {"one_env_steps_per_s": one, "vec_env_steps_per_s": vec, "speedup": vec / one}
        print(f"{algo.upper()}: one env {one:8.0f} steps/s | 8 envs in the batched core {vec:8.0f} steps/s "
              f"| x{vec / one:.2f}")
    if args.json:
        from fsmm_gym.io import atomic_write_json

        atomic_write_json(args.json, results)


if __name__ == "__main__":
    main()
