"""Choose the corner of a residual low-pass for a learned row on a design set of stress episodes (issue 19, round nine).

The base shaker's reward-searched residual PPO (``ppo_integral_force_reward_tuned_base_shaker``: a 16 N
residual, updated every 10 ms agent step) fails on stress episodes where the tuned law holds, with a
sustained force ripple. This script trains the same config with a first-order low-pass of the residual
(``residual_lowpass_hz``: at the 1 kHz control rate, between the held action and the applied force) at each
``--corners`` value, one seed each, every model picked on ``validation`` by the leaderboard's rule during
training, as every row. It scores them and the unfiltered row's seed 0 with the tuned law on a **design set**:
``--design-part`` of the task's ``stress`` suite (its own seeds, disjoint from the stress screen's, which
stays the test). The rule, fixed before the row's seeds 1-2 and its screen ran: of the corners whose
failures where the tuned law holds are not significantly more than the other way (exact two-sided McNemar
p >= ``P_MIN``, or no more extra than fewer), the one with the lowest design-set IQM. The tuned laws' own
search saw only training seeds; the record says so.

``--spectra N`` re-simulates the unfiltered row's first ``N`` design-set failures where the tuned law holds
and records each one's wall stiffness and the frequencies of its final-window oscillation residual (the
residual the stability rule reads, ``fsmm_gym.evaluation.metrics.oscillation_residual``).

Usage: ``python scripts/lowpass_choice.py [--corners 20 40 80] [--spectra 12]``; trained models and boards go
to ``--runs`` (``runs/lowpass_probe``, resumed where present), the record to
``results/rivals/lowpass/<task>.json`` and ``.md``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import yaml

from fsmm_gym.config import config_path
from fsmm_gym.io import atomic_write_json, atomic_write_text
from rivals_table import TUNED, paired_stress, rows_of, stress_records

ROOT = Path(__file__).resolve().parents[1]
FSMM = str(Path(sys.executable).with_name("fsmm"))
P_MIN = 0.05  # -, a corner is eligible unless McNemar rejects "no more failures than the tuned law" at this level
RULE = (f"eligible: exact McNemar p >= {P_MIN} (or extra <= fewer) against {TUNED} on the design set; "
        "choice: the eligible {what} with the lowest design-set IQM")
TASK, AGENT = "base_shaker", "ppo_integral_force_reward_tuned_base_shaker"
SHIPPED = "ppo_integral_force_reward_lowpass_tuned_base_shaker"  # the chosen corner's agent config, trained with seeds 0-2


def write_yaml(path: Path, data: dict) -> Path:
    """``data`` as YAML at ``path`` (atomically, its folder made); returns ``path``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, yaml.safe_dump(data, sort_keys=False))
    return path


def design_suite(task: str, part: str, runs: Path) -> Path:
    """The design set: one part of the task's stress suite, as a suite file of its own."""
    stress = yaml.safe_load(config_path("suites", f"{task}/stress.yaml").read_text())
    return write_yaml(runs / "design.yaml", {
        "name": "design", "env_id": stress["env_id"], "parts": {part: stress["parts"][part]},
        "description": f"The {part} part of {task}'s stress suite (its seeds; disjoint from the stress screen's)."})


def corner_runs(agent: str, corners: list[float], runs: Path) -> dict[str, dict]:
    """Each corner's agent config (the agent's, plus ``residual_lowpass_hz``) and seed-0 model folder, trained where absent."""
    base = yaml.safe_load(config_path("agents", f"{agent}.yaml").read_text())
    out = {"none": {"corner_hz": None, "model": ROOT / "agents" / "models" / agent / "seed0", "config": base}}
    for c in corners:
        cfg = {**base, "env_kwargs": {**base["env_kwargs"], "residual_lowpass_hz": float(c)}}
        out[f"{c:g}"] = {"corner_hz": float(c), "model": runs / f"lp{c:g}" / "seed0", "config": cfg}

    def train(label: str) -> None:
        run = out[label]
        if (run["model"] / "model.zip").exists():
            return
        cfg_file = write_yaml(runs / f"lp{label}.yaml", run["config"])
        subprocess.run([FSMM, "train", "--algo", base["algo"], "--base", f"{TUNED}_{TASK}",
                        "--seed", "0", "--config", str(cfg_file), "--out", str(run["model"]),
                        "--runs-dir", str(runs / f"scratch_lp{label}"), "--no-progress"], check=True)

    with ThreadPoolExecutor(2) as pool:  # one training per core
        list(pool.map(train, [k for k in out if k != "none"]))
    return out


