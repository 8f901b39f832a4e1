"""Issue 19's question per task: does a learned entry beat the best tuned fixed law and the adaptive rival?

Reads what ``make leaderboard`` and the stress screen wrote — each task's ``standard``
leaderboard (``results/suite/<task>/leaderboard.json``) and its ``stress_screen`` leaderboard
(``results/rivals/stress/<task>/leaderboard.json``) — the oracle on the same standard episodes
(``results/rivals/oracle.json``, ``scripts/oracle_rows.py``) and the training records of the learned
entries (``agents/models/<run>/seed*/meta.json``); writes ``results/rivals/rivals.md`` and ``.json``
(atomically) and prints the table. Per task: the tuned fixed laws of the three families
(``robust_force_tuned``, the gate's; ``robust_position_tuned``; ``accel_feedback_tuned``, with D(s)),
``pi_robust_force_tuned`` (a tuned PI loop on the first), ``adaptive_robust_force``, and every learned
entry trained on the task (ranked there by stability, then IQM), with IQM relative force error and
stability rate (95% CIs), their failures on the stress screen (member-episodes) and the learned
entry's training CPU-minutes (its seeds' CPU time, or their wall time where a run did not record it, plus its
hyperparameter search where it had one: ``results/rivals/sweeps``); the oracle (privileged) apart.
A learned entry *wins* a task where its IQM is at least 25% below every analytical rival's with CIs
that do not overlap, and it has no *extra* failure on the stress screen: no member-episode where it
fails and the tuned law is stable (0 in n bounds the extra rate below about 3/n). Beside that count each
row shows its other side (held where the tuned law fails), the exact upper bound on the extra rate and the
exact McNemar test of the two: the verdict uses the count alone, as the issue states it.
The six tasks of the suite (``fsmm_gym.identity.TASK_ENV_IDS``) are all in the table; the ones the
adaptation-gap gate does not admit (``GATED_TASKS``) are marked so: there the tuned law is close to
the oracle, so the table shows whether a learned row gains anything where the gate says there is
little to gain. Usage: ``python scripts/rivals_table.py``.
"""

from __future__ import annotations

import csv
import functools
import json
from pathlib import Path

import yaml
from scipy import stats

from fsmm_gym import identity
from fsmm_gym.evaluation.entries import load_entry
from fsmm_gym.evaluation.suites import GATED_TASKS, task_slug
from fsmm_gym.io import atomic_write_json, atomic_write_text

RESULTS = Path("results")
TUNED = "robust_force_tuned"  # the base of the extra-failure count
# every analytical rival a learned entry must beat, by its label in the table
RIVALS = {"tuned fixed": TUNED, "tuned position-based": "robust_position_tuned", "tuned D(s)": "accel_feedback_tuned",
          "tuned PI": "pi_robust_force_tuned", "adaptive": "adaptive_robust_force"}
WIN_MARGIN = 0.25  # -, the learned IQM at most (1 - this) x each rival's


def rows_of(path: Path) -> dict[str, dict]:
    return {r["entry"]: r for r in json.loads(path.read_text())["rows"]}


def failures(row: dict | None) -> int | None:
    """Unstable member-episodes of a stress row (its ``episodes`` count every member's: episodes x (1 - stability rate))."""
    if row is None:
        return None
    return round(row["episodes"] * (1.0 - row["stability_rate"]))


@functools.lru_cache(maxsize=None)
def stress_records(path: Path) -> tuple[dict, ...] | None:
    """A stress screen's episode records (read once per run of this script), or None where it has not run."""
    if not path.exists():
        return None
    with path.open(newline="") as f:
        return tuple(csv.DictReader(f))


