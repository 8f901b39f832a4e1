"""Tune an analytical rival entry per task on the adaptation-gap gate's training episodes.

The searches are ``configs/rivals/search.yaml`` (``fsmm_gym.evaluation.rival_search``): 20 settings per
entry (the budget of the gate's fixed law: 20 candidates on its 40 training episodes, seeds 300000+,
per task), each run on a task's training episodes and ranked by the leaderboard's rule (stability
rate, then IQM of ``force_error_rel``, then the setting's values).

* A policy search (an entry's ``policy_kwargs``) runs the entry as it runs on the task
  (``Entry.for_task``: its per-task base law) and prints the ``per_task`` block of its config.
* A law search (``base`` law, ``fsmm_gym.baselines.retune`` axes) checks every setting with the
  sampled model first (predicted unstable: not run, last), runs the rest with a zero residual in
  worker processes (episodes cached under ``--cache``, so an interrupted search resumes), and with
  ``--write`` writes ``configs/baselines/<entry>_<task>.yaml`` and ``configs/entries/<entry>.yaml``.

Writes every setting's numbers and the choice per task to the search's ``out`` (JSON, atomically).
Usage: ``python scripts/tune_rival.py --entry NAME [--tasks ENV_ID ...] [--out PATH] [--write]``.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

import fsmm_gym  # noqa: F401
from fsmm_gym import identity
from fsmm_gym.config import config_path
from fsmm_gym.evaluation.aggregate import iqm
from fsmm_gym.evaluation.gap_cli import default_tasks
from fsmm_gym.evaluation.gap_config import load_gap_config
from fsmm_gym.evaluation.gap_run import Arm, Job, episode_specs, run_jobs
from fsmm_gym.evaluation.metrics import episode_metrics
from fsmm_gym.evaluation.rival_search import (LawSetting, RivalSearch, controller_name, law_settings, load_searches,
                                              rank_key, tuned_entry_yaml, tuned_law_yaml)
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import task_slug
from fsmm_gym.io import atomic_write_json, atomic_write_text

SCRIPT = "scripts/tune_rival.py"
FAMILIES = {"robust_position_based": "robust position-based law", "acceleration_feedback":
            "force-based law with base-acceleration feedback D(s)", "robust_force_based": "robust force-based law"}


def summary(stable: list[bool], errors: list[float]) -> dict[str, float]:
    return {"stability_rate": float(np.mean(stable)), "iqm_force_error_rel": float(iqm(np.array(errors)))}


def policy_search(search: RivalSearch, tasks: list[str], episodes) -> dict:
    from fsmm_gym.evaluation.entries import load_entry

    entry, out = load_entry(search.entry), {}
    for env_id in tasks:
        task_entry = entry.for_task(env_id)  # its base law on this task; the search sets the grid's kwargs
        kwargs = task_entry.env_config()
        env = task_entry.make_env(env_id)  # for the policies' observation layout and action scale
        rows = []
        for setting in search.settings():
            member = dataclasses.replace(task_entry, policy_kwargs={**task_entry.policy_kwargs, **setting})
            policy = member.make_policy(env, "single")
            metrics = [episode_metrics(trace) for _, trace in lockstep_rollouts(env_id, kwargs, episodes, policy)]
            rows.append({**setting, **summary([m.stable for m in metrics], [m.force_error_rel for m in metrics])})
        env.close()
        best = min(rows, key=lambda r: rank_key(r, search.grid))
        out[env_id] = {"base": task_entry.baseline, "rows": rows, "chosen": {k: best[k] for k in search.grid}}
        print(f"{env_id}: {best}", flush=True)
    return out


def law_search(search: RivalSearch, settings: list[LawSetting], tasks: list[str], episodes, cache: str,
               workers: int) -> tuple[dict, list]:
    runnable = [s for s in settings if s.predicted_stable]
    jobs = [Job(env_id, Arm(s.name, law=s.law.parameters(), controller=controller_name(s.law)), episodes)
            for env_id in tasks for s in runnable]
    records = iter(run_jobs(jobs, cache, workers=workers, desc=f"{search.entry} episodes"))
    out = {}
    for env_id in tasks:
        rows = []
        for s in settings:
            row = {"name": s.name, **s.setting, "predicted_stable": s.predicted_stable}
            if s.predicted_stable:
                recs = next(records)
                row.update(summary([r["stable"] for r in recs], [r["force_error_rel"] for r in recs]))
            else:
                row.update({"stability_rate": 0.0, "iqm_force_error_rel": float("inf")})
            rows.append(row)
        best = min(rows, key=lambda r: rank_key(r, search.grid))
        out[env_id] = {"base": search.base, "rows": rows, "chosen": {k: best[k] for k in search.grid},
                       "chosen_name": best["name"]}
        print(f"{env_id}: {best}", flush=True)
    stability = [{"name": s.name, "predicted_stable": s.predicted_stable,
                  "unstable_ranges_n_per_m": s.unstable_ranges_n_per_m} for s in settings]
    return out, stability


def write_configs(search: RivalSearch, settings: list[LawSetting], record: dict, out_path: str) -> None:
    laws = {s.name: s.law for s in settings}
    names = {}
    for env_id, task in record["tasks"].items():
        law, row = laws[task["chosen_name"]], next(r for r in task["rows"] if r["name"] == task["chosen_name"])
        name = f"{search.entry}_{task_slug(env_id)}"
        family = FAMILIES[controller_name(law)]
        atomic_write_text(config_path("baselines", f"{name}.yaml"),
                          tuned_law_yaml(law, env_id, task["chosen_name"], row, SCRIPT, out_path, family))
        names[env_id] = name
    header = [f"Issue 19's tuned row of a law family ({FAMILIES[controller_name(next(iter(laws.values())))]}): per task,",
              f"the best of {SCRIPT}'s 20 settings of {search.base} on the gate's 40 training episodes",
              f"(the leaderboard's rule; {out_path}). Written by {SCRIPT} --entry {search.entry} --write."]
    text = tuned_entry_yaml(search.entry, names, header, f"{search.base}'s law, gains tuned per task on training "
                                                         f"seeds by a 20-setting grid search ({SCRIPT})")
    atomic_write_text(config_path("entries", f"{search.entry}.yaml"), text)
    print(f"wrote configs/entries/{search.entry}.yaml and {len(names)} configs/baselines files")


def main() -> None:
    searches = load_searches()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--entry", required=True, choices=sorted(searches))
    parser.add_argument("--tasks", nargs="+", help="env ids (default: the suite's six tasks for a policy search, "
                                                   "FSMMContact-v0 and every task for a law search)")
    parser.add_argument("--out", help="the search's record (default: its out in configs/rivals/search.yaml)")
    parser.add_argument("--cache", default="runs/rival_search", help="a law search's episode cache")
    parser.add_argument("--workers", type=int, default=2, help="a law search's worker processes")
    parser.add_argument("--write", action="store_true", help="a law search: write the entry's configs")
    args = parser.parse_args()
    search = searches[args.entry]
    protocol = load_gap_config("grid").protocol
    episodes = episode_specs("train", protocol.train_seed, protocol.train_episodes)
    record = {"entry": search.entry, "grid": search.grid, "train_seed": protocol.train_seed,
              "train_episodes": protocol.train_episodes}
    started = time.perf_counter()
    out_path = args.out or search.out
    if search.base is None:
        record["tasks"] = policy_search(search, list(args.tasks or identity.TASK_ENV_IDS), episodes)
    else:
        settings = law_settings(search)  # the sampled model's verdicts, before any episode
        record["base"], record["stability_walls_n_per_m"] = search.base, search.stability_check["walls_n_per_m"]
        record["tasks"], record["predicted"] = law_search(search, settings, list(args.tasks or default_tasks()),
                                                          episodes, args.cache, args.workers)
    record["wall_s"] = time.perf_counter() - started
    atomic_write_json(out_path, record)
    if search.base is None:
        print("per_task:")
        for env_id, task in record["tasks"].items():
            print(f"  {env_id}: {{policy_kwargs: {{{', '.join(f'{k}: {v:g}' for k, v in task['chosen'].items())}}}}}")
    elif args.write:
        write_configs(search, settings, record, out_path)
    print(f"wall time {record['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
