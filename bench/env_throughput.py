"""Throughput of the FSMM envs, measured against raw ``mujoco.mj_step`` in the same run.

For each env id: agent steps/s, real-time factor (simulated s per wall s), and the ratio of
the time of ``env.step`` to the time of the raw ``mj_step`` calls it contains (same model,
same number of physics steps). Gymnasium's Reacher-v5 is timed as a peer. Every figure is
the median of ``--repeats`` runs (the machine is noisy).

Usage: ``python bench/env_throughput.py [--steps 2000] [--repeats 7] [--json out.json]``
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import gymnasium as gym
import mujoco
import fsmm_gym


def time_env_steps(env: gym.Env, n_steps: int, seed: int = 0) -> float:
    """Seconds per env.step with random actions (resets excluded from the timing)."""
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(n_steps)]
    elapsed = 0.0
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            elapsed += time.perf_counter() - t0
            env.reset()
            t0 = time.perf_counter()
    elapsed += time.perf_counter() - t0
    return elapsed / n_steps


def time_raw_mj_step(model: mujoco.MjModel, n_calls: int) -> float:
    """Seconds per raw mujoco.mj_step from a Python loop on a fresh MjData."""
    data = mujoco.MjData(model)
    t0 = time.perf_counter()
    for _ in range(n_calls):
        mujoco.mj_step(model, data)
    return (time.perf_counter() - t0) / n_calls


def bench_fsmm(env_id: str, n_steps: int, repeats: int) -> dict[str, float]:
    env = gym.make(env_id).unwrapped
    physics_per_step = env.ticks_per_step * env.substeps
    step_s, raw_s = [], []
    for r in range(repeats):
        step_s.append(time_env_steps(env, n_steps, seed=r))
        raw_s.append(time_raw_mj_step(env.physics.model, n_steps * physics_per_step))
    step, raw = statistics.median(step_s), statistics.median(raw_s)
    ratios = [s / (physics_per_step * q) for s, q in zip(step_s, raw_s)]
    return {
        "steps_per_s": 1.0 / step,
        "real_time_factor": env.dt / step,
        "step_to_mj_step_ratio": statistics.median(ratios),
        "mj_step_us": raw * 1e6,
        "physics_steps_per_env_step": physics_per_step,
    }


def bench_reacher(n_steps: int, repeats: int) -> dict[str, float]:
    """Gymnasium's Reacher-v5 as a peer: steps/s and its own step-to-mj_step ratio."""
    env = gym.make("Reacher-v5").unwrapped
    step_s = [time_env_steps(env, n_steps, seed=r) for r in range(repeats)]
    raw_s = [time_raw_mj_step(env.model, n_steps * env.frame_skip) for _ in range(repeats)]
    ratios = [s / (env.frame_skip * q) for s, q in zip(step_s, raw_s)]
    return {
        "steps_per_s": 1.0 / statistics.median(step_s),
        "real_time_factor": env.dt / statistics.median(step_s),
        "step_to_mj_step_ratio": statistics.median(ratios),
        "mj_step_us": statistics.median(raw_s) * 1e6,
        "physics_steps_per_env_step": env.frame_skip,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="env steps per repeat (default 2000)")
    parser.add_argument("--repeats", type=int, default=7, help="repeats; medians are reported (default 7)")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    args = parser.parse_args()
    results = {env_id: bench_fsmm(env_id, args.steps, args.repeats) for env_id in fsmm_gym.ENV_IDS}
    results["Reacher-v5"] = bench_reacher(args.steps * 5, args.repeats)
    print(f"{'env':<18}{'steps/s':>10}{'RTF':>8}{'step/mj_step':>14}{'mj_step us':>12}{'mj_steps/step':>15}")
    for env_id, r in results.items():
        print(f"{env_id:<18}{r['steps_per_s']:>10.0f}{r['real_time_factor']:>8.1f}"
              f"{r['step_to_mj_step_ratio']:>14.2f}{r['mj_step_us']:>12.2f}{r['physics_steps_per_env_step']:>15d}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=2)


if __name__ == "__main__":
    main()
