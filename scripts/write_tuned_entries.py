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
from fsmm_gym.evaluation.gap_run import candidate_law
from fsmm_gym.evaluation.rival_search import tuned_entry_yaml, tuned_law_yaml
from fsmm_gym.evaluation.suites import task_slug
from fsmm_gym.io import atomic_write_text

ENTRY = "robust_force_tuned"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gap", default="results/gap/gap.json")
    args = parser.parse_args()
    record = json.loads(Path(args.gap).read_text())
    candidates = {c.pop("name"): c for c in record["config"]["candidates"]}
    laws = {}
    for row in record["rows"]:
        env_id, name = row["env_id"], row["fixed"]["name"]
        law = f"{ENTRY}_{task_slug(env_id)}"
        rank = next(r for r in row["train_ranking"] if r["name"] == name)
        text = tuned_law_yaml(candidate_law(candidates[name]), env_id, name, rank, "scripts/write_tuned_entries.py",
                              f"{args.gap} (the gate's fixed choice)", "robust force-based law")
        atomic_write_text(config_path("baselines", f"{law}.yaml"), text)
        laws[env_id] = law
    header = ["Issue 19's tuned row of the robust force-based family: per task, the adaptation-gap gate's fixed",
              "choice (20 tunings on the gate's 40 training episodes, the leaderboard's rule; results/gap/gap.json).",
              "Written by scripts/write_tuned_entries.py."]
    text = tuned_entry_yaml(ENTRY, laws, header, "robust force-based law, gains tuned per task on training seeds by "
                                                 "the gate's grid search (scripts/write_tuned_entries.py)")
    atomic_write_text(config_path("entries", f"{ENTRY}.yaml"), text)
    for env_id, law in laws.items():
        print(f"{env_id}: {law}")


if __name__ == "__main__":
    main()
