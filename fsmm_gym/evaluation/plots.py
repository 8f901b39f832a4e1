"""Leaderboard figures (matplotlib, Agg): drawn from computed results, written atomically."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fsmm_gym.evaluation.report import EntryResult, ranked  # noqa: E402
from fsmm_gym.evaluation.trace import EpisodeTrace  # noqa: E402
from fsmm_gym.io import atomic_path  # noqa: E402

STIFFNESS_BINS = np.logspace(3, 6, 7)  # N/m, edges of the binned stability curve


def _save(fig: plt.Figure, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix.lstrip("."), dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def stability_vs_stiffness(results: list[EntryResult], records: dict[str, list[dict]], path: Path) -> Path:
    """Stability rate of the randomized episodes per stiffness bin, and the sweep outcomes."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    centers = np.sqrt(STIFFNESS_BINS[:-1] * STIFFNESS_BINS[1:])
    for r in ranked(results):
        recs = [x for x in records[r.entry.name] if x["part"] != "stiffness_sweep"]
        k = np.array([x["params"]["wall_stiffness"] for x in recs])
        ok = np.array([x["metrics"]["stable"] for x in recs], dtype=float)
        idx = np.digitize(k, STIFFNESS_BINS[1:-1])
        rate = [ok[idx == i].mean() if np.any(idx == i) else np.nan for i in range(len(centers))]
        (line,) = ax.semilogx(centers, rate, "-o", label=r.entry.name)
        if r.sweep:
            ks, st = zip(*r.sweep)
            ax.semilogx(ks, np.array(st, dtype=float) * 1.04 - 0.02, "x", color=line.get_color(), alpha=0.7)
    ax.set_xlabel("wall stiffness (N/m)")
    ax.set_ylabel("stability rate")
    ax.set_ylim(-0.08, 1.08)
    ax.set_title("Contact stability vs wall stiffness (lines: randomized episodes; x: nominal-rig sweep)")
    ax.legend(fontsize=7, loc="lower left")
    ax.grid(True, which="both", alpha=0.3)
    return _save(fig, path)


def force_error_distributions(results: list[EntryResult], records: dict[str, list[dict]], path: Path) -> Path:
    order = ranked(results)
    data = [[x["metrics"]["force_error_rel"] for x in records[r.entry.name]] for r in order]
    fig, ax = plt.subplots(figsize=(8, 0.45 * len(order) + 1.5))
    ax.boxplot(data, orientation="horizontal", whis=(5, 95), showfliers=True, flierprops={"markersize": 2})
    ax.set_yticks(range(1, len(order) + 1), [r.entry.name for r in order], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("relative force error after the step (RMS / target)")
    ax.set_title("Force-error distributions (box: quartiles, whiskers: 5-95%)")
    ax.grid(True, axis="x", alpha=0.3)
    return _save(fig, path)


def example_traces(traces: dict[str, EpisodeTrace], title: str, path: Path) -> Path:
    """Contact force and base acceleration (X) of one episode for each named entry."""
    fig, (ax_f, ax_a) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for name, tr in traces.items():
        (line,) = ax_f.plot(tr.time_s, tr.contact_force, lw=0.8, label=name)
        ax_a.plot(tr.time_s, tr.base_acceleration[:, 0], lw=0.8, color=line.get_color())
    first = next(iter(traces.values()))
    ax_f.plot(first.time_s, first.target_force, "k--", lw=0.8, label="target")
    ax_f.set_ylabel("contact force (N)")
    ax_a.set_ylabel("base acceleration X (m/s²)")
    ax_a.set_xlabel("time (s)")
    ax_f.set_title(title)
    ax_f.legend(fontsize=8)
    for ax in (ax_f, ax_a):
        ax.grid(True, alpha=0.3)
    return _save(fig, path)
