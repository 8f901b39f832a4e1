"""The suite board (issue 18): every entry on every task, ranked per task and across tasks (docs/suite.md).

Each task's leaderboard (``fsmm_gym.evaluation.leaderboard.run_leaderboard``, its entries ranked
by stability rate, then IQM relative force error) is a ``TaskRun``; ``suite_board`` sets them
side by side in a ``SuiteBoard``, which ``plot()`` draws as a heat map:

* **Normalized score** of an entry on a task: its IQM relative force error divided by that of
  ``REFERENCE_ENTRY`` (robust_force_fig4_7, the report's law as printed) on the same episodes:
  the reference's is 1.0, lower is better. An IQM below ``IQM_FLOOR`` counts as ``IQM_FLOOR``.
* **Across tasks**, over the *gated* tasks the entry ran on (those the adaptation-gap gate
  admitted, ``fsmm_gym.evaluation.suites.GATED_TASKS``; over every task of the run if it has none
  of them): the number of those tasks (more first: an entry that skipped part of the suite is
  not ranked against one that ran all of it), then the minimum of its stability rates (higher
  first), then their mean, then the geometric mean of its normalized scores (lower first), then
  its name. The other tasks are
  shown, each entry's cell and rank on them included, and not ranked on: a one-line retune
  solves them or adapting does not pay there (docs/gap.md).
* The score's 95% interval is a percentile bootstrap over episodes (``N_RESAMPLES``, fixed
  seed): each replicate redraws every task's episodes with replacement within their
  wall-stiffness decades (the strata of the per-task IQM intervals), the same draw for every
  entry and for the reference (they ran the same episodes: paired), recomputes each task's ratio
  (an entry's members pooled, as in its IQM) and their geometric mean.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from fsmm_gym.errors import InvalidParameterError
from fsmm_gym.evaluation.aggregate import BOOTSTRAP_SEED, CONFIDENCE_LEVEL, N_RESAMPLES, iqm, stiffness_decade
from fsmm_gym.evaluation.report import EntryResult, ranked
from fsmm_gym.evaluation.suites import GATED_TASKS, Suite

if TYPE_CHECKING:
    from matplotlib.figure import Figure

REFERENCE_ENTRY = "robust_force_fig4_7"  # the report's law as printed: normalized score 1.0 on every task
IQM_FLOOR = 1e-9  # -, a smaller IQM (a perfect tracker) counts as this, so that every ratio and log is finite
_MAX_BATCH_ELEMENTS = 2_000_000  # resampled values held in memory at once
SUITE_RANKING_RULE = ("over the gated tasks an entry ran on: the number of them (more first), then its lowest "
                      "stability rate (higher first), then its mean "
                      "stability rate (higher first), then the geometric mean of its normalized scores (lower "
                      "first), then entry name")
NORMALIZATION = (f"normalized score = IQM relative force error of the entry / that of {REFERENCE_ENTRY} on the "
                 "same task and episodes (1.0 for the reference; lower is better)")


@dataclass(frozen=True)
class TaskRun:
    """One task's leaderboard: the entries that ran, their episode records, and the entries that do not apply."""

    env_id: str
    slug: str
    suite: Suite
    results: list[EntryResult]
    records: list[dict[str, Any]]
    not_applicable: dict[str, str]  # entry name -> why
    wall_s: float


@dataclass(frozen=True)
class Cell:
    """One entry on one task: its rank there, stability rate, IQM relative force error and normalized score."""

    rank: int
    stability_rate: float
    iqm_force_error_rel: float
    score: float


@dataclass(frozen=True)
class SuiteRow:
    """One entry across the ranked tasks it ran on (``tasks``, slugs)."""

    entry: str
    tasks: tuple[str, ...]
    min_stability: float
    mean_stability: float
    score: float  # geometric mean of the normalized scores
    score_ci: tuple[float, float]


