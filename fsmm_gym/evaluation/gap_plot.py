"""The adaptation-gap figure: per task, the IQM error of each arm and the relative gap, with 95% CIs."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from fsmm_gym.io import atomic_path

if TYPE_CHECKING:
    from fsmm_gym.evaluation.gap import GapTable

VERDICT_COLORS = {"admit": "tab:green", "redesign": "tab:orange", "drop": "tab:red"}


def plot_gap(table: GapTable, path: str | Path) -> Path:
    """Left: IQM of ``force_error_rel`` of the fixed law, the oracle and the reference entries per task
    (open markers: stability rate below 1); right: the relative gap with its CI, the gate's threshold
    dashed, colored by verdict. PNG or SVG at ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = table.rows
    n = max(len(rows), 1)
    fig, (left, right) = plt.subplots(1, 2, figsize=(12.0, 1.0 + 0.8 * n), sharey=True)
    y = np.arange(len(rows))[::-1]
    names = ["fixed", "oracle", *(ref.name for ref in rows[0].references)] if rows else []
    offsets = np.linspace(-0.3, 0.3, max(len(names), 1))
    for k, name in enumerate(names):
        scores = [(r.fixed if k == 0 else r.oracle if k == 1 else r.references[k - 2]) for r in rows]
        x = np.array([s.iqm for s in scores])
        err = np.array([[s.iqm - s.iqm_ci[0] for s in scores], [s.iqm_ci[1] - s.iqm for s in scores]])
        color = f"C{k}"
        left.errorbar(x, y + offsets[k], xerr=np.maximum(err, 0), fmt="none", ecolor=color, capsize=2)
        full = np.array([s.stability_rate == 1.0 for s in scores])
        left.plot(x[full], (y + offsets[k])[full], "o", color=color, label=name)
        left.plot(x[~full], (y + offsets[k])[~full], "o", mfc="white", color=color)
    left.axvline(table.config["gate"]["solved_iqm"], color="grey", ls=":", lw=1)
    left.set_xscale("log")
    left.set_xlabel("IQM relative force error (95% CI; open: stability < 1)")
    left.set_yticks(y, [r.env_id for r in rows])
    if names:
        left.legend(fontsize=8, loc="best")
    for yi, r in zip(y, rows):
        g = r.gap
        xerr = [[max(g.rel_gap - g.rel_gap_ci[0], 0)], [max(g.rel_gap_ci[1] - g.rel_gap, 0)]]
        right.errorbar([g.rel_gap], [yi], xerr=xerr,
                       fmt="s", color=VERDICT_COLORS.get(r.verdict, "k"), capsize=3)
        right.annotate(r.verdict, (g.rel_gap_ci[1], yi), xytext=(4, 0), textcoords="offset points", va="center",
                       fontsize=8)
    if rows:  # room for the verdicts right of the intervals
        top = max(max(r.gap.rel_gap_ci[1] for r in rows), table.config["gate"]["rel_gap_ci_low_min"])
        right.set_xlim(right=top + 0.2)
    right.axvline(table.config["gate"]["rel_gap_ci_low_min"], color="k", ls="--", lw=1, label="gate threshold")
    right.axvline(0.0, color="grey", lw=0.8)
    right.set_xlabel("relative gap (IQM fixed - IQM oracle) / IQM fixed, paired 95% CI")
    right.legend(fontsize=8, loc="lower right")
    fig.suptitle(f"Adaptation gap: one fixed tuning vs per-episode oracle ({table.config['name']})")
    path = Path(path)
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=path.suffix.lstrip(".") or "png", dpi=120, bbox_inches="tight")
    finally:
        plt.close(fig)
    return path
