"""Issue 19's oracle row on each task's ``standard`` leaderboard episodes (privileged: an upper bound).

Per episode of the task's standard suite, the gate's oracle (``fsmm_gym.evaluation.gap_oracle``):
the 20 candidate tunings of the robust force-based law (``configs/gap/grid.yaml``) run on the
episode's twin (its true parameters pinned, another noise seed), the best by the leaderboard's rule
run on the episode. Summarized as the leaderboard summarizes an entry (stability rate with its
Wilson interval, IQM of the relative force error with the stratified bootstrap interval, strata the
wall-stiffness decades); written to ``--out`` (JSON, atomically; jobs cached beside it). The oracle
sees the true wall and base of each episode, which no other row does: ``scripts/rivals_table.py``
shows it apart. Usage: ``python scripts/oracle_rows.py [--tasks ENV_ID ...] [--workers N]
[--out results/rivals/oracle.json]``.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter
from pathlib import Path
from types import SimpleNamespace

import fsmm_gym  # noqa: F401
from fsmm_gym.evaluation.aggregate import summarize_entry
from fsmm_gym.evaluation.gap_config import load_gap_config
from fsmm_gym.evaluation.gap_oracle import oracle_records
from fsmm_gym.evaluation.runner import default_workers
from fsmm_gym import identity
from fsmm_gym.evaluation.suites import load_suite, task_slug
from fsmm_gym.io import atomic_write_json


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", nargs="+", default=list(identity.TASK_ENV_IDS))  # the six tasks of the suite
    parser.add_argument("--workers", type=int, default=default_workers())
    parser.add_argument("--out", default="results/rivals/oracle.json")
    args = parser.parse_args()
    config = load_gap_config("grid")
    out = Path(args.out)
    record = {"grid": config.name, "suite": "standard", "tasks": {}}
    started = time.perf_counter()
    for env_id in args.tasks:
        suite = load_suite("standard", task_slug(env_id))
        picks, records = oracle_records(config, env_id, suite.episodes, out.parent / "oracle", args.workers)
        metrics = [SimpleNamespace(stable=r["stable"], force_error_rel=r["force_error_rel"]) for r in records]
        overall = summarize_entry("oracle_robust_force", metrics,
                                  [float(r["params"]["wall_stiffness"]) for r in records]).overall
        record["tasks"][env_id] = {
            "episodes": len(records), "stability_rate": overall.stability_rate,
            "stability_ci_low": overall.stability_ci[0], "stability_ci_high": overall.stability_ci[1],
            "iqm_force_error_rel": overall.iqm_force_error_rel, "iqm_ci_low": overall.iqm_force_error_rel_ci[0],
            "iqm_ci_high": overall.iqm_force_error_rel_ci[1], "picks": dict(Counter(picks))}
        print(f"{env_id}: {record['tasks'][env_id]}", flush=True)
    record["wall_s"] = time.perf_counter() - started
    atomic_write_json(out, record)
    print(f"wall time {record['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