@dataclass(frozen=True)
class SuiteBoard:
    """The suite's numbers, computed once (``suite_board``); ``plot`` draws them, ``suite_run`` writes them."""

    suite: str
    tasks: tuple[TaskRun, ...]
    rows: tuple[SuiteRow, ...]  # ranked, best first
    cells: dict[tuple[str, str], Cell]  # (entry, task slug)
    ranked_on: tuple[str, ...]  # slugs of the tasks the rows aggregate (the gated ones of the run)

    def cell_text(self, entry: str, slug: str) -> str:
        """``score (stability rate)`` of a cell, or ``n/a``."""
        cell = self.cells.get((entry, slug))
        return "n/a" if cell is None else f"{cell.score:.2f} ({cell.stability_rate:.2f})"

    def plot(self, ax: Any = None) -> Figure:
        """Heat map, tasks x entries (suite rank order): colour = normalized score on a log scale, text = score
        and stability rate, grey = n/a. Returns the figure (drawn into ``ax`` where given)."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        names, slugs = [r.entry for r in self.rows], [t.slug for t in self.tasks]
        values = np.full((len(slugs), len(names)), np.nan)
        for (entry, slug), cell in self.cells.items():
            values[slugs.index(slug), names.index(entry)] = np.log2(cell.score)
        if ax is None:
            _, ax = plt.subplots(figsize=(1.0 * len(names) + 3.0, 0.6 * len(slugs) + 2.5))
        limit = max(1.0, float(np.nanmax(np.abs(values)))) if np.isfinite(values).any() else 1.0
        cmap = plt.get_cmap("RdYlGn_r").with_extremes(bad="0.85")
        image = ax.imshow(np.ma.masked_invalid(values), cmap=cmap, vmin=-limit, vmax=limit, aspect="auto")
        for i, slug in enumerate(slugs):
            for j, name in enumerate(names):
                cell = self.cells.get((name, slug))
                text = "n/a" if cell is None else f"{cell.score:.2f}\n{cell.stability_rate:.0%}"
                ax.text(j, i, text, ha="center", va="center", fontsize=6.5)
        ax.set_xticks(range(len(names)), [f"{k + 1}. {n}" for k, n in enumerate(names)], rotation=60, ha="right",
                      fontsize=7)
        ax.set_yticks(range(len(slugs)), [s if s in self.ranked_on else f"{s} † (not ranked on)" for s in slugs],
                      fontsize=8)
        ax.set_title(f"Suite `{self.suite}`: IQM force error / {REFERENCE_ENTRY}'s (text: score, stability rate)",
                     fontsize=9)
        bar = ax.figure.colorbar(image, ax=ax, label="normalized score, log scale (lower is better)", shrink=0.8)
        ticks = np.arange(-np.floor(limit), np.floor(limit) + 1)
        bar.set_ticks(ticks, labels=[f"{2.0 ** k:g}" for k in ticks])
        return ax.figure

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly dict of every number (cells as a list, n/a entries with their reasons)."""
        return {"suite": self.suite, "ranking_rule": SUITE_RANKING_RULE, "normalization": NORMALIZATION,
                "ranked_on": list(self.ranked_on),
                "reference_entry": REFERENCE_ENTRY, "confidence_level": CONFIDENCE_LEVEL, "n_resamples": N_RESAMPLES,
                "tasks": [{"slug": t.slug, "env_id": t.env_id, "suite": t.suite.to_dict(), "wall_s": t.wall_s,
                           "not_applicable": t.not_applicable} for t in self.tasks],
                "rows": [{"rank": k + 1, "entry": r.entry, "tasks": list(r.tasks), "min_stability": _number(r.min_stability),
                          "mean_stability": _number(r.mean_stability), "score": _number(r.score),
                          "score_ci": [_number(v) for v in r.score_ci]}
                         for k, r in enumerate(self.rows)],
                "cells": [{"entry": e, "task": s, "rank": c.rank, "stability_rate": c.stability_rate,
                           "iqm_force_error_rel": c.iqm_force_error_rel, "score": c.score}
                          for (e, s), c in self.cells.items()]}


def _number(value: float) -> float | None:
    """A row's aggregate for JSON: None where the entry ran on no ranked task (NaN)."""
    return None if np.isnan(value) else value


def _errors(run: TaskRun, entry: str) -> np.ndarray:
    """(members, episodes) relative force errors of ``entry`` on the task, episodes in suite order."""
    column = {ep.key: i for i, ep in enumerate(run.suite.episodes)}
    rows = [r for r in run.records if r["entry"] == entry]
    members = sorted({r["member"] for r in rows})
    out = np.full((len(members), len(column)), np.nan)
    for r in rows:
        out[members.index(r["member"]), column[r["key"]]] = float(r["metrics"]["force_error_rel"])
    return out


