"""Leaderboard figures (matplotlib, Agg): drawn from computed results, written atomically."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from fsmm_gym.evaluation.report import EntryResult, ranked  # noqa: E402
from fsmm_gym.evaluation.trace import EpisodeTrace  # noqa: E402
from fsmm_gym.io import atomic_path  # noqa: E402

STIFFNESS_BINS = np.logspace(3, 6, 7)  # N/m, edges of the binned stability curve
MARKERS = ("o", "s", "^", "v", "D", "P", "X", "*", "<", ">", "h", "p")
SWEEP_LABEL = "nominal-rig sweep (hollow): top = stable, bottom = not"


def _save(fig: plt.Figure, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=path.suffix.lstrip("."), dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def entry_styles(names: list[str]) -> dict[str, tuple[tuple[float, float, float, float], str]]:
    """A colour and a marker for each entry, in the given (rank) order.

    Colours are tab20's, its 10 dark shades first and then its 10 light ones, so that up to
    20 entries have a colour of their own; markers cycle through ``MARKERS``, so that the
    (colour, marker) pairs of up to 60 entries differ and entries 1 and 11 (the same hue,
    dark and light) differ in marker too.
    """
    palette = plt.get_cmap("tab20").colors
    colours = palette[0::2] + palette[1::2]
    return {name: (tuple(colours[i % len(colours)]) + (1.0,), MARKERS[i % len(MARKERS)]) for i, name in enumerate(names)}


def stability_figure(results: list[EntryResult], records: dict[str, list[dict]]) -> plt.Figure:
    """The figure of ``stability_vs_stiffness`` (not saved)."""
    fig, ax = plt.subplots(figsize=(10, 4.5))
    centers = np.sqrt(STIFFNESS_BINS[:-1] * STIFFNESS_BINS[1:])
    order = ranked(results)
    styles = entry_styles([r.entry.name for r in order])
    for r in order:
        colour, marker = styles[r.entry.name]
        recs = [x for x in records[r.entry.name] if x["part"] != "stiffness_sweep"]
        k = np.array([x["params"]["wall_stiffness"] for x in recs])
        ok = np.array([x["metrics"]["stable"] for x in recs], dtype=float)
        idx = np.digitize(k, STIFFNESS_BINS[1:-1])
        rate = [ok[idx == i].mean() if np.any(idx == i) else np.nan for i in range(len(centers))]
        ax.semilogx(centers, rate, "-", marker=marker, color=colour, label=r.entry.name)
        if r.sweep:
            ks, st = zip(*r.sweep)
            ax.semilogx(ks, np.array(st, dtype=float) * 1.04 - 0.02, ls="none", marker=marker, color=colour,
                        markerfacecolor="none", alpha=0.8)
    keys = [Line2D([], [], color="grey", marker="o", ls="-", label="randomized episodes: stability rate per bin"),
            Line2D([], [], color="grey", marker="o", markerfacecolor="none", ls="none",
                   label=SWEEP_LABEL)]
    handles, _ = ax.get_legend_handles_labels()
    ax.set_xlabel("wall stiffness (N/m)")
    ax.set_ylabel("stability rate")
    ax.set_ylim(-0.08, 1.08)
    ax.set_title("Contact stability vs wall stiffness")
    ax.legend(handles=keys + handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(True, which="both", alpha=0.3)
    return fig


def stability_vs_stiffness(results: list[EntryResult], records: dict[str, list[dict]], path: Path) -> Path:
    """Stability rate of the randomized episodes per stiffness bin, and the sweep outcomes."""
    return _save(stability_figure(results, records), path)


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
