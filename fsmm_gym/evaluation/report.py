"""Leaderboard tables from episode records: Markdown, CSV, JSON (compute; plots.py draws)."""

from __future__ import annotations

import csv
import io
import platform
import subprocess
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from fsmm_gym.evaluation.aggregate import Decades, EntrySummary, iqm, rank_entries, summarize_entry
from fsmm_gym.evaluation.entries import Entry
from fsmm_gym.evaluation.metrics import EpisodeMetrics
from fsmm_gym.evaluation.suites import Suite, stable_hash
from fsmm_gym.io import atomic_write_json, atomic_write_text
from fsmm_gym.platform_info import platform_fingerprint

RANKING_RULE = ("stability rate (higher first), then interquartile mean of the relative force error "
                "(lower first), then entry name")
PACKAGES = ("fsmm-gym", "gymnasium", "mujoco", "numba", "llvmlite", "stable-baselines3", "torch", "numpy", "scipy",
            "control")


@dataclass(frozen=True)
class EntryResult:
    """One entry's aggregates, its members' spread and its stiffness-sweep outcome."""

    entry: Entry
    summary: EntrySummary
    member_iqm: dict[str, float]  # per training seed
    member_stability: dict[str, float]
    sweep: list[tuple[float, bool]]  # (wall stiffness N/m, stable), members pooled: all stable
    medians: dict[str, float | None]  # settling_time_s is None when the median episode did not settle
    predicted_unstable: list[tuple[float, float]] | None  # sampled linear model of the rig
    predicted_unstable_1d: list[tuple[float, float]] | None = None  # the report's 1-D approximation


def _wall(record: dict[str, Any]) -> float:
    return float(record["params"]["wall_stiffness"])


def summarize(entry: Entry, records: list[dict[str, Any]],
              predicted: tuple[list[tuple[float, float]] | None, list[tuple[float, float]] | None] = (None, None),
              decades: Decades | None = None) -> EntryResult:
    """One entry's result from its episode records.

    ``predicted``: the (sampled rig model, report 1-D model) unstable ranges of an analytical
    entry. ``decades``: the leaderboard's wall-stiffness bands, the same for every entry (default:
    those of this entry's walls, ``fsmm_gym.evaluation.aggregate.stiffness_decades``).
    """
    metrics = [EpisodeMetrics.from_dict(r["metrics"]) for r in records]
    summary = summarize_entry(entry.name, metrics, [_wall(r) for r in records], decades=decades)
    members: dict[str, list[EpisodeMetrics]] = {}
    for r, m in zip(records, metrics):
        members.setdefault(r["member"], []).append(m)
    member_iqm = {k: float(iqm(np.array([m.force_error_rel for m in v]))) for k, v in members.items()}
    member_stab = {k: sum(m.stable for m in v) / len(v) for k, v in members.items()}
    sweep: dict[float, bool] = {}
    for r, m in zip(records, metrics):
        if r["part"] == "stiffness_sweep":
            sweep[_wall(r)] = sweep.get(_wall(r), True) and bool(m.stable)
    medians = {name: float(np.median([getattr(m, name) for m in metrics]))
               for name in ("overshoot_pct", "base_acc_rms_m_s2", "saturation_fraction")}
    medians["settling_time_s"] = median_settling_time(metrics)
    medians["contact_losses_mean"] = float(np.mean([m.contact_losses for m in metrics]))
    medians["constraint_violation_s_mean"] = float(np.mean([m.constraint_violation_s for m in metrics]))
    return EntryResult(entry, summary, member_iqm, member_stab, sorted(sweep.items()), medians, *predicted)


def median_settling_time(metrics: list[EpisodeMetrics]) -> float | None:
    """Median settling time after the force step, s, or None if the median episode did not settle.

    An episode that did not settle counts as slower than every settled one (its
    ``settling_time_s`` is only the time left in the episode, see
    ``fsmm_gym.evaluation.metrics``), so the median is None when half of the episodes or
    more did not settle.
    """
    median = float(np.median([m.settling_time_s if m.settled else np.inf for m in metrics]))
    return median if np.isfinite(median) else None


def _seconds(value: float | None) -> str:
    return "not settled" if value is None else f"{value:.2f}"


def ranked(results: list[EntryResult]) -> list[EntryResult]:
    order = {s.name: i for i, s in enumerate(rank_entries(r.summary for r in results))}
    return sorted(results, key=lambda r: order[r.entry.name])


def _ci(lo_hi: tuple[float, float], fmt: str = "{:.3f}") -> str:
    return f"[{fmt.format(lo_hi[0])}, {fmt.format(lo_hi[1])}]"


def _spread(values: dict[str, float]) -> str:
    if len(values) < 2:
        return ""
    v = np.array(list(values.values()))
    return f"{v.mean():.3f} ± {v.std(ddof=1):.3f} (n={len(v)})"


def _ranges(ranges: list[tuple[float, float]] | None) -> str:
    if ranges is None:
        return "n/a"
    return "none" if not ranges else "; ".join(f"{a:.3g}–{b:.3g}" for a, b in ranges)


def table_rows(results: list[EntryResult]) -> list[dict[str, Any]]:
    rows = []
    for rank, r in enumerate(ranked(results), start=1):
        o = r.summary.overall
        row = {"rank": rank, "entry": r.entry.name, "kind": r.entry.kind, "members": len(r.member_iqm),
               "episodes": o.n_episodes, "stability_rate": o.stability_rate,
               "stability_ci_low": o.stability_ci[0], "stability_ci_high": o.stability_ci[1],
               "iqm_force_error_rel": o.iqm_force_error_rel,
               "iqm_ci_low": o.iqm_force_error_rel_ci[0], "iqm_ci_high": o.iqm_force_error_rel_ci[1],
               "seed_iqm_mean_std": _spread(r.member_iqm), "seed_stability_mean_std": _spread(r.member_stability)}
        for label, _, _ in r.summary.decades:
            g = r.summary.by_decade.get(label)
            row[f"iqm_{label}"] = g.iqm_force_error_rel if g else float("nan")
            row[f"stable_{label}"] = g.stability_rate if g else float("nan")
        row.update({f"median_{k}" if not k.endswith("mean") else k: v for k, v in r.medians.items()})
        rows.append(row)
    return rows