def _resampled_episodes(run: TaskRun, rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, episodes) episode indices: each row redraws every wall-stiffness decade's episodes from that decade."""
    decades = run.results[0].summary.decades
    walls = {r["key"]: float(r["params"]["wall_stiffness"]) for r in run.records}
    labels = np.array([stiffness_decade(walls[ep.key], decades) for ep in run.suite.episodes])
    out = np.empty((n, labels.size), np.int64)
    for label in np.unique(labels):
        where = np.flatnonzero(labels == label)
        out[:, where] = rng.choice(where, size=(n, where.size))
    return out


def _iqm_replicates(errors: np.ndarray, episodes: np.ndarray) -> np.ndarray:
    """(n,) IQMs of ``errors`` (members, episodes) over each row of resampled ``episodes`` (n, episodes)."""
    batch = max(1, _MAX_BATCH_ELEMENTS // errors.size)
    out = [iqm(np.moveaxis(errors[:, episodes[i:i + batch]], 0, 1).reshape(len(episodes[i:i + batch]), -1))
           for i in range(0, len(episodes), batch)]
    return np.concatenate(out)


def _log_ratios(run: TaskRun, names: Sequence[str], n_resamples: int, seed: int) -> dict[str, tuple[float, np.ndarray]]:
    """Per entry that ran on the task: (log normalized score, its n_resamples bootstrap replicates)."""
    episodes = _resampled_episodes(run, np.random.default_rng(seed), n_resamples)
    reference = _errors(run, REFERENCE_ENTRY)
    ref_point = max(float(iqm(reference.ravel())), IQM_FLOOR)
    ref_boot = np.maximum(_iqm_replicates(reference, episodes), IQM_FLOOR)
    out = {}
    for name in names:
        errors = _errors(run, name)
        point = np.log(max(float(iqm(errors.ravel())), IQM_FLOOR) / ref_point)
        out[name] = point, np.log(np.maximum(_iqm_replicates(errors, episodes), IQM_FLOOR) / ref_boot)
    return out


def suite_board(suite: str, runs: Sequence[TaskRun], n_resamples: int = N_RESAMPLES,
                seed: int = BOOTSTRAP_SEED, gated: Sequence[str] = GATED_TASKS) -> SuiteBoard:
    """The suite board of the task runs (module docstring); ``gated``: the env ids ranked on.

    Raises:
        InvalidParameterError: A task on which ``REFERENCE_ENTRY`` did not run.
    """
    ranked_on = tuple(r.slug for r in runs if r.env_id in gated) or tuple(r.slug for r in runs)
    cells: dict[tuple[str, str], Cell] = {}
    logs: dict[str, list[tuple[float, np.ndarray]]] = {}
    stability: dict[str, list[float]] = {}
    tasks: dict[str, list[str]] = {}
    for k, run in enumerate(runs):
        names = [r.entry.name for r in ranked(run.results)]
        if REFERENCE_ENTRY not in names:
            raise InvalidParameterError("entries", names, f"must include {REFERENCE_ENTRY} on task {run.slug} (the "
                                                          "normalized score's reference)")
        ratios = _log_ratios(run, names, n_resamples, seed + k)
        for rank, result in enumerate(ranked(run.results), start=1):
            name, overall = result.entry.name, result.summary.overall
            cells[name, run.slug] = Cell(rank, overall.stability_rate, overall.iqm_force_error_rel,
                                         float(np.exp(ratios[name][0])))
            if run.slug not in ranked_on:
                continue
            logs.setdefault(name, []).append(ratios[name])
            stability.setdefault(name, []).append(overall.stability_rate)
            tasks.setdefault(name, []).append(run.slug)
    alpha = 100 * (1 - CONFIDENCE_LEVEL) / 2
    rows = []
    for name, pairs in logs.items():
        boot = np.exp(np.mean([b for _, b in pairs], axis=0))
        low, high = np.percentile(boot, [alpha, 100 - alpha])
        rows.append(SuiteRow(name, tuple(tasks[name]), min(stability[name]), float(np.mean(stability[name])),
                             float(np.exp(np.mean([p for p, _ in pairs]))), (float(low), float(high))))
    rows.sort(key=lambda r: (-len(r.tasks), -r.min_stability, -r.mean_stability, r.score, r.entry))
    unranked = sorted({name for name, _ in cells} - set(logs))  # ran on no ranked task: listed last, by name
    rows += [SuiteRow(name, (), float("nan"), float("nan"), float("nan"), (float("nan"), float("nan")))
             for name in unranked]
    return SuiteBoard(suite, tuple(runs), tuple(rows), cells, ranked_on)
