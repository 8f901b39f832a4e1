"""Tune an analytical rival entry per task on the adaptation-gap gate's training episodes.

The searches are ``configs/rivals/search.yaml``: per entry a grid of 20 settings of its
``policy_kwargs`` (the budget of the gate's fixed law: 20 candidates on its 40 training episodes,
seeds 300000+, per task). Each setting runs on a task's training episodes with the entry as it
runs there (``Entry.for_task``: its per-task base law) and is ranked by the leaderboard's rule
(stability rate, then IQM of ``force_error_rel``, then the setting's values). Writes every
setting's numbers and the choice per task to the search's ``out`` (JSON, atomically) and prints
the ``per_task`` block of the entry's config (configs/entries/<entry>.yaml). Usage:
``python scripts/tune_rival.py --entry adaptive_robust_force [--tasks ENV_ID ...] [--out PATH]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import time

import numpy as np
import yaml

import fsmm_gym  # noqa: F401
from fsmm_gym.config import config_path
from fsmm_gym.evaluation.aggregate import iqm
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.gap_config import load_gap_config
from fsmm_gym.evaluation.gap_run import episode_specs
from fsmm_gym.evaluation.metrics import episode_metrics
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import GATED_TASKS
from fsmm_gym.io import atomic_write_json


def main() -> None:
    searches = yaml.safe_load(config_path("rivals", "search.yaml").read_text())
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--entry", required=True, choices=sorted(searches))
    parser.add_argument("--tasks", nargs="+", default=list(GATED_TASKS))
    parser.add_argument("--out", help="the search's record (default: its out in configs/rivals/search.yaml)")
    args = parser.parse_args()
    search = searches[args.entry]
    grid = search["grid"]
    protocol = load_gap_config("grid").protocol
    episodes = episode_specs("train", protocol.train_seed, protocol.train_episodes)
    entry = load_entry(args.entry)
    settings = [dict(zip(grid, values)) for values in itertools.product(*grid.values())]
    record = {"entry": args.entry, "grid": grid, "train_seed": protocol.train_seed,
              "train_episodes": protocol.train_episodes, "tasks": {}}
    started = time.perf_counter()
    for env_id in args.tasks:
        task_entry = entry.for_task(env_id)  # its base law on this task; the search sets the grid's kwargs
        kwargs = task_entry.env_config()
        env = task_entry.make_env(env_id)  # for the policies' observation layout and action scale
        rows = []
        for setting in settings:
            member = dataclasses.replace(task_entry, policy_kwargs={**task_entry.policy_kwargs, **setting})
            policy = member.make_policy(env, "single")
            metrics = [episode_metrics(trace) for _, trace in lockstep_rollouts(env_id, kwargs, episodes, policy)]
            rows.append({**setting, "stability_rate": float(np.mean([m.stable for m in metrics])),
                         "iqm_force_error_rel": float(iqm(np.array([m.force_error_rel for m in metrics])))})
        env.close()
        best = min(rows, key=lambda r: (-r["stability_rate"], r["iqm_force_error_rel"], *(r[k] for k in grid)))
        record["tasks"][env_id] = {"base": task_entry.baseline, "rows": rows, "chosen": {k: best[k] for k in grid}}
        print(f"{env_id}: {best}", flush=True)
    record["wall_s"] = time.perf_counter() - started
    atomic_write_json(args.out or search["out"], record)
    print("per_task:")
    for env_id, task in record["tasks"].items():
        print(f"  {env_id}: {{policy_kwargs: {{{', '.join(f'{k}: {v:g}' for k, v in task['chosen'].items())}}}}}")
    print(f"wall time {record['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