def markdown(results: list[EntryResult], suite: Suite, timing: str | None = None) -> str:
    """The leaderboard as Markdown; ``timing`` (``RunWork.summary``: the run's wall time against its
    ideal) closes it."""
    decades = results[0].summary.decades
    lines = [f"# Leaderboard — suite `{suite.name}` ({len(suite.episodes)} episodes per member, {suite.env_id})", "",
             f"Ranking: {RANKING_RULE}. Intervals are 95% (Wilson for the stability rate; stratified bootstrap "
             "by wall-stiffness decade for the IQM). Cost: the episode's time in violation of the envs' "
             "constraints (contact lost after 0.5 s, force above 80 N, base acceleration above 1 m/s²; "
             "a diverged episode costs its remaining time), the sum of info['cost'] times the agent step.", "",
             "| # | entry | stable | 95% CI | IQM rel. force error | 95% CI | seeds: IQM mean ± sd | "
             + " | ".join(f"IQM {d[0]} N/m" for d in decades) + " | median settling s | median base acc RMS m/s² | mean cost s |",
             "|---|---|---|---|---|---|---|" + "---|" * len(decades) + "---|---|---|"]
    for row in table_rows(results):
        per_decade = " | ".join(f"{row[f'iqm_{d[0]}']:.3f}" for d in decades)
        lines.append(f"| {row['rank']} | {row['entry']} | {row['stability_rate']:.3f} | "
                     f"{_ci((row['stability_ci_low'], row['stability_ci_high']), '{:.2f}')} | "
                     f"{row['iqm_force_error_rel']:.3f} | {_ci((row['iqm_ci_low'], row['iqm_ci_high']))} | "
                     f"{row['seed_iqm_mean_std']} | {per_decade} | {_seconds(row['median_settling_time_s'])} | "
                     f"{row['median_base_acc_rms_m_s2']:.3f} | {row['constraint_violation_s_mean']:.3f} |")
    lines += ["", "## Wall-stiffness sweep (nominal rig)", "",
              "Measured: sweep stiffnesses (N/m) at which the episode was not stable. Predicted, for analytical "
              "entries: the unstable ranges of the sampled linear model of the nominal rig as the env runs it "
              "(fsmm_gym.evaluation.prediction), and of the report's 1-D approximation (continuous T(s)).", "",
              "| entry | measured unstable at | predicted: sampled rig model | predicted: report's 1-D model |",
              "|---|---|---|---|"]
    for r in ranked(results):
        bad = [f"{k:.3g}" for k, ok in r.sweep if not ok]
        lines.append(f"| {r.entry.name} | {', '.join(bad) or 'none'} | {_ranges(r.predicted_unstable)} | "
                     f"{_ranges(r.predicted_unstable_1d)} |")
    if timing is not None:
        lines += ["", timing]
    return "\n".join(lines) + "\n"


def csv_text(rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def episode_rows(records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per episode record: identity, ``param_*`` (sorted), metrics (``EpisodeMetrics`` order).

    The column order is fixed, so it does not depend on whether a record was just
    computed or read back from the cache (whose JSON has sorted keys).
    """
    rows = []
    for r in records:
        row = {k: r[k] for k in ("entry", "member", "suite", "part", "index", "seed")}
        row.update({f"param_{k}": v for k, v in sorted(r["params"].items())})
        metrics = EpisodeMetrics.from_dict(r["metrics"]).to_dict()
        row.update({k: (";".join(v) if isinstance(v, list) else v) for k, v in metrics.items()})
        rows.append(row)
    return rows


def provenance() -> dict[str, Any]:
    """Package versions, Python, git commit and the platform fingerprint a report was made with."""
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True,
                                cwd=Path(__file__).parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = None
    return {"packages": versions, "python": platform.python_version(), "git_commit": commit,
            "platform": platform_fingerprint()}


def write_reports(results: list[EntryResult], records: list[dict[str, Any]], suite: Suite, out_dir: str | Path,
                  timing: str | None = None) -> dict[str, Path]:
    """Write leaderboard.md/.csv/.json and episodes.csv atomically; return their paths."""
    out = Path(out_dir)
    rows = table_rows(results)
    configs = [r.entry.config() | {"source": r.entry.source} for r in ranked(results)]
    doc = {"suite": suite.to_dict(), "entries": configs, "ranking_rule": RANKING_RULE, "rows": rows,
           "summaries": [r.summary.to_dict() for r in ranked(results)],
           "sweep": {r.entry.name: {"measured": r.sweep, "predicted_unstable": r.predicted_unstable,
                                    "predicted_unstable_1d": r.predicted_unstable_1d} for r in ranked(results)},
           "config_hash": stable_hash([suite.to_dict()["hash"], configs]), **provenance()}
    paths = {"md": out / "leaderboard.md", "csv": out / "leaderboard.csv", "json": out / "leaderboard.json",
             "episodes": out / "episodes.csv"}
    atomic_write_text(paths["md"], markdown(results, suite, timing))
    atomic_write_text(paths["csv"], csv_text(rows))
    atomic_write_json(paths["json"], doc)
    atomic_write_text(paths["episodes"], csv_text(episode_rows(records)))
    return paths