def entry_files(agent: str, runs_by_corner: dict[str, dict], baseline: str, runs: Path) -> dict[str, Path]:
    return {label: write_yaml(runs / f"entry_lp{label}.yaml", {
        "name": f"probe_lowpass_{label}_{TASK}", "kind": "sb3", "algo": run["config"]["algo"], "baseline": baseline,
        "models": [str(run["model"] / "model.zip")], "env_kwargs": run["config"]["env_kwargs"],
        "description": f"{agent}, residual low-pass {label} Hz, seed 0 (scripts/lowpass_choice.py)"})
        for label, run in runs_by_corner.items()}


def board(suite: str | Path, entries: dict[str, Path], out: Path) -> None:
    subprocess.run([FSMM, "leaderboard", "--suite", str(suite), "--entries", TUNED, *map(str, entries.values()),
                    "--out", str(out), "--workers", "2", "--no-progress", "--no-plots"], check=True,
                   stdout=subprocess.DEVNULL)


def design_scores(task: str, design: Path, entries: dict[str, Path], models: dict[str, Path],
                  runs: Path) -> tuple[dict, dict[str, dict]]:
    """Run the tuned law and ``entries`` (label: entry file of one seed's model, whose folder is ``models[label]``) on the
    design set and ``task``'s ``standard`` suite; return the tuned law's design-set scores and each candidate's
    validation pick, training CPU-minutes, design-set scores paired with the tuned law's, standard scores and eligibility."""
    board(design, entries, runs / "design")
    board(f"{task}/standard", entries, runs / "standard")
    design_rows, standard_rows = rows_of(runs / "design" / "leaderboard.json"), rows_of(runs / "standard" / "leaderboard.json")
    scored = {}
    for label, entry_file in entries.items():
        name = yaml.safe_load(entry_file.read_text())["name"]
        meta = json.loads((models[label] / "meta.json").read_text())
        paired = paired_stress(runs / "design", name)
        scored[label] = {
            "validation_pick": meta["model_selection"], "training_cpu_minutes": meta["cpu_time_s"] / 60.0,
            "design": {"stability_rate": design_rows[name]["stability_rate"],
                       "iqm_force_error_rel": design_rows[name]["iqm_force_error_rel"], **paired},
            "standard": {k: standard_rows[name][k] for k in ("stability_rate", "iqm_force_error_rel", "iqm_ci_low", "iqm_ci_high")},
            "eligible": paired["mcnemar_p"] >= P_MIN or paired["extra"] <= paired["fewer"]}
    return {k: design_rows[TUNED][k] for k in ("stability_rate", "iqm_force_error_rel")}, scored


def choose(candidates: list[dict]) -> dict | None:
    """``RULE``: the eligible candidate with the lowest design-set IQM (None if none is eligible)."""
    eligible = [c for c in candidates if c["eligible"]]
    return min(eligible, key=lambda c: c["design"]["iqm_force_error_rel"]) if eligible else None


def spectra(entry_file: Path, design: Path, episodes_csv: Path, n: int) -> list[dict]:
    """Wall stiffness and the three strongest frequencies of the final-window oscillation residual of the first
    ``n`` design-set episodes where ``entry_file``'s row fails and the tuned law holds."""
    from fsmm_gym.evaluation.entries import load_entry
    from fsmm_gym.evaluation.members import Task, run_member
    from fsmm_gym.evaluation.metrics import FINAL_WINDOW_S, oscillation_residual
    from fsmm_gym.evaluation.suites import load_suite

    entry = load_entry(entry_file)
    rows = stress_records(episodes_csv)
    tuned = {r["seed"]: r["stable"] == "True" for r in rows if r["entry"] == TUNED}
    extra = [int(r["index"]) for r in rows if r["entry"] == entry.name and r["stable"] == "False" and tuned[r["seed"]]]
    suite = load_suite(design)
    episodes = tuple(ep for ep in suite.episodes if ep.index in extra[:n])
    out = []
    for record, trace in run_member(Task(entry, entry.members[0], suite.env_id, episodes)):
        win = trace.last(FINAL_WINDOW_S)
        resid = oscillation_residual(trace.time_s[win], trace.contact_force[win], trace.target_force[win],
                                     trace.disturbance_force_n[win])
        freq = np.fft.rfftfreq(resid.size, trace.control_dt_s)
        power = np.abs(np.fft.rfft(resid))
        out.append({"index": record["index"], "wall_stiffness_n_m": record["params"]["wall_stiffness"],
                    "residual_rms_n": float(np.sqrt(np.mean(resid ** 2))),
                    "strongest_hz": sorted(float(f) for f in freq[np.argsort(power)[-3:]])})
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--corners", type=float, nargs="+", default=[20.0, 40.0, 80.0], help="Hz")
    parser.add_argument("--design-part", default="wide_base", help=f"the part of {TASK}'s stress suite (default wide_base)")
    parser.add_argument("--spectra", type=int, default=12, help="failures of the unfiltered row to re-simulate (0: none)")
    parser.add_argument("--runs", type=Path, default=ROOT / "runs" / "lowpass_probe")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "rivals" / "lowpass")
    args = parser.parse_args(argv)
    baseline = f"{TUNED}_{TASK}"
    design = design_suite(TASK, args.design_part, args.runs)
    runs_by_corner = corner_runs(AGENT, args.corners, args.runs)
    entries = entry_files(AGENT, runs_by_corner, baseline, args.runs)
    tuned_design, scored = design_scores(TASK, design, entries, {k: r["model"] for k, r in runs_by_corner.items()}, args.runs)
    corners = [{"corner_hz": runs_by_corner[label]["corner_hz"], **c} for label, c in scored.items()]
    choice = choose(corners)
    if choice is not None:
        shipped = yaml.safe_load(config_path("agents", f"{SHIPPED}.yaml").read_text())
        if shipped != runs_by_corner[_hz(choice["corner_hz"])]["config"]:
            raise SystemExit(f"configs/agents/{SHIPPED}.yaml is not {AGENT} with the chosen corner {_hz(choice['corner_hz'])} Hz")
    record = {
        "task": TASK, "started_from": AGENT, "agent_config": f"configs/agents/{SHIPPED}.yaml", "base": baseline,
        "cpu_minutes": sum(c["training_cpu_minutes"] for c in corners if c["corner_hz"] is not None),  # the parent's is its own
        "design_set": design_set_text(TASK, args.design_part), "rule": RULE.format(what="corner"),
        "tuned_law_design": tuned_design,
        "corners": corners, "choice_hz": None if choice is None else choice["corner_hz"],
        "unfiltered_failure_spectra": spectra(entries["none"], design, args.runs / "design" / "episodes.csv", args.spectra)
        if args.spectra else [],
        "command": "python scripts/lowpass_choice.py " + " ".join(argv if argv is not None else sys.argv[1:])}
    write_record(args.out, TASK, record, markdown(record))
    return 0


