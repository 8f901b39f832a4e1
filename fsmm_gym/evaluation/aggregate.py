"""Per-entry aggregates of episode metrics for the leaderboard, with 95% confidence intervals.

* Stability rate: fraction of episodes with ``EpisodeMetrics.stable``, with the Wilson
  score interval of a binomial proportion.
* IQM of ``EpisodeMetrics.force_error_rel``: the interquartile mean, i.e.
  ``scipy.stats.trim_mean(x, 0.25)`` (drop ``floor(n / 4)`` values at each end and
  average the rest, as rliable does), with a percentile-bootstrap interval stratified by
  task group: ``scipy.stats.bootstrap`` gets each stratum as a separate sample
  (``paired=False``), so every resample redraws each stratum's episodes from that stratum
  only and keeps its size. The default strata are the wall-stiffness decades.
* The same, per wall-stiffness decade (``stiffness_decades``: the shipped suites' 1e3-1e6 N/m,
  ``STIFFNESS_DECADES``, widened to every decade a suite's walls reach, so that an
  out-of-distribution suite with walls up to 3e6 N/m gets a ``1e6-1e7`` band; empty decades
  are left out).

Every interval uses a fixed seed, so results are reproducible to the last digit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import stats

from fsmm_gym.errors import InvalidParameterError
from fsmm_gym.evaluation.metrics import EpisodeMetrics

CONFIDENCE_LEVEL = 0.95  # -, two-sided level of every interval
N_RESAMPLES = 10_000  # -, bootstrap resamples
BOOTSTRAP_SEED = 0  # seed of numpy's default_rng for the bootstrap
_MAX_BATCH_ELEMENTS = 2_000_000  # resampled values held in memory at once
STIFFNESS_DECADES: tuple[tuple[str, float, float], ...] = (  # label, low, high (N/m)
    ("1e3-1e4", 1e3, 1e4),
    ("1e4-1e5", 1e4, 1e5),
    ("1e5-1e6", 1e5, 1e6),
)
_EDGE_RTOL = 1e-9  # relative tolerance at the outer decade edges (loguniform round-off)

Statistic = Callable[..., np.ndarray]


def iqm(x: np.ndarray, axis: int = -1) -> np.ndarray:
    """Interquartile mean along ``axis``: ``scipy.stats.trim_mean(x, 0.25, axis)``."""
    return stats.trim_mean(x, 0.25, axis=axis)


def wilson_interval(successes: int, n: int, confidence_level: float = CONFIDENCE_LEVEL) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion.

    Args:
        successes: Number of successes, 0..n.
        n: Number of trials, > 0.
        confidence_level: Two-sided level, in (0, 1).

    Returns:
        ``(low, high)``, within [0, 1].

    Raises:
        InvalidParameterError: ``n <= 0`` or ``successes`` outside 0..n.
    """
    if n <= 0:
        raise InvalidParameterError("n", n, "must be > 0")
    if not 0 <= successes <= n:
        raise InvalidParameterError("successes", successes, f"must lie in 0..{n}")
    z = float(stats.norm.ppf(0.5 + confidence_level / 2))
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def stratified_bootstrap_ci(
    strata: Sequence[np.ndarray],
    statistic: Statistic = iqm,
    *,
    confidence_level: float = CONFIDENCE_LEVEL,
    n_resamples: int = N_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> tuple[float, float]:
    """Percentile-bootstrap interval of a statistic of the pooled strata, resampled per stratum.

    Args:
        strata: One 1-D array of values per stratum (task group).
        statistic: ``statistic(x, axis)`` of the pooled values along ``axis`` (vectorized).
        confidence_level: Two-sided level, in (0, 1).
        n_resamples: Bootstrap resamples.
        seed: Seed of ``numpy.random.default_rng``.

    Returns:
        ``(low, high)``. Strata of one value are held fixed (their resample is themselves);
        if no stratum has two values, or all values are equal, both ends are the point value.

    Raises:
        InvalidParameterError: No values at all.
    """
    arrays = [np.asarray(s, dtype=np.float64).ravel() for s in strata]
    arrays = [a for a in arrays if a.size]
    if not arrays:
        raise InvalidParameterError("strata", strata, "must hold at least one value")
    pooled = np.concatenate(arrays)
    point = float(statistic(pooled, axis=-1))
    resampled = [a for a in arrays if a.size >= 2]
    if not resampled or np.ptp(pooled) == 0:
        return point, point
    fixed = np.concatenate([a for a in arrays if a.size == 1] or [np.zeros(0)])

    def pooled_statistic(*samples: np.ndarray, axis: int = -1) -> np.ndarray:
        moved = [np.moveaxis(s, axis, -1) for s in samples]
        shape = np.broadcast_shapes(*(m.shape[:-1] for m in moved))
        parts = [np.broadcast_to(m, shape + m.shape[-1:]) for m in moved]
        parts.append(np.broadcast_to(fixed, shape + fixed.shape))
        return statistic(np.concatenate(parts, axis=-1), axis=-1)

    batch = max(1, min(n_resamples, _MAX_BATCH_ELEMENTS // pooled.size))
    res = stats.bootstrap(tuple(resampled), pooled_statistic, n_resamples=n_resamples, batch=batch,
                          vectorized=True, paired=False, confidence_level=confidence_level,
                          method="percentile", rng=np.random.default_rng(seed))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


Decades = tuple[tuple[str, float, float], ...]


def stiffness_decades(wall_stiffness: Iterable[float]) -> Decades:
    """The decades of ``STIFFNESS_DECADES``, widened to span every wall in ``wall_stiffness`` (N/m).

    A wall within ``_EDGE_RTOL`` of a decade edge (loguniform round-off) does not open a
    new decade. Labels read ``1eA-1eB``.

    Raises:
        InvalidParameterError: A wall that is not a finite number > 0.
    """
    low, high = round(math.log10(STIFFNESS_DECADES[0][1])), round(math.log10(STIFFNESS_DECADES[-1][2]))
    tol = math.log10(1 + _EDGE_RTOL)
    for k in wall_stiffness:
        x = float(k)
        if not (math.isfinite(x) and x > 0):
            raise InvalidParameterError("wall_stiffness", k, "must be a finite number > 0 N/m")
        low, high = min(low, math.floor(math.log10(x) + tol)), max(high, math.ceil(math.log10(x) - tol))
    return tuple((f"1e{e}-1e{e + 1}", 10.0 ** e, 10.0 ** (e + 1)) for e in range(low, high))


def stiffness_decade(wall_stiffness: float, decades: Decades = STIFFNESS_DECADES) -> str:
    """Label of the entry of ``decades`` holding ``wall_stiffness`` (N/m).

    Each decade is ``[low, high)`` except the last, which is closed (``[1e5, 1e6]`` by default).

    Raises:
        InvalidParameterError: Outside the span of ``decades`` ([1e3, 1e6] N/m by default).
    """
    k = float(wall_stiffness)
    lo, hi = decades[0][1], decades[-1][2]
    if not (math.isfinite(k) and lo * (1 - _EDGE_RTOL) <= k <= hi * (1 + _EDGE_RTOL)):
        raise InvalidParameterError("wall_stiffness", wall_stiffness, f"must lie in [{lo:g}, {hi:g}] N/m")
    for label, _, high in decades[:-1]:
        if k < high:
            return label
    return decades[-1][0]


@dataclass(frozen=True)
class GroupSummary:
    """Aggregates over one group of episodes (all of an entry's, or one decade's).

    Attributes:
        n_episodes: Episodes in the group.
        n_stable: Stable episodes.
        stability_rate: ``n_stable / n_episodes``, dimensionless.
        stability_ci: Wilson 95% interval of the stability rate.
        iqm_force_error_rel: IQM of ``force_error_rel``, dimensionless.
        iqm_force_error_rel_ci: Stratified percentile-bootstrap 95% interval of the IQM.
        strata_sizes: Episodes per stratum used by the bootstrap.
    """

    n_episodes: int
    n_stable: int
    stability_rate: float
    stability_ci: tuple[float, float]
    iqm_force_error_rel: float
    iqm_force_error_rel_ci: tuple[float, float]
    strata_sizes: dict[str, int] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly dict (intervals as two-element lists)."""
        return {"n_episodes": self.n_episodes, "n_stable": self.n_stable,
                "stability_rate": self.stability_rate, "stability_ci": list(self.stability_ci),
                "iqm_force_error_rel": self.iqm_force_error_rel,
                "iqm_force_error_rel_ci": list(self.iqm_force_error_rel_ci),
                "strata_sizes": dict(self.strata_sizes)}


@dataclass(frozen=True)
class EntrySummary:
    """A leaderboard entry: aggregates over all its episodes and per wall-stiffness decade.

    Attributes:
        name: Entry (controller or agent) name.
        overall: Aggregates over every episode.
        by_decade: Aggregates per label of ``decades`` with at least one episode.
        decades: The wall-stiffness decades of the summary (``stiffness_decades``).
    """

    name: str
    overall: GroupSummary
    by_decade: dict[str, GroupSummary]
    decades: Decades = STIFFNESS_DECADES

    @property
    def stability_rate(self) -> float:
        return self.overall.stability_rate

    @property
    def iqm_force_error_rel(self) -> float:
        return self.overall.iqm_force_error_rel

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly dict: ``name``, the overall fields, and ``by_decade``."""
        return {"name": self.name, **self.overall.to_dict(),
                "by_decade": {label: g.to_dict() for label, g in self.by_decade.items()}}


def _group(metrics: Sequence[EpisodeMetrics], labels: Sequence[str], **kw: Any) -> GroupSummary:
    errors = np.array([m.force_error_rel for m in metrics], dtype=np.float64)
    n_stable = sum(bool(m.stable) for m in metrics)
    names = sorted(set(labels))
    strata = [errors[[lab == s for lab in labels]] for s in names]
    return GroupSummary(
        n_episodes=len(metrics), n_stable=n_stable, stability_rate=n_stable / len(metrics),
        stability_ci=wilson_interval(n_stable, len(metrics), kw.get("confidence_level", CONFIDENCE_LEVEL)),
        iqm_force_error_rel=float(iqm(errors)),
        iqm_force_error_rel_ci=stratified_bootstrap_ci(strata, iqm, **kw),
        strata_sizes={s: int(a.size) for s, a in zip(names, strata)})


def summarize_entry(
    name: str,
    metrics: Sequence[EpisodeMetrics],
    wall_stiffness: Sequence[float],
    strata: Sequence[str] | None = None,
    *,
    decades: Decades | None = None,
    confidence_level: float = CONFIDENCE_LEVEL,
    n_resamples: int = N_RESAMPLES,
    seed: int = BOOTSTRAP_SEED,
) -> EntrySummary:
    """Aggregate one entry's episodes.

    Args:
        name: Entry name.
        metrics: One ``EpisodeMetrics`` per episode.
        wall_stiffness: The episodes' wall stiffness, N/m.
        strata: Task-group label of each episode for the bootstrap (for example the suite
            part); default: the wall-stiffness decade.
        decades: The wall-stiffness decades (the same for every entry of a leaderboard);
            default: ``stiffness_decades(wall_stiffness)``.
        confidence_level: Two-sided level of the intervals.
        n_resamples: Bootstrap resamples.
        seed: Bootstrap seed (the same for every group).

    Returns:
        The summary; per-decade groups bootstrap within the given strata of that decade.

    Raises:
        InvalidParameterError: No episodes, or ``wall_stiffness``/``strata`` not one per
            episode, or a stiffness outside ``decades``.
    """
    n = len(metrics)
    if n == 0:
        raise InvalidParameterError("metrics", metrics, "must hold at least one episode")
    if len(wall_stiffness) != n:
        raise InvalidParameterError("wall_stiffness", len(wall_stiffness), f"must have one value per episode ({n})")
    if strata is not None and len(strata) != n:
        raise InvalidParameterError("strata", len(strata), f"must have one label per episode ({n})")
    decades = stiffness_decades(wall_stiffness) if decades is None else decades
    of_episode = [stiffness_decade(k, decades) for k in wall_stiffness]
    labels = [str(s) for s in strata] if strata is not None else of_episode
    kw = dict(confidence_level=confidence_level, n_resamples=n_resamples, seed=seed)
    by_decade = {}
    for label, _, _ in decades:
        idx = [i for i, d in enumerate(of_episode) if d == label]
        if idx:
            by_decade[label] = _group([metrics[i] for i in idx], [labels[i] for i in idx], **kw)
    return EntrySummary(name=name, overall=_group(metrics, labels, **kw), by_decade=by_decade, decades=decades)


def rank_entries(summaries: Iterable[EntrySummary]) -> list[EntrySummary]:
    """Leaderboard order, best first.

    Sorted by stability rate (higher first), then IQM relative force error (lower
    first), then name (alphabetical, so the order never depends on the input order).
    """
    return sorted(summaries, key=lambda s: (-s.stability_rate, s.iqm_force_error_rel, s.name))
