"""Choose the threshold of a residual supervisor for a learned row on a design set of stress episodes (issue 19, round eleven).

The base shaker's reward-searched residual PPO (``residual_ppo_integral_force_reward_tuned_base_shaker``) fails on
stress episodes where the tuned law holds, most of them with a ripple at the images of its 100 Hz hold on stiff
walls (``results/rivals/lowpass/base_shaker.md``). A residual supervisor (``fsmm_gym.control.supervisor``: the
simplex architecture, the tuned law as the safety controller) switches the residual off for the rest of the
episode once the high-passed F/T normal force rings above a threshold. It needs no training: the row's own
models run with ``env_kwargs.residual_supervisor``. This script scores seed 0 of the row, without a supervisor and
with each ``--thresholds`` value (the supervisor's other settings at their defaults), with the tuned law on the
same **design set** as round nine's low-pass (``--design-part`` of the task's ``stress`` suite, seeds disjoint from
the stress screen's, which stays the test) and on ``standard``, and applies round nine's rule
(``lowpass_choice.RULE``): of the candidates whose failures where the tuned law holds are not significantly more
than the other way, the one with the lowest design-set IQM. The shipped entry (``--shipped``) must carry the
chosen threshold.

Usage: ``python scripts/supervisor_choice.py [--thresholds 0.3 0.5 0.8 1.2]``; boards go to ``--runs``
(``runs/supervisor_probe``), the record to ``results/rivals/supervisor/<task>.json`` and ``.md``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fsmm_gym.control.supervisor import ResidualSupervisor
from fsmm_gym.evaluation.entries import load_entry, model_path
from lowpass_choice import (RULE, candidate_cells, choose, design_scores, design_set_text, design_suite, table_head,
                            write_record, write_yaml)
from rivals_table import TUNED

ROOT = Path(__file__).resolve().parents[1]
TASK, PARENT = "base_shaker", "residual_ppo_integral_force_reward_tuned_base_shaker"
SHIPPED = "residual_ppo_integral_force_reward_supervised_tuned_base_shaker"


def entry_files(parent: str, thresholds: list[float], runs: Path) -> dict[str, Path]:
    """One entry file per candidate: the parent's seed-0 model, unsupervised (``none``) or with each threshold."""
    entry = load_entry(parent)
    out = {}
    for threshold in [None, *thresholds]:
        label = "none" if threshold is None else f"{threshold:g}"
        env_kwargs = dict(entry.env_kwargs)
        if threshold is not None:
            env_kwargs["residual_supervisor"] = {"threshold_n": float(threshold)}
        out[label] = write_yaml(runs / f"entry_sup{label}.yaml", {
            "name": f"probe_supervisor_{label.replace('.', 'p')}_{TASK}", "kind": "sb3", "algo": entry.algo, "baseline": entry.baseline,
            "models": [str(model_path(entry.models[0]))], "env_kwargs": env_kwargs,
            "description": f"{parent}, seed 0, residual supervisor {label} N (scripts/supervisor_choice.py)"})
    return out


def markdown(record: dict) -> str:
    lines = table_head(f"Residual supervisor on {record['task']} (scripts/supervisor_choice.py)", record, ["threshold N"])
    lines[2] = (f"Parent row: `{record['parent']}`, seed 0 (its validation pick is every candidate's); supervisor settings "
                f"other than the threshold: {record['supervisor_defaults']}. " + lines[2])
    lines += [f"| {_threshold(c['threshold_n'])} | {candidate_cells(c)}" for c in record["candidates"]]
    choice = record["choice_threshold_n"]
    lines += ["", f"Choice: {'none eligible' if choice is None else f'{choice:g} N'}.", ""]
    return "\n".join(lines)


def _threshold(value: float | None) -> str:
    return "none" if value is None else f"{value:g}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--thresholds", type=float, nargs="+", default=[0.3, 0.5, 0.8, 1.2], help="N")
    parser.add_argument("--design-part", default="wide_base", help=f"the part of {TASK}'s stress suite (default wide_base)")
    parser.add_argument("--runs", type=Path, default=ROOT / "runs" / "supervisor_probe")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "rivals" / "supervisor")
    args = parser.parse_args(argv)
    design = design_suite(TASK, args.design_part, args.runs)
    entries = entry_files(PARENT, args.thresholds, args.runs)
    seed0 = model_path(load_entry(PARENT).models[0]).parent
    tuned_design, scored = design_scores(TASK, design, entries, {label: seed0 for label in entries}, args.runs)
    candidates = [{"threshold_n": None if label == "none" else float(label), **c} for label, c in scored.items()]
    choice = choose(candidates)
    shipped = load_entry(SHIPPED)
    chosen = None if choice is None else {"threshold_n": choice["threshold_n"]}
    if shipped.models != load_entry(PARENT).models or shipped.env_kwargs.get("residual_supervisor") != chosen:
        raise SystemExit(f"configs/entries/{SHIPPED}.yaml is not {PARENT} with residual_supervisor {chosen}")
    defaults = ResidualSupervisor(threshold_n=1.0).to_dict()
    defaults.pop("threshold_n")
    record = {"task": TASK, "parent": PARENT, "entry": f"configs/entries/{SHIPPED}.yaml", "base": f"{TUNED}_{TASK}",
              "cpu_minutes": 0.0,  # no training: the parent's models (their CPU is the parent row's)
              "supervisor_defaults": defaults, "design_set": design_set_text(TASK, args.design_part),
              "rule": RULE.format(what="threshold"), "tuned_law_design": tuned_design, "candidates": candidates,
              "choice_threshold_n": None if choice is None else choice["threshold_n"],
              "command": "python scripts/supervisor_choice.py " + " ".join(argv if argv is not None else sys.argv[1:])}
    write_record(args.out, TASK, record, markdown(record))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