def paired_stress(folder: Path, entry: str) -> dict[str, float | int] | None:
    """``entry`` against the tuned law (``TUNED``) on the same stress-screen episodes (each member-episode paired
    with the tuned law's episode of its seed): ``extra`` member-episodes where it fails and the tuned law is
    stable, ``fewer`` where it is stable and the tuned law fails, of ``paired`` in all; ``extra_rate_upper``,
    the exact one-sided 95% upper bound on the rate of extra failures (Clopper-Pearson; 0 in n gives about
    3/n); ``mcnemar_p``, the exact two-sided McNemar test of ``extra`` against ``fewer`` (a difference of
    failure rates, which extra failures alone do not measure: a rival that changes the dynamics at all
    moves some episodes near the instability detectors' thresholds both ways)."""
    records = stress_records(folder / "episodes.csv")
    if records is None:
        return None
    tuned_stable = {r["seed"]: r["stable"] == "True" for r in records if r["entry"] == TUNED}
    mine = [(r["stable"] == "True", tuned_stable[r["seed"]]) for r in records if r["entry"] == entry]
    extra = sum(1 for ok, base_ok in mine if base_ok and not ok)
    fewer = sum(1 for ok, base_ok in mine if ok and not base_ok)
    n = len(mine)
    upper = 1.0 if extra == n else float(stats.beta.ppf(0.95, extra + 1, n - extra))
    p = 1.0 if extra + fewer == 0 else float(stats.binomtest(extra, extra + fewer, 0.5).pvalue)
    return {"extra": extra, "fewer": fewer, "paired": n, "extra_rate_upper": upper, "mcnemar_p": p}


def win_bar(rivals: list[dict]) -> dict[str, float]:
    """What a learned row's IQM must reach to win against ``rivals`` (each with ``iqm_force_error_rel`` and
    ``iqm_ci_low``): at most ``1 - WIN_MARGIN`` times the lowest rival IQM, and the top of its CI below the
    lowest rival CI's bottom."""
    return {"iqm_at_most": (1 - WIN_MARGIN) * min(r["iqm_force_error_rel"] for r in rivals),
            "ci_high_below": min(r["iqm_ci_low"] for r in rivals)}


def cpu_minutes(entry_name: str, searches: list[dict]) -> float:
    """Training CPU-minutes of an entry's seeds plus its hyperparameter search's, if it had one
    (of ``searches``, the records ``results/rivals/sweeps/*.json``, one whose ``agent_config`` trained these
    models: ``scripts/sweep_choice.py``; or ``results/rivals/lowpass/*.json``, ``scripts/lowpass_choice.py``), and the
    search whose choice that search started from (its config's ``agent_config``, or its record's ``started_from``), if any.
    A seed counts its process's CPU time where its run recorded it (``cpu_time_s``), else its wall time
    (one core each; runs that shared the cores with other work count more than they used)."""
    entry = load_entry(entry_name)
    total, configs = 0.0, set()
    for model in entry.models:
        meta = json.loads((Path("agents") / Path(model).parent / "meta.json").read_text())
        total += meta.get("cpu_time_s", meta["wall_time_s"])
        configs.add(Path(meta["config_file"]).stem)
    counted: list[dict] = []
    while True:  # a search that started from another search's choice counts that one too
        more = [s for s in searches if Path(s["agent_config"]).stem in configs and s not in counted]
        if not more:
            break
        counted += more
        configs |= {str(s["started_from"]) if "started_from" in s else
                    str(yaml.safe_load(Path(s["config"]).read_text())["agent_config"]) for s in more}
    return total / 60.0 + sum(s["cpu_minutes"] for s in counted)


