"""Leaderboard figures and tables that read right: one style per entry, a legend for the sweep,
and "not settled" rather than a time for entries whose median episode does not settle."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from fsmm_gym.evaluation import plots
from fsmm_gym.evaluation.entries import Entry
from fsmm_gym.evaluation.metrics import EpisodeMetrics
from fsmm_gym.evaluation.report import markdown, summarize, table_rows
from fsmm_gym.evaluation.suites import load_suite

N_ENTRIES = 12  # more than a 10-colour cycle holds
METRICS = EpisodeMetrics(stable=True, diverged=False, force_error_rms_n=1.0, force_error_rel=0.05, settled=True,
                         settling_time_s=0.4, overshoot_pct=5.0, contact_losses=0, base_acc_rms_m_s2=0.05,
                         peak_force_n=30.0, saturation_fraction=0.0, constraint_violation_s=0.0, oscillation_rms_n=0.1, oscillation_ratio=1.0,
                         base_acc_growth_ratio=1.0, instability_reasons=())


def _records(name: str, stable_share: float, settled_share: float = 1.0, n: int = 12) -> list[dict]:
    out = []
    for i, k in enumerate(np.logspace(3, 6, n)):
        m = dataclasses.replace(METRICS, stable=i < stable_share * n, settled=i < settled_share * n,
                                settling_time_s=0.4 if i < settled_share * n else 2.0)
        out.append({"entry": name, "member": "single", "part": "randomized" if i % 3 else "stiffness_sweep",
                    "index": i, "seed": i, "key": f"k{i}", "params": {"wall_stiffness": float(k)},
                    "metrics": m.to_dict()})
    return out


@pytest.fixture(scope="module")
def twelve():
    names = [f"entry_{i:02d}" for i in range(N_ENTRIES)]
    records = {n: _records(n, stable_share=1.0 - i / 24) for i, n in enumerate(names)}
    results = [summarize(Entry(name=n, kind="baseline", baseline="robust_force_fig4_7"), records[n]) for n in names]
    return names, results, records


def test_twelve_entries_get_distinct_colours_and_markers():
    styles = plots.entry_styles([f"e{i}" for i in range(N_ENTRIES)])
    colours = {c for c, _ in styles.values()}
    markers = {m for _, m in styles.values()}
    assert len(colours) == N_ENTRIES and len(markers) == N_ENTRIES


def test_stability_figure_draws_each_entry_in_its_style_and_explains_the_sweep(twelve):
    names, results, records = twelve
    fig = plots.stability_figure(results, records)
    ax = fig.axes[0]
    curves = {line.get_label(): line for line in ax.get_lines() if line.get_label() in names}
    assert set(curves) == set(names)
    assert len({to_rgba(line.get_color()) for line in curves.values()}) == N_ENTRIES
    assert len({(to_rgba(line.get_color()), line.get_marker()) for line in curves.values()}) == N_ENTRIES
    sweeps = [line for line in ax.get_lines() if line.get_linestyle() == "None" and line.get_label().startswith("_")]
    assert len(sweeps) == N_ENTRIES
    by_style = {(to_rgba(c.get_color()), c.get_marker()) for c in curves.values()}
    assert all((to_rgba(s.get_color()), s.get_marker()) in by_style for s in sweeps)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert plots.SWEEP_LABEL in legend and set(names) <= set(legend)


def test_markdown_says_not_settled_when_the_median_episode_did_not_settle():
    suite = load_suite("quick")
    slow = summarize(Entry(name="slow", kind="baseline", baseline="force_fig4_5"), _records("slow", 1.0, 0.25))
    fast = summarize(Entry(name="fast", kind="baseline", baseline="robust_force_fig4_7"), _records("fast", 1.0, 0.75))
    text = markdown([slow, fast], suite)
    row = {line.split(" | ")[1]: line for line in text.splitlines() if line.startswith("| ") and " | " in line}
    assert "| not settled |" in row["slow"] and "2.00" not in row["slow"]
    assert "| 0.40 |" in row["fast"]
    assert {r["entry"]: r["median_settling_time_s"] for r in table_rows([slow, fast])} == {"slow": None, "fast": 0.4}
