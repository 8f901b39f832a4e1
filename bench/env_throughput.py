"""Throughput of the FSMM envs, measured against raw ``mujoco.mj_step`` in the same run.

For each case: agent steps/s (per sub-env step for vector envs), real-time factor, and the
ratio of the time of one env step to the time of the raw ``mj_step`` calls it contains (same
model, same number of physics steps, a Python loop of ``mujoco.mj_step`` on a fresh
``MjData``, timed right after the env in every repeat). Cases:

* ``FSMMContact-v0`` single env, with the ``robust_force_fig4_7`` inner controller (zero residual,
  as the leaderboard runs a baseline; and uniform random residuals in [-1, 1], what an agent
  produces, in which the arm moves enough for the law to re-evaluate its task-space inertia about
  twice per step) and without a controller (random actions);
* ``FSMMContact1D-v0`` single env;
* ``FSMMContact-v0`` native vector env (``gym.make_vec(..., vectorization_mode="vector_entry_point")``),
  N = 64, robust_force_fig4_7 (zero and random residuals), and with random residuals on two
  threads (``num_threads=2``, where numba has two: the sub-envs shared among the cores, so the
  ratio to one core's ``mj_step`` can fall below 1);
* Gymnasium's Reacher-v5 as a peer: single, and ``SyncVectorEnv`` with N = 64.

A second floor is timed beside it: ``mj_step`` called from compiled code with MuJoCo's profiling
timers paused, as the batched core calls it (``fsmm_gym.sim.native.MujocoTimersPaused``: the Python
bindings' timer callback reads the clock about thirty times a step, a third of this model's step);
the ratio to it (``step/floor``) is what the env adds to the physics it cannot skip. The issue's
ratio is the first one, against ``mujoco.mj_step`` as a user calls it from Python.

Every figure is the median of ``--repeats`` runs (the machine is noisy). Targets of issue 17:
single env with random residuals ratio <= 2.0 (aim 1.3), with a zero residual <= 1.5; vector env
N = 64 with random residuals <= 1.3 (aim 1.1).

Usage: ``python bench/env_throughput.py [--steps 2000] [--repeats 5] [--json out.json]``
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import mujoco
import numpy as np

import fsmm_gym
from fsmm_gym.baselines import load_baseline
from fsmm_gym.batch.core import available_threads

VECTOR_N = 64


def time_env_steps(env, n_steps: int, seed: int = 0, amplitude: float = 1.0) -> float:
    """Seconds per ``step`` call with uniform random actions in ``[-amplitude, amplitude]`` (resets and
    autoresets included as they come)."""
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions = (amplitude * rng.uniform(-1, 1, (n_steps, *env.action_space.shape))).astype(np.float32)
    vector = isinstance(env, gym.vector.VectorEnv)
    t0 = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if not vector and (terminated or truncated):
            env.reset()
    return (time.perf_counter() - t0) / n_steps


def time_raw_mj_step(model: mujoco.MjModel, n_calls: int) -> float:
    """Seconds per raw mujoco.mj_step from a Python loop on a fresh MjData."""
    data = mujoco.MjData(model)
    t0 = time.perf_counter()
    for _ in range(n_calls):
        mujoco.mj_step(model, data)
    return (time.perf_counter() - t0) / n_calls


def time_compiled_floor(model: mujoco.MjModel, n_calls: int) -> float:
    """Seconds per ``mj_step`` from compiled code with MuJoCo's timers paused (the batched core's way)."""
    from fsmm_gym.sim.native import MJ_STEP, MujocoTimersPaused
    from fsmm_gym.sim.physics import raw_steps

    data = mujoco.MjData(model)
    with MujocoTimersPaused():
        raw_steps(MJ_STEP, model._address, data._address, 10)
        t0 = time.perf_counter()
        raw_steps(MJ_STEP, model._address, data._address, n_calls)
        return (time.perf_counter() - t0) / n_calls


def bench(make_env, model_of, physics_per_step: int, agent_dt: float, n_sub: int, n_steps: int,
          repeats: int, amplitude: float = 1.0) -> dict[str, float]:
    """Median figures of an env: per sub-env step time against raw mj_step in the same repeat."""
    env = make_env()
    model = model_of(env)
    step_s, raw_s, floor_s = [], [], []
    for r in range(repeats):
        step_s.append(time_env_steps(env, n_steps, seed=r, amplitude=amplitude) / n_sub)
        raw_s.append(time_raw_mj_step(model, min(n_steps * physics_per_step, 200_000)))
        floor_s.append(time_compiled_floor(model, min(n_steps * physics_per_step, 200_000)))
    env.close()
    ratios = [s / (physics_per_step * q) for s, q in zip(step_s, raw_s)]
    floor_ratios = [s / (physics_per_step * q) for s, q in zip(step_s, floor_s)]
    step = statistics.median(step_s)
    return {"steps_per_s": 1.0 / step, "real_time_factor": agent_dt / step,
            "step_to_mj_step_ratio": statistics.median(ratios), "mj_step_us": statistics.median(raw_s) * 1e6,
            "step_to_floor_ratio": statistics.median(floor_ratios), "floor_mj_step_us": statistics.median(floor_s) * 1e6,
            "physics_steps_per_env_step": physics_per_step, "num_envs": n_sub}


def fsmm_case(env_id: str, baseline: str | None, n: int, n_steps: int, repeats: int,
              amplitude: float = 1.0, num_threads: int = 1) -> dict[str, float]:
    kwargs = {"controller": load_baseline(baseline)} if baseline else {}
    if num_threads > 1:
        kwargs["num_threads"] = num_threads
    probe = gym.make(env_id).unwrapped
    per_step, agent_dt = probe.ticks_per_step * probe.substeps, probe.dt
    if n == 1:
        return bench(lambda: gym.make(env_id, **kwargs), lambda e: e.unwrapped.model, per_step, agent_dt, 1,
                     n_steps, repeats, amplitude)
    return bench(lambda: gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs),
                 lambda e: e.unwrapped.core.physics[0].model, per_step, agent_dt, n, max(n_steps // n * 4, 50), repeats,
                 amplitude)


def reacher_case(n: int, n_steps: int, repeats: int) -> dict[str, float]:
    probe = gym.make("Reacher-v5").unwrapped
    if n == 1:
        return bench(lambda: gym.make("Reacher-v5"), lambda e: e.unwrapped.model, probe.frame_skip, probe.dt, 1,
                     n_steps, repeats)
    return bench(lambda: gym.make_vec("Reacher-v5", num_envs=n, vectorization_mode="sync"),
                 lambda e: e.envs[0].unwrapped.model, probe.frame_skip, probe.dt, n, max(n_steps // n * 4, 50), repeats)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="env steps per repeat (default 2000)")
    parser.add_argument("--repeats", type=int, default=5, help="repeats; medians are reported (default 5)")
    parser.add_argument("--json", help="also write the figures to this JSON file")
    args = parser.parse_args()
    n, r = args.steps, args.repeats
    fsmm_case("FSMMContact-v0", "robust_force_fig4_7", 1, 200, 1)  # compile / load the kernels first
    results = {
        "FSMMContact-v0 + robust_force_fig4_7, zero residual": fsmm_case(
            "FSMMContact-v0", "robust_force_fig4_7", 1, n, r, 0.0),
        "FSMMContact-v0 + robust_force_fig4_7, random residual": fsmm_case(
            "FSMMContact-v0", "robust_force_fig4_7", 1, n, r),
        "FSMMContact-v0 (no controller), random action": fsmm_case("FSMMContact-v0", None, 1, n, r),
        "FSMMContact1D-v0 + robust_force_1d, random residual": fsmm_case(
            "FSMMContact1D-v0", "robust_force_1d", 1, n, r),
        f"FSMMContact-v0 vector N={VECTOR_N} + robust_force_fig4_7, zero residual": fsmm_case(
            "FSMMContact-v0", "robust_force_fig4_7", VECTOR_N, n, r, 0.0),
        f"FSMMContact-v0 vector N={VECTOR_N} + robust_force_fig4_7, random residual": fsmm_case(
            "FSMMContact-v0", "robust_force_fig4_7", VECTOR_N, n, r),
        **({f"FSMMContact-v0 vector N={VECTOR_N} + robust_force_fig4_7, random residual, 2 threads": fsmm_case(
            "FSMMContact-v0", "robust_force_fig4_7", VECTOR_N, n, r, num_threads=2)} if available_threads() >= 2 else {}),
        "Reacher-v5 (peer)": reacher_case(1, n * 5, r),
        f"Reacher-v5 sync vector N={VECTOR_N} (peer)": reacher_case(VECTOR_N, n * 5, r),
    }
    print(f"{'case':<80}{'steps/s':>10}{'RTF':>8}{'step/mj_step':>14}{'mj_step us':>12}{'step/floor':>12}"
          f"{'floor us':>10}{'mj_steps/step':>15}")
    for name, x in results.items():
        print(f"{name:<80}{x['steps_per_s']:>10.0f}{x['real_time_factor']:>8.1f}"
              f"{x['step_to_mj_step_ratio']:>14.2f}{x['mj_step_us']:>12.2f}{x['step_to_floor_ratio']:>12.2f}"
              f"{x['floor_mj_step_us']:>10.2f}{x['physics_steps_per_env_step']:>15d}")
    if args.json:
        from fsmm_gym.io import atomic_write_json

        atomic_write_json(args.json, {"mujoco": mujoco.__version__, "fsmm_gym": fsmm_gym.__version__, **results})


if __name__ == "__main__":
    main()