def main() -> None:
    out = {}
    searches = [json.loads(p.read_text()) for folder in ("sweeps", "lowpass")
                for p in sorted((RESULTS / "rivals" / folder).glob("*.json"))]
    lines = ["| task | row | stable [95% CI] | IQM rel. error [95% CI] | stress-screen failures (member-episodes) | "
             "training CPU-min (search included) |",
             "|---|---|---|---|---|---|"]
    for env_id in identity.TASK_ENV_IDS:
        slug, gated = task_slug(env_id), env_id in GATED_TASKS
        standard = rows_of(RESULTS / "suite" / slug / "leaderboard.json")
        stress_path = RESULTS / "rivals" / "stress" / slug / "leaderboard.json"
        stress = rows_of(stress_path) if stress_path.exists() else {}
        learned = sorted((r for name, r in standard.items() if r["kind"] == "sb3" and slug in name),
                         key=lambda r: (-r["stability_rate"], r["iqm_force_error_rel"], r["entry"]))
        oracle = json.loads((RESULTS / "rivals" / "oracle.json").read_text())["tasks"][env_id]
        task = {"gated": gated, "rows": {}, "oracle": oracle}
        for label, row in (*((label, standard[name]) for label, name in RIVALS.items()),
                           *((f"learned: {r['entry']}", r) for r in learned)):
            cell = {k: row[k] for k in ("entry", "stability_rate", "stability_ci_low", "stability_ci_high",
                                        "iqm_force_error_rel", "iqm_ci_low", "iqm_ci_high")}
            cell["stress_failures"] = failures(stress.get(row["entry"]))
            cell["stress_member_episodes"] = stress[row["entry"]]["episodes"] if row["entry"] in stress else None
            cell["cpu_minutes"] = cpu_minutes(row["entry"], searches) if label.startswith("learned") else None
            paired = paired_stress(stress_path.parent, row["entry"]) if row["entry"] != TUNED else None
            cell["stress_paired"] = paired
            cell["stress_extra_failures"] = None if paired is None else paired["extra"]
            task["rows"][label] = cell
            fails = "—" if cell["stress_failures"] is None else f"{cell['stress_failures']} / {cell['stress_member_episodes']}"
            if paired is not None:
                fails += (f" ({paired['extra']} where the tuned law holds, {paired['fewer']} held where it fails; "
                          f"extra rate ≤ {100 * paired['extra_rate_upper']:.2g}%, McNemar p {paired['mcnemar_p']:.2g})")
            cpu = "" if cell["cpu_minutes"] is None else f"{cell['cpu_minutes']:.1f}"
            lines.append(f"| {slug} | {label} | {cell['stability_rate']:.3f} [{cell['stability_ci_low']:.2f}, "
                         f"{cell['stability_ci_high']:.2f}] | {cell['iqm_force_error_rel']:.3f} "
                         f"[{cell['iqm_ci_low']:.3f}, {cell['iqm_ci_high']:.3f}] | {fails} | {cpu} |")
        rivals = [task["rows"][label] for label in RIVALS]
        task["bar"] = bar = win_bar(rivals)
        verdicts = {}
        for r in learned:
            mine = task["rows"][f"learned: {r['entry']}"]
            beats = mine["iqm_force_error_rel"] <= bar["iqm_at_most"] and mine["iqm_ci_high"] < bar["ci_high_below"]
            stress_ok = mine["stress_extra_failures"] == 0  # issue 19: 0 extra instability on the stress screen
            verdicts[r["entry"]] = "wins" if beats and stress_ok else "better on error, not on stress" if beats \
                else "does not win"
        task["learned"] = verdicts
        task["learned_wins"] = any(v == "wins" for v in verdicts.values())
        task["verdict"] = "; ".join(f"{name}: {v}" for name, v in verdicts.items())
        o = task["oracle"]
        lines.append(f"| {slug} | oracle (privileged: true parameters) | {o['stability_rate']:.3f} [{o['stability_ci_low']:.2f}, "
                     f"{o['stability_ci_high']:.2f}] | {o['iqm_force_error_rel']:.3f} [{o['iqm_ci_low']:.3f}, "
                     f"{o['iqm_ci_high']:.3f}] | | |")
        bar["oracle_clears_it"] = (o["iqm_force_error_rel"] <= bar["iqm_at_most"]
                                   and o["iqm_ci_high"] < bar["ci_high_below"])
        lines.append(f"| {slug} | to win | IQM ≤ {bar['iqm_at_most']:.3g} with its CI's top < {bar['ci_high_below']:.3g}, "
                     f"no extra stress failure (the oracle's IQM and CI {'would' if bar['oracle_clears_it'] else 'would not'}"
                     f" clear it) | | | |")
        lines.append(f"| {slug} | **verdict**{'' if gated else ' (not admitted by the gate)'} | {task['verdict']} | | | |")
        out[env_id] = task
    wins = [task_slug(e) for e, t in out.items() if t["learned_wins"]]
    lines += ["", f"A learned entry wins on {len(wins)} of {len(out)} tasks{': ' + ', '.join(wins) if wins else ''} "
                  f"(issue 19's target: 3)."]
    text = "\n".join(lines) + "\n"
    (RESULTS / "rivals").mkdir(parents=True, exist_ok=True)
    atomic_write_text(RESULTS / "rivals" / "rivals.md", "# Rivals per task (scripts/rivals_table.py)\n\n" + text)
    atomic_write_json(RESULTS / "rivals" / "rivals.json", out)
    print(text)


if __name__ == "__main__":
    main()
