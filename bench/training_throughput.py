"""Training throughput of SB3 on the FSMM rig: one env (as ``fsmm train`` with ``n_envs: 1``) against
the batched core's VecEnv (``n_envs: 8``), for PPO and SAC, in one run.

Each case builds the training env as ``fsmm train`` does (``fsmm_gym.agents.envs``: Monitor and
episode statistics included), warms up, and times ``model.learn`` over ``--steps`` env steps
(median of ``--repeats``). PPO uses ``configs/agents/ppo.yaml`` (one env) and ``ppo_vec.yaml``
(8 envs, minibatches of 512); SAC uses ``sac.yaml`` and ``sac_vec.yaml`` (same update-to-data
ratio). Issue 8's target: PPO through the vector env >= 3x the one-env steps/s.

Usage: ``python bench/training_throughput.py [--steps 8192] [--repeats 3] [--json out.json]``
"""

from __future__ import annotations

import argparse
import statistics
import time

from stable_baselines3.common.logger import Logger

from fsmm_gym.agents.config import load_agent_config, sb3_class
from fsmm_gym.agents.envs import make_env, make_vec_env
from fsmm_gym.config import config_path

BASELINE = "robust_force_fig4_7"


def steps_per_s(config: str, algo: str, steps: int, repeats: int) -> float:
    cfg = load_agent_config(config_path("agents", config), algo)
    cfg.apply_torch_settings()
    env = (make_env(cfg.env_id, BASELINE, cfg.env_kwargs) if cfg.n_envs == 1
           else make_vec_env(cfg.env_id, BASELINE, cfg.env_kwargs, cfg.n_envs))
    kwargs = cfg.sb3_kwargs()
    if algo == "sac":
        kwargs["learning_starts"] = 0
    model = sb3_class(algo)(cfg.policy, env, seed=0, device="cpu", **kwargs)
    model.set_logger(Logger(None, []))  # no output: without it every learn() makes an empty /tmp/SB3-<time> folder
    model.learn(min(steps, 2048))
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        model.learn(steps, reset_num_timesteps=False)
        rates.append(steps / (time.perf_counter() - t0))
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