def design_set_text(task: str, part: str) -> str:
    return f"configs/suites/{task}/stress.yaml, part {part} (seeds disjoint from the stress screen)"


def write_record(folder: Path, stem: str, record: dict, text: str) -> None:
    """``<stem>.json`` and ``.md`` under ``folder``, atomically; the table printed."""
    folder.mkdir(parents=True, exist_ok=True)
    atomic_write_json(folder / f"{stem}.json", record)
    atomic_write_text(folder / f"{stem}.md", text)
    print(text)


def _hz(corner: float | None) -> str:
    return "none" if corner is None else f"{corner:g}"


CELLS = ("validation pick (stable, IQM)", "design stable", "design IQM", "extra / fewer vs tuned", "McNemar p",
         "standard stable", "standard IQM [95% CI]", "eligible")


def candidate_cells(c: dict) -> str:
    """A candidate's ``CELLS`` as a Markdown row's tail."""
    v, d, s = c["validation_pick"], c["design"], c["standard"]
    return (f"{v['stability_rate']:.3f}, {v['iqm_force_error_rel']:.4f} | {d['stability_rate']:.3f} | "
            f"{d['iqm_force_error_rel']:.4f} | {d['extra']} / {d['fewer']} | {d['mcnemar_p']:.2g} | "
            f"{s['stability_rate']:.3f} | {s['iqm_force_error_rel']:.3f} [{s['iqm_ci_low']:.3f}, {s['iqm_ci_high']:.3f}] | "
            f"{'yes' if c['eligible'] else 'no'} |")


def table_head(title: str, record: dict, first: list[str]) -> list[str]:
    """A record's title, design set, rule and tuned-law line, and the head of its table (``first`` columns, then ``CELLS``)."""
    tuned = record["tuned_law_design"]
    columns = [*first, *CELLS]
    return [f"# {title}", "", f"Design set: {record['design_set']}. Rule: {record['rule']}. The tuned law ({TUNED}) on it: "
            f"stable {tuned['stability_rate']:.3f}, IQM {tuned['iqm_force_error_rel']:.3f}.", "",
            "| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]


def markdown(record: dict) -> str:
    lines = table_head(f"Residual low-pass on {record['task']} (scripts/lowpass_choice.py)", record, ["corner Hz"])
    lines += [f"| {_hz(c['corner_hz'])} | {candidate_cells(c)}" for c in record["corners"]]
    lines += ["", f"Choice: {_hz(record['choice_hz'])} Hz.", ""]
    if record["unfiltered_failure_spectra"]:
        lines += ["The unfiltered row's failures where the tuned law holds (re-simulated):", "",
                  "| design index | wall N/m | residual RMS N | strongest Hz |", "|---|---|---|---|"]
        lines += [f"| {s['index']} | {s['wall_stiffness_n_m']:.3g} | {s['residual_rms_n']:.2f} | "
                  f"{', '.join(f'{f:.0f}' for f in s['strongest_hz'])} |" for s in record["unfiltered_failure_spectra"]]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    raise SystemExit(main())
