"""Write the ``robust_force_tuned`` entry and its laws from the adaptation-gap gate's fixed choices.

Issue 19's ``<law>_tuned`` row for the robust force-based family: per task, the candidate that the
gate (``fsmm gap``, ``configs/gap/grid.yaml``) ranked best on its 40 training episodes by the
leaderboard's rule (stability rate, then IQM relative force error) among 20 Nyquist-checked
tunings of the Fig 4.7 law — the search and its record are ``results/gap/gap.json``
(``train_ranking`` of every task). This script turns the record into configs:
``configs/baselines/robust_force_tuned_<task slug>.yaml`` (one law per task) and
``configs/entries/robust_force_tuned.yaml`` (``per_task``: each task's law; the top-level law is
``FSMMContact-v0``'s). Usage: ``python scripts/write_tuned_entries.py [--gap results/gap/gap.json]``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from fsmm_gym.config import config_path
from fsmm_gym.evaluation.suites import BASE_TASK, task_slug
from fsmm_gym.io import atomic_write_text

ENTRY = "robust_force_tuned"
PARAMETERS = ("m_d", "b_d", "k_d", "tau1", "tau2", "q_enable_time_s", "task_dim")


def law_yaml(env_id: str, name: str, params: dict, train_rank: dict, gap_file: str) -> str:
    values = ", ".join(f"{k}: {float(params[k]) if k != 'task_dim' else int(params[k])}" for k in PARAMETERS)
    return (f"# Written by scripts/write_tuned_entries.py from {gap_file}: the gate's fixed choice on {env_id}\n"
            f"# ({name}: best of its 20 candidates on the 40 training episodes, stability rate "
            f"{train_rank['stability_rate']:.3f},\n# IQM relative force error {train_rank['iqm_force_error_rel']:.3f}). "
            "Not in the report.\n"
            "controller: robust_force_based\n"
            f"description: robust force-based law tuned for {env_id} ({name}; scripts/write_tuned_entries.py)\n"
            f"parameters: {{{values}}}\n")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gap", default="results/gap/gap.json")
    args = parser.parse_args()
    record = json.loads(Path(args.gap).read_text())
    candidates = {c["name"]: c for c in record["config"]["candidates"]}
    laws = {}
    for row in record["rows"]:
        env_id, name = row["env_id"], row["fixed"]["name"]
        law = f"{ENTRY}_{task_slug(env_id)}"
        rank = next(r for r in row["train_ranking"] if r["name"] == name)
        atomic_write_text(config_path("baselines", f"{law}.yaml"), law_yaml(env_id, name, candidates[name], rank, args.gap))
        laws[env_id] = law
    lines = ["# Issue 19's tuned row of the robust force-based family: per task, the adaptation-gap gate's fixed",
             "# choice (20 tunings on the gate's 40 training episodes, the leaderboard's rule; results/gap/gap.json).",
             "# Written by scripts/write_tuned_entries.py.",
             f"name: {ENTRY}", "kind: baseline", f"baseline: {laws[BASE_TASK]}", "per_task:"]
    lines += [f"  {env_id}: {{baseline: {law}}}" for env_id, law in laws.items() if env_id != BASE_TASK]
    lines.append("description: robust force-based law, gains tuned per task on training seeds by the gate's grid "
                 "search (scripts/write_tuned_entries.py)")
    atomic_write_text(config_path("entries", f"{ENTRY}.yaml"), "\n".join(lines) + "\n")
    for env_id, law in laws.items():
        print(f"{env_id}: {law}")


if __name__ == "__main__":
    main()
