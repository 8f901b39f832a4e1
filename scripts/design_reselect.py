"""Would a selection that sees robustness have chosen another trial of a search? (issue 19, round nine)

``fsmm sweep`` ranks its trials on the task's ``validation`` suite, 26 episodes from the training
distribution, where most trials score 26 of 26 and the IQM decides. This script ranks the same trial
models (one seed each, their checkpoints picked on ``validation`` during training, as shipped) by the rule of
``scripts/lowpass_choice.py`` on a design set of the search's task (its stress suite's ``wide_base`` part, seeds
disjoint from the stress screen's; round nine's was the base shaker's): eligible where the failures where the tuned law holds are not
significantly more than the other way (exact McNemar p >= 0.05), then the lowest design-set IQM. It trains
nothing and ships nothing; its record compares that choice with the search's.

It needs the search's trial folders (``fsmm sweep``'s ``--out``, ``runs/sweeps`` by default), which are not
committed: on a fresh clone, run the search first.

Usage: ``python scripts/design_reselect.py --sweep ppo_integral_force_reward_base_shaker``; boards go to
``runs/design_reselect/<sweep>/``, the record to ``results/rivals/design/<sweep>.json`` and ``.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import yaml

from fsmm_gym.evaluation.suites import task_slug
from lowpass_choice import (RULE, candidate_cells, choose, design_scores, design_set_text, design_suite, table_head,
                            write_record, write_yaml)
from sweep_choice import point_text

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep", required=True, help="a finished search: results/rivals/sweeps/<sweep>.json")
    parser.add_argument("--design-part", default="wide_base", help="the part of the task's stress suite (default wide_base)")
    parser.add_argument("--experiments", type=Path, default=ROOT / "runs" / "sweeps", help="the searches' trial folders")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "rivals" / "design")
    args = parser.parse_args(argv)
    search = json.loads((ROOT / "results" / "rivals" / "sweeps" / f"{args.sweep}.json").read_text())
    runs = ROOT / "runs" / "design_reselect" / args.sweep
    task = None
    entries, models = {}, {}
    for trial in search["trials"]:
        label = trial["trial"]
        models[label] = args.experiments / args.sweep / "trials" / label / "model"
        if not (models[label] / "model.zip").exists():  # trial folders are not committed
            raise SystemExit(f"{models[label] / 'model.zip'} is missing: run the search first "
                             f"(fsmm sweep --config configs/sweeps/{args.sweep}.yaml --out {args.experiments})")
        cfg = yaml.safe_load((args.experiments / args.sweep / "trials" / label / "agent_config.yaml").read_text())
        if task not in (None, task_slug(cfg["env_id"])):
            raise SystemExit(f"{args.sweep}: trial {label} trained on {cfg['env_id']}, the others on {task}")
        task = task_slug(cfg["env_id"])
        entries[label] = write_yaml(runs / f"entry_{label}.yaml", {
            "name": f"reselect_{label.replace('-', '_')}_{task}", "kind": "sb3", "algo": search["algo"],
            "baseline": json.loads((models[label] / "meta.json").read_text())["baseline"],
            "models": [str(models[label] / "model.zip")], "env_kwargs": cfg["env_kwargs"],
            "description": f"trial {label} of {args.sweep} (scripts/design_reselect.py)"})
    design = design_suite(task, args.design_part, runs)
    tuned_design, scored = design_scores(task, design, entries, models, runs)
    point = {t["trial"]: t["point"] for t in search["trials"]}
    trials = [{"trial": label, "point": point[label], **c} for label, c in scored.items()]
    choice = choose(trials)
    record = {
        "sweep": args.sweep, "task": task, "search_choice": search["chosen"]["trial"],
        "design_choice": None if choice is None else choice["trial"],
        "design_set": design_set_text(task, args.design_part), "rule": RULE.format(what="trial"),
        "tuned_law_design": tuned_design, "trials": trials,
        "command": "python scripts/design_reselect.py " + " ".join(argv if argv is not None else sys.argv[1:])}
    write_record(args.out, args.sweep, record, markdown(record))
    return 0


def markdown(record: dict) -> str:
    lines = table_head(f"{record['sweep']}'s trials on a design set (scripts/design_reselect.py)", record, ["trial", "point"])
    for t in sorted(record["trials"], key=lambda t: t["design"]["iqm_force_error_rel"]):
        point = point_text({k.split(".")[-1]: x for k, x in t["point"].items()})
        lines.append(f"| {t['trial']} | {point} | {candidate_cells(t)}")
    lines += ["", f"The search chose {record['search_choice']} (validation); the design set's rule chooses "
                  f"{record['design_choice'] or 'none'}.", ""]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
