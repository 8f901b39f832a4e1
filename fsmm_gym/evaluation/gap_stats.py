"""The adaptation gap's statistics: arm scores, the two selections, the paired bootstrap, the gate.

* ``ArmScore``: an arm's stability rate (Wilson 95% CI) and IQM of ``force_error_rel``
  (stratified percentile bootstrap, ``fsmm_gym.evaluation.aggregate``) on a set of episodes.
* ``select_fixed``: the leaderboard rule over candidates (stability rate first, then IQM, then name).
* ``select_oracle``: per episode, the candidate that did best on it (stable first, then the
  lower error, then name). On the episodes it is chosen on this dominates every candidate on
  every episode, so its stability rate is at least any fixed candidate's, and at equal rates its
  IQM is at most theirs (an order statistic of values that are each no larger is no larger).
* ``paired_gap``: ``gap = IQM(fixed) - IQM(oracle)`` and ``gap / IQM(fixed)`` with a paired
  percentile bootstrap: each resample draws episode indices (within each stratum) once and
  scores both arms on the same episodes; also the stability-rate difference.
* ``gate_verdict``: admit / redesign / drop (docs/gap.md).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fsmm_gym.errors import InvalidParameterError
from fsmm_gym.evaluation.aggregate import (BOOTSTRAP_SEED, CONFIDENCE_LEVEL, N_RESAMPLES, iqm, stiffness_decade,
                                           stiffness_decades, stratified_bootstrap_ci, wilson_interval)

Records = Sequence[Mapping[str, Any]]
ADMIT, REDESIGN, DROP = "admit", "redesign", "drop"


def strata_labels(records: Records) -> list[str]:
    """The wall-stiffness decade of each episode (one stratum for all where no wall stiffness is drawn)."""
    walls = [r["params"].get("wall_stiffness") for r in records]
    if any(w is None for w in walls):
        return ["all"] * len(records)
    decades = stiffness_decades(walls)
    return [stiffness_decade(w, decades) for w in walls]


def _errors(records: Records) -> np.ndarray:
    return np.array([float(r["force_error_rel"]) for r in records], dtype=np.float64)


def _stable(records: Records) -> np.ndarray:
    return np.array([bool(r["stable"]) for r in records], dtype=bool)


@dataclass(frozen=True)
class ArmScore:
    name: str
    n_episodes: int
    n_stable: int
    stability_rate: float
    stability_ci: tuple[float, float]
    iqm: float
    iqm_ci: tuple[float, float]

    @classmethod
    def of(cls, name: str, records: Records, labels: Sequence[str] | None = None) -> ArmScore:
        if not records:
            raise InvalidParameterError("records", records, f"{name}: must hold at least one episode")
        labels = strata_labels(records) if labels is None else list(labels)
        errors, stable = _errors(records), _stable(records)
        strata = [errors[[lab == s for lab in labels]] for s in sorted(set(labels))]
        n, k = len(records), int(stable.sum())
        return cls(name, n, k, k / n, wilson_interval(k, n), float(iqm(errors)), stratified_bootstrap_ci(strata))

    def rank_key(self) -> tuple[float, float, str]:
        return -self.stability_rate, self.iqm, self.name

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "n_episodes": self.n_episodes, "n_stable": self.n_stable,
                "stability_rate": self.stability_rate, "stability_ci": list(self.stability_ci),
                "iqm_force_error_rel": self.iqm, "iqm_force_error_rel_ci": list(self.iqm_ci)}


def rank_candidates(records: Mapping[str, Records]) -> list[tuple[str, float, float]]:
    """``(name, stability rate, IQM)`` of every candidate, best first by the leaderboard rule."""
    rows = [(name, float(_stable(r).mean()), float(iqm(_errors(r)))) for name, r in records.items()]
    return sorted(rows, key=lambda x: (-x[1], x[2], x[0]))


def select_fixed(records: Mapping[str, Records]) -> str:
    """The candidate ranked best over all its episodes (module docstring)."""
    if not records:
        raise InvalidParameterError("records", records, "must hold at least one candidate")
    return rank_candidates(records)[0][0]


def select_oracle(records: Mapping[str, Records]) -> list[str]:
    """Per episode, the candidate best on it (module docstring); every candidate holds the same episodes."""
    names = sorted(records)
    if not names:
        raise InvalidParameterError("records", records, "must hold at least one candidate")
    n = len(records[names[0]])
    if any(len(records[c]) != n for c in names):
        raise InvalidParameterError("records", {c: len(r) for c, r in records.items()}, "must hold the same episodes")
    return [min(names, key=lambda c: (not records[c][i]["stable"], float(records[c][i]["force_error_rel"]), c))
            for i in range(n)]


@dataclass(frozen=True)
class PairedGap:
    gap: float
    gap_ci: tuple[float, float]
    rel_gap: float
    rel_gap_ci: tuple[float, float]
    stability_gap: float  # oracle rate - fixed rate
    stability_gap_ci: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        return {"gap": self.gap, "gap_ci": list(self.gap_ci), "rel_gap": self.rel_gap,
                "rel_gap_ci": list(self.rel_gap_ci),
                "stability_gap": self.stability_gap, "stability_gap_ci": list(self.stability_gap_ci)}


def _relative(gap: np.ndarray, base: np.ndarray) -> np.ndarray:
    """``gap / base``, 0 where ``base`` is 0 (both arms exact: nothing to gain)."""
    safe = np.where(base > 0, base, 1.0)
    return np.where(base > 0, gap / safe, 0.0)


def paired_gap(fixed_errors: Sequence[float], oracle_errors: Sequence[float], fixed_stable: Sequence[bool],
               oracle_stable: Sequence[bool], labels: Sequence[str] | None = None, *,
               confidence_level: float = CONFIDENCE_LEVEL, n_resamples: int = N_RESAMPLES,
               seed: int = BOOTSTRAP_SEED) -> PairedGap:
    """The gap and its paired, stratified percentile-bootstrap intervals (module docstring).

    Raises:
        InvalidParameterError: Arrays of different lengths, or no episodes.
    """
    f, o = np.asarray(fixed_errors, np.float64), np.asarray(oracle_errors, np.float64)
    fs, os_ = np.asarray(fixed_stable, np.float64), np.asarray(oracle_stable, np.float64)
    n = f.size
    labels = ["all"] * n if labels is None else list(labels)
    if n == 0 or not (o.size == fs.size == os_.size == len(labels) == n):
        raise InvalidParameterError("episodes", n, "every array needs one value per episode, and at least one")
    rng = np.random.default_rng(seed)
    groups = [np.flatnonzero([lab == s for lab in labels]) for s in sorted(set(labels))]
    idx = np.concatenate([g[rng.integers(0, g.size, (n_resamples, g.size))] for g in groups], axis=1)
    fi, oi = iqm(f[idx], axis=1), iqm(o[idx], axis=1)
    gaps, rels = fi - oi, _relative(fi - oi, fi)
    stab = os_[idx].mean(axis=1) - fs[idx].mean(axis=1)
    q = 100.0 * np.array([(1 - confidence_level) / 2, (1 + confidence_level) / 2])

    def ci(x: np.ndarray) -> tuple[float, float]:
        lo, hi = np.percentile(x, q)
        return float(lo), float(hi)

    point = float(iqm(f) - iqm(o))
    return PairedGap(point, ci(gaps), float(_relative(np.array(point), np.array(float(iqm(f))))), ci(rels),
                     float(os_.mean() - fs.mean()), ci(stab))


def solves(score: ArmScore, solved_iqm: float) -> bool:
    """The issue-18 test of a reference entry: no failures and an IQM below ``solved_iqm``."""
    return score.stability_rate == 1.0 and score.iqm < solved_iqm


def gate_verdict(fixed: ArmScore, oracle: ArmScore, gap: PairedGap, references: Sequence[ArmScore],
                 gate: Any) -> tuple[str, list[str]]:
    """``(verdict, reasons)``: admit only if the relative gap's CI lower bound reaches
    ``gate.rel_gap_ci_low_min``, the fixed law is not near-perfect, no reference solves the task and
    the oracle is stable on at least ``gate.oracle_stability_min`` of the episodes (else even
    per-episode tuning fails the stability test, and a stability-first ranking cannot see the
    force error); drop where the task is solved (by the fixed law or a reference) and the gap's CI
    upper bound is below the threshold too; redesign otherwise."""
    reasons = []
    pays = gap.rel_gap_ci[0] >= gate.rel_gap_ci_low_min
    if not pays:
        reasons.append(f"relative gap CI low {gap.rel_gap_ci[0]:.2f} < {gate.rel_gap_ci_low_min:g}")
    perfect = fixed.stability_rate == 1.0 and fixed.iqm < gate.near_perfect_iqm
    if perfect:
        reasons.append(f"fixed law near-perfect (IQM {fixed.iqm:.3f} [{fixed.iqm_ci[0]:.3f}, {fixed.iqm_ci[1]:.3f}], "
                       f"stable 1.00)")
    solved = [r for r in references if solves(r, gate.solved_iqm)]
    reasons += [f"solved by {r.name} (IQM {r.iqm:.3f}, stable 1.00)" for r in solved]
    failing = oracle.stability_rate < gate.oracle_stability_min
    if failing:
        reasons.append(f"even the oracle is stable on only {oracle.stability_rate:.2f} < {gate.oracle_stability_min:g} "
                       "of the episodes")
    if pays and not perfect and not solved and not failing:
        return ADMIT, [f"relative gap CI low {gap.rel_gap_ci[0]:.2f} >= {gate.rel_gap_ci_low_min:g}"]
    if (perfect or solved) and gap.rel_gap_ci[1] < gate.rel_gap_ci_low_min:
        return DROP, reasons
    return REDESIGN, reasons
