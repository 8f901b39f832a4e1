"""Tune the adaptive rival (``fsmm_gym.baselines.adaptive``) per task on the gate's training episodes.

The same budget as the gate's fixed law (``configs/gap/grid.yaml``: 20 candidates on its 40
training episodes, seeds 300000+, per task): a grid of 20 settings — ``stiffness_n_per_m`` in
{10, 100, 1000, 2000} N/m × ``bandwidth_hz`` in {0.5, 1, 2, 4, 8} Hz (``damping_ratio`` 0.7,
``forgetting_s`` 0.2 s, the env's ``max_damping_rate`` 1000 N·s/m/s of the entry) — each run on the
training episodes and ranked by the leaderboard's rule (stability rate, then IQM of
``force_error_rel``, then name). Writes every setting's numbers and the choice per task to
``--out`` (JSON, atomically) and prints the ``per_task`` block of
``configs/entries/adaptive_robust_force.yaml``. Usage:
``python scripts/tune_adaptive.py [--tasks ENV_ID ...] [--out results/rivals/adaptive_search.json]``.
"""

from __future__ import annotations

import argparse
import itertools
import time

import numpy as np

import fsmm_gym  # noqa: F401
from fsmm_gym.baselines.adaptive import make
from fsmm_gym.evaluation.aggregate import iqm
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.gap_config import load_gap_config
from fsmm_gym.evaluation.gap_run import episode_specs
from fsmm_gym.evaluation.metrics import episode_metrics
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import GATED_TASKS
from fsmm_gym.io import atomic_write_json

ENTRY = "adaptive_robust_force"
GRID = {"stiffness_n_per_m": [10.0, 100.0, 1000.0, 2000.0], "bandwidth_hz": [0.5, 1.0, 2.0, 4.0, 8.0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=list(GATED_TASKS))
    parser.add_argument("--out", default="results/rivals/adaptive_search.json")
    args = parser.parse_args()
    protocol = load_gap_config("grid").protocol
    episodes = episode_specs("train", protocol.train_seed, protocol.train_episodes)
    entry = load_entry(ENTRY)
    kwargs = entry.env_config()
    settings = [dict(zip(GRID, values)) for values in itertools.product(*GRID.values())]
    shared = entry.policy_kwargs  # the entry's settings but its per_task ones, which this search chooses
    record = {"entry": ENTRY, "grid": GRID, "train_seed": protocol.train_seed,
              "train_episodes": protocol.train_episodes, "tasks": {}}
    started = time.perf_counter()
    for env_id in args.tasks:
        rows = []
        env = entry.make_env(env_id)  # for the policies' observation layout and impedance box
        for setting in settings:
            policy = make(env, **{**shared, **setting})
            metrics = [episode_metrics(trace) for _, trace in lockstep_rollouts(env_id, kwargs, episodes, policy)]
            rows.append({**setting, "stability_rate": float(np.mean([m.stable for m in metrics])),
                         "iqm_force_error_rel": float(iqm(np.array([m.force_error_rel for m in metrics])))})
        env.close()
        best = min(rows, key=lambda r: (-r["stability_rate"], r["iqm_force_error_rel"],
                                        r["stiffness_n_per_m"], r["bandwidth_hz"]))
        record["tasks"][env_id] = {"rows": rows, "chosen": {k: best[k] for k in GRID}}
        print(f"{env_id}: {best}", flush=True)
    record["wall_s"] = time.perf_counter() - started
    atomic_write_json(args.out, record)
    print("per_task:")
    for env_id, task in record["tasks"].items():
        print(f"  {env_id}: {{{', '.join(f'{k}: {v:g}' for k, v in task['chosen'].items())}}}")
    print(f"wall time {record['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
