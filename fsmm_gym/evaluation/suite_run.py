"""``fsmm leaderboard --task``: each task's leaderboard into ``<out>/<task slug>/``, then the suite board.

Every task runs ``fsmm_gym.evaluation.leaderboard.run_leaderboard`` on its own suite of the given
name (``fsmm_gym.evaluation.suites.load_suite(name, task=...)``) with the entries that apply to it
(``not_applicable``), into ``<out>/<slug>/`` (its episode cache there: an interrupted run resumes,
a finished one reruns nothing). The board across tasks (``fsmm_gym.evaluation.suite_board``) is
written to ``<out>/suite.md``, ``suite.csv``, ``suite.json`` and ``suite_heatmap.png``.

An entry whose policy has fixed spaces (``kind: sb3``: its model files describe them) applies to a
task only where those are the spaces of the task's env made with the entry's env kwargs; elsewhere
it is ``n/a``, with the reason. Baseline and ``kind: policy`` entries take the spaces of the env
they are given and apply to every task.
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym

from fsmm_gym.evaluation.entries import Entry, model_path
from fsmm_gym.evaluation.leaderboard import run_leaderboard
from fsmm_gym.evaluation.model_files import saved_spaces_mismatch
from fsmm_gym.evaluation.report import csv_text, provenance
from fsmm_gym.evaluation.suite_board import NORMALIZATION, SUITE_RANKING_RULE, SuiteBoard, TaskRun, suite_board
from fsmm_gym.evaluation.suites import Suite, load_suite, task_slug
from fsmm_gym.io import atomic_path, atomic_write_json, atomic_write_text, remove_orphaned_temporaries


def not_applicable(entry: Entry, env_id: str) -> str | None:
    """Why ``entry`` cannot run on the task of ``env_id``, or None: a model's spaces are not the env's, or
    the model was trained (its ``meta.json``'s ``env_id``) on a task whose extra observation entries
    (``Task.observation_names``) are not this task's — the spaces can fit while the entries mean other things."""
    if entry.kind != "sb3":
        return None
    env = entry.make_env(env_id)
    try:
        for model in entry.models:
            mismatch = saved_spaces_mismatch(model_path(model), env)
            if mismatch is not None:
                return f"{model}: {mismatch}"
            trained_on = _training_env_id(model)
            if trained_on is not None and _extra_observations(trained_on) != _extra_observations(env_id):
                return (f"{model}: trained on {trained_on}, whose extra observation entries "
                        f"{list(_extra_observations(trained_on))} are not {env_id}'s {list(_extra_observations(env_id))}")
    finally:
        env.close()
    return None


def _training_env_id(model: str) -> str | None:
    """The env id a model was trained on (``meta.json`` beside it, written by ``fsmm train``), or None."""
    meta = model_path(model).parent / "meta.json"
    try:
        env_id = json.loads(meta.read_text()).get("env_id")
    except (OSError, ValueError, AttributeError):
        return None
    return env_id if isinstance(env_id, str) and env_id in gym.registry else None


def _extra_observations(env_id: str) -> tuple[str, ...]:
    """The names of the task's observation entries beyond the model's (``Task.observation_names``)."""
    from fsmm_gym.envs.base import env_class

    task = getattr(env_class(env_id), "default_task", None)
    return tuple(getattr(task, "observation_names", ()))


@dataclass(frozen=True)
class TaskPlan:
    """What one task of the run will do: its suite and the entries that apply there."""

    env_id: str
    suite: Suite
    entries: list[Entry]
    not_applicable: dict[str, str]


def plan_tasks(entries: list[Entry], suite: str, env_ids: list[str]) -> list[TaskPlan]:
    """Every task's suite and applicable entries, found before any episode runs.

    Raises:
        UnknownParameterError: A task without a suite of that name.
        ConfigFileError: A malformed suite file, or one for another env.
    """
    plans = []
    for env_id in env_ids:
        own = [e.for_task(env_id) for e in entries]  # each entry as it runs on the task (its per_task overrides)
        reasons = {e.name: r for e in own if (r := not_applicable(e, env_id)) is not None}
        plans.append(TaskPlan(env_id, load_suite(suite, task=env_id), [e for e in own if e.name not in reasons],
                              reasons))
    return plans


def run_suite(plans: list[TaskPlan], out: Path, workers: int, progress: bool = True, plots_on: bool = True,
              **run_kwargs: Any) -> tuple[SuiteBoard, str]:
    """Run every task's leaderboard, then write the suite board; return it and its Markdown.

    ``run_kwargs``: ``videos_on``, ``backend``, ``address`` of ``run_leaderboard``.
    """
    started = time.perf_counter()
    remove_orphaned_temporaries(out)  # a killed run's half-written files: this run rewrites them
    runs = []
    for k, plan in enumerate(plans, start=1):
        slug = task_slug(plan.env_id)
        if progress:
            skipped = f"; n/a: {', '.join(sorted(plan.not_applicable))}" if plan.not_applicable else ""
            print(f"task {k}/{len(plans)} {slug} ({plan.env_id}): suite {plan.suite.name}, {len(plan.suite.episodes)} "
                  f"episodes per member, {len(plan.entries)} entries{skipped}", file=sys.stderr, flush=True)
        t0 = time.perf_counter()
        task = run_leaderboard(plan.entries, plan.suite, out / slug, workers, progress, plots_on, started=t0,
                               **run_kwargs)
        runs.append(TaskRun(plan.env_id, slug, plan.suite, task.results, task.records, plan.not_applicable,
                            time.perf_counter() - t0))
    board = suite_board(plans[0].suite.name, runs)
    text = markdown(board, time.perf_counter() - started)
    write_suite(board, text, out, plots_on)
    return board, text


def markdown(board: SuiteBoard, wall_s: float) -> str:
    """The suite board as Markdown: the ranking across tasks, each task's ranking, the n/a entries, the wall time."""
    slugs = [t.slug for t in board.tasks]
    lines = [f"# Suite leaderboard — suite `{board.suite}`, {len(slugs)} tasks", "",
             f"Across tasks: {SUITE_RANKING_RULE}. Per task: stability rate, then IQM relative force error (each "
             f"task's leaderboard.md in its folder). Score: {NORMALIZATION}; across tasks their geometric mean, with a "
             "95% percentile-bootstrap interval over episodes (paired, stratified by wall-stiffness decade; "
             "docs/suite.md). Task cells: normalized score (stability rate).", "",
             f"Ranked on the tasks the adaptation-gap gate admitted ({', '.join(board.ranked_on)}; docs/gap.md); "
             "the columns marked † are shown and not ranked on.", "",
             "| # | entry | tasks | min stable | mean stable | score | 95% CI | "
             + " | ".join(s if s in board.ranked_on else f"{s} †" for s in slugs) + " |",
             "|---|---|---|---|---|---|---|" + "---|" * len(slugs)]
    for rank, row in enumerate(board.rows, start=1):
        aggregates = (f"{row.min_stability:.3f} | {row.mean_stability:.3f} | {row.score:.3f} | "
                      f"[{row.score_ci[0]:.3f}, {row.score_ci[1]:.3f}]") if row.tasks else "— | — | — | —"
        lines.append(f"| {rank} | {row.entry} | {len(row.tasks)}/{len(board.ranked_on)} | {aggregates} | "
                     + " | ".join(board.cell_text(row.entry, s) for s in slugs) + " |")
    for task in board.tasks:
        lines += ["", f"## {task.slug} ({task.env_id}, {len(task.suite.episodes)} episodes per member, "
                      f"{task.slug}/leaderboard.md)", "",
                  "| # | entry | stable | IQM rel. force error | normalized score |", "|---|---|---|---|---|"]
        cells = sorted(((c.rank, e, c) for (e, s), c in board.cells.items() if s == task.slug))
        lines += [f"| {rank} | {e} | {c.stability_rate:.3f} | {c.iqm_force_error_rel:.3f} | {c.score:.3f} |"
                  for rank, e, c in cells]
    na = [(t.slug, e, why) for t in board.tasks for e, why in sorted(t.not_applicable.items())]
    if na:
        lines += ["", "## Not applicable", "", "| task | entry | why |", "|---|---|---|"]
        lines += [f"| {slug} | {e} | {why} |" for slug, e, why in na]
    per_task = ", ".join(f"{t.slug} {t.wall_s:.0f} s" for t in board.tasks)
    lines += ["", f"Wall time of this run: {wall_s:.0f} s ({per_task})."]
    return "\n".join(lines) + "\n"


def csv_rows(board: SuiteBoard) -> list[dict[str, Any]]:
    """One row per entry: its aggregates, then per task its rank, stability rate, IQM and score (``n/a`` where
    it did not run)."""
    rows = []
    for rank, row in enumerate(board.rows, start=1):
        out: dict[str, Any] = {"rank": rank, "entry": row.entry, "tasks": len(row.tasks),
                               "min_stability": row.min_stability, "mean_stability": row.mean_stability,
                               "score": row.score, "score_ci_low": row.score_ci[0], "score_ci_high": row.score_ci[1]}
        for task in board.tasks:
            cell = board.cells.get((row.entry, task.slug))
            for field in ("rank", "stability_rate", "iqm_force_error_rel", "score"):
                out[f"{task.slug}_{field}"] = "n/a" if cell is None else getattr(cell, field)
        rows.append(out)
    return rows


def write_suite(board: SuiteBoard, text: str, out: Path, plots_on: bool = True) -> dict[str, Path]:
    """Write suite.md/.csv/.json (and suite_heatmap.png with ``plots_on``) atomically; return their paths."""
    paths = {"md": out / "suite.md", "csv": out / "suite.csv", "json": out / "suite.json"}
    atomic_write_text(paths["md"], text)
    atomic_write_text(paths["csv"], csv_text(csv_rows(board)))
    atomic_write_json(paths["json"], {**board.to_dict(), **provenance()})
    if plots_on:
        import matplotlib.pyplot as plt

        paths["heatmap"] = out / "suite_heatmap.png"
        figure = board.plot()
        with atomic_path(paths["heatmap"]) as tmp:
            figure.savefig(tmp, format="png", dpi=110, bbox_inches="tight")
        plt.close(figure)
    return paths

