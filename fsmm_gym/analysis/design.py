"""Designing the lag filter Q(s) = (τ1 s + 1)/(τ2 s + 1) for a box of base parameters.

The designer picks τ1 < τ2 so that contact is stable for every wall stiffness up to
``k_max`` for every base on a grid over the box, while keeping the admittance T(s) at
the nominal base as close as possible to the desired admittance G_d = 1/(m_d s² + K).

Definitions used here:

* Performance error: the relative H2 distance ||T − G_d||₂ / ||G_d||₂ at the nominal
  base, integrated numerically on a log frequency grid (dimensionless; 0 is perfect).
* Robust: for every base on the grid, T is stable in free space and its Nyquist plot has
  no negative-real-axis crossing (nor ω = 0 / ω → ∞ edge) with stiffness in (0, k_max];
  by continuity of the closed-loop roots in k this guarantees stability for all
  k in [0, k_max] (a sufficient form of :func:`~fsmm_gym.analysis.stability.analyze_contact_stability`).
* Compliance margin γ: the factor by which every base compliance G_b on the grid can
  be multiplied before the design stops being robust (found by a log scan over
  [1, ``margin_max``] refined by bisection; "worst case" because it is the smallest
  over the grid). γ = 2 means contact stays stable with bases twice as compliant;
  ``margin_db = 20 log10 γ``. The design is required to reach ``min_margin``.

Search: a grid over τ2 and τ1/τ2, candidates tried in increasing order of performance
error until one is robust, then a pattern search on (log τ2, log τ1/τ2).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsmm_gym.analysis._poly import ONE, S2, Poly, check_positive, check_range, eval_jw, padd, pmul, roots, tf_polys
from fsmm_gym.analysis.stability import crossing_free
from fsmm_gym.analysis.transfer import force_based_polys, lag_filter, position_based_polys
from fsmm_gym.errors import InvalidParameterError, LagFilterDesignError


@dataclass(frozen=True)
class BaseParameterBox:
    """Ranges of the base's modal parameters.

    Attributes:
        mass: (low, high) carried mass m_b, kg.
        natural_frequency_hz: (low, high) natural frequency f_b, Hz.
        damping_ratio: (low, high) damping ratio ζ_b, dimensionless.
    """

    mass: tuple[float, float]
    natural_frequency_hz: tuple[float, float]
    damping_ratio: tuple[float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", check_range("mass", self.mass))
        object.__setattr__(self, "natural_frequency_hz", check_range("natural_frequency_hz", self.natural_frequency_hz))
        object.__setattr__(self, "damping_ratio", check_range("damping_ratio", self.damping_ratio, positive=False))

    @property
    def nominal(self) -> tuple[float, float, float]:
        """The box centre (m_b kg, f_b Hz, ζ_b)."""
        (m0, m1), (f0, f1), (z0, z1) = self.mass, self.natural_frequency_hz, self.damping_ratio
        return 0.5 * (m0 + m1), 0.5 * (f0 + f1), 0.5 * (z0 + z1)

    def grid(self, n: int) -> list[tuple[float, float, float]]:
        """n evenly spaced values per axis (one where low == high): (m_b, f_b, ζ_b) triples."""
        if int(n) < 1:
            raise InvalidParameterError("n_base", n, "must be >= 1")
        axes = [np.unique(np.linspace(lo, hi, int(n) if hi > lo else 1))
                for lo, hi in (self.mass, self.natural_frequency_hz, self.damping_ratio)]
        return [tuple(map(float, p)) for p in itertools.product(*axes)]  # type: ignore[misc]


@dataclass(frozen=True)
class LagFilterDesign:
    """Result of :func:`design_lag_filter`.

    Attributes:
        tau1: Zero time constant τ1, s.
        tau2: Pole time constant τ2, s (> τ1).
        margin: Worst-case compliance margin γ over the base grid (see module doc);
            ``margin_max`` when the scan never failed.
        performance_error: Relative H2 error of T vs G_d at the nominal base with Q.
        performance_error_without_q: The same with Q = 1.
        robust_without_q: Whether Q = 1 is already robust over the base grid.
        base_grid: The (m_b kg, f_b Hz, ζ_b) points checked.
        robustness_checks: How many robustness checks (each over the whole base grid) ran.
    """

    tau1: float
    tau2: float
    margin: float
    performance_error: float
    performance_error_without_q: float
    robust_without_q: bool
    base_grid: list[tuple[float, float, float]] = field(repr=False)
    robustness_checks: int

    @property
    def margin_db(self) -> float:
        """Compliance margin in dB, 20 log10 γ."""
        return 20.0 * math.log10(self.margin)

    @property
    def filter(self) -> control.TransferFunction:
        """Q(s) = (τ1 s + 1)/(τ2 s + 1)."""
        return lag_filter(self.tau1, self.tau2)


def _base_polys(m_b: float, f_hz: float, zeta: float) -> tuple[Poly, Poly]:
    k_b = m_b * (2.0 * math.pi * f_hz) ** 2
    return ONE, np.array([m_b, 2.0 * zeta * math.sqrt(k_b * m_b), k_b])


class _Problem:
    """Everything the search evaluates repeatedly, precomputed as polynomials."""

    def __init__(self, m: float, m_d: float, K: object, G_s: object | None,
                 grid: list[tuple[float, float, float]], nominal: tuple[float, float, float], k_max: float) -> None:
        self.m, self.m_d, self.k_max = m, m_d, k_max
        self.K = tf_polys(K, "K")
        self.G_s = None if G_s is None else tf_polys(G_s, "G_s")
        self.bases = [_base_polys(*p) for p in grid]
        self.order = list(range(len(self.bases)))  # bases tried first when they failed last
        self.checks = 0
        nk, dk = self.K
        gd_num, gd_den = dk, padd(m_d * pmul(S2, dk), nk)
        nb, db = _base_polys(*nominal)
        mags = np.abs(np.concatenate([roots(gd_den), roots(db)]))
        mags = mags[mags > 0] if np.any(mags > 0) else np.ones(1)
        self.w = np.logspace(math.log10(mags.min()) - 3, math.log10(mags.max()) + 3, 1500)
        self.gd = eval_jw(gd_num, self.w) / eval_jw(gd_den, self.w)
        self.gd_norm = float(np.trapezoid(np.abs(self.gd) ** 2, self.w))
        self.nominal = (nb, db)

    def polys(self, base: tuple[Poly, Poly], q: tuple[Poly, Poly], gamma: float = 1.0) -> tuple[Poly, Poly]:
        g_b = (gamma * base[0], base[1])
        if self.G_s is None:
            return force_based_polys(self.m, self.m_d, self.K, g_b, q)
        return position_based_polys(self.m, self.m_d, self.K, self.G_s, g_b, q)

    def error(self, q: tuple[Poly, Poly]) -> float:
        num, den = self.polys(self.nominal, q)
        t = eval_jw(num, self.w) / eval_jw(den, self.w)
        return math.sqrt(float(np.trapezoid(np.abs(t - self.gd) ** 2, self.w)) / self.gd_norm)

    def robust(self, q: tuple[Poly, Poly], gammas: ArrayLike = (1.0,)) -> bool:
        self.checks += 1
        for gamma in np.atleast_1d(gammas):
            for pos, i in enumerate(self.order):
                if not crossing_free(*self.polys(self.bases[i], q, float(gamma)), self.k_max):
                    self.order.insert(0, self.order.pop(pos))
                    return False
        return True

    def margin(self, q: tuple[Poly, Poly], margin_max: float) -> float:
        scan = np.geomspace(1.0, margin_max, 25)
        good = 1.0
        for gamma in scan[1:]:
            if not self.robust(q, gamma):
                lo, hi = good, float(gamma)
                for _ in range(8):
                    mid = math.sqrt(lo * hi)
                    lo, hi = (mid, hi) if self.robust(q, mid) else (lo, mid)
                return lo
            good = float(gamma)
        return good


def _q(tau2: float, ratio: float) -> tuple[Poly, Poly]:
    return np.array([ratio * tau2, 1.0]), np.array([tau2, 1.0])


def design_lag_filter(
    m: float, m_d: float, K: control.TransferFunction, base_box: BaseParameterBox, *,
    G_s: object | None = None, nominal_base: tuple[float, float, float] | None = None, n_base: int = 3,
    tau2_values: ArrayLike | None = None, ratio_values: ArrayLike | None = None,
    min_margin: float = 1.5, margin_max: float = 100.0, k_max: float = 1e9, refine: bool = True,
) -> LagFilterDesign:
    """Choose Q(s) = (τ1 s + 1)/(τ2 s + 1) robust over a base box with the least performance loss.

    Args:
        m: End-effector mass, kg.
        m_d: Desired mass, kg.
        K: Impedance gain K(s) = b_d s + k_d.
        base_box: Ranges of the base mass, natural frequency and damping ratio.
        G_s: Servo controller for position-based control; ``None`` means force-based.
        nominal_base: (m_b kg, f_b Hz, ζ_b) where performance is measured; default the box centre.
        n_base: Grid points per base-parameter axis (n_base³ bases).
        tau2_values: Candidate τ2 values, s; default 15 log-spaced values with corner
            1/τ2 between f_min/200 and 20 f_max (in rad/s).
        ratio_values: Candidate τ1/τ2 values in (0, 1); default 12 log-spaced in [1e-3, 0.9].
        min_margin: Required compliance margin γ >= 1 (robust with every G_b scaled by it).
        margin_max: Upper end of the margin scan.
        k_max: Largest wall stiffness that must be stable, N/m.
        refine: Whether to refine the best grid point by a pattern search.

    Returns:
        A :class:`LagFilterDesign`.

    Raises:
        LagFilterDesignError: If no candidate on the grid is robust with ``min_margin``.
    """
    m, m_d = check_positive("m", m, "kg"), check_positive("m_d", m_d, "kg")
    k_max = check_positive("k_max", k_max, "N/m")
    min_margin = check_positive("min_margin", min_margin)
    margin_max = check_positive("margin_max", margin_max)
    if min_margin < 1.0 or margin_max < min_margin:
        raise InvalidParameterError("min_margin", min_margin,
                                    f"must satisfy 1 <= min_margin <= margin_max={margin_max}")
    grid = base_box.grid(n_base)
    nominal = base_box.nominal if nominal_base is None else _base_point(nominal_base)
    prob = _Problem(m, m_d, K, G_s, grid, nominal, k_max)
    w_lo = 2 * math.pi * base_box.natural_frequency_hz[0]
    w_hi = 2 * math.pi * base_box.natural_frequency_hz[1]
    tau2s = _values("tau2_values", tau2_values, np.geomspace(1 / (20 * w_hi), 200 / w_lo, 15), upper=math.inf)
    ratios = _values("ratio_values", ratio_values, np.geomspace(1e-3, 0.9, 12), upper=1.0)
    gammas = np.unique(np.geomspace(1.0, min_margin, 3))

    cands = sorted((prob.error(_q(t2, r)), t2, r) for t2 in tau2s for r in ratios)
    best = next(((e, t2, r) for e, t2, r in cands if prob.robust(_q(t2, r), gammas)), None)
    if best is None:
        raise LagFilterDesignError(
            f"no lag filter with tau2 in [{tau2s.min():.3g}, {tau2s.max():.3g}] s and tau1/tau2 in "
            f"[{ratios.min():.3g}, {ratios.max():.3g}] keeps contact stable up to k_max={k_max:g} N/m "
            f"with compliance margin {min_margin:g} over {len(grid)} bases"
        )
    if refine:
        best = _pattern_search(prob, best, gammas, _log_step(tau2s), _log_step(ratios))
    err, tau2, ratio = best
    q = _q(tau2, ratio)
    return LagFilterDesign(
        tau1=float(ratio * tau2), tau2=float(tau2), margin=prob.margin(q, margin_max),
        performance_error=float(err),
        performance_error_without_q=prob.error((ONE, ONE)), robust_without_q=prob.robust((ONE, ONE)),
        base_grid=grid, robustness_checks=prob.checks,
    )


def _base_point(p: tuple[float, float, float]) -> tuple[float, float, float]:
    m_b, f, z = p
    return check_positive("nominal m_b", m_b, "kg"), check_positive("nominal f_b", f, "Hz"), float(z)


def _values(name: str, given: ArrayLike | None, default: NDArray[np.float64], upper: float) -> NDArray[np.float64]:
    v = default if given is None else np.atleast_1d(np.asarray(given, dtype=float))
    if v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0) or np.any(v >= upper):
        raise InvalidParameterError(name, given, f"must be a non-empty array of values in (0, {upper:g})")
    return v


def _log_step(v: NDArray[np.float64]) -> float:
    return float(np.log(v.max() / v.min()) / (v.size - 1)) if v.size > 1 else math.log(2.0)


def _pattern_search(prob: _Problem, best: tuple[float, float, float], gammas: NDArray[np.float64],
                    step_t: float, step_r: float) -> tuple[float, float, float]:
    """Coordinate search in (log τ2, log τ1/τ2); moves must stay robust and lower the error."""
    err, t2, r = best
    st, sr = step_t / 2, step_r / 2
    for _ in range(5):
        improved = True
        while improved:
            improved = False
            for dt, dr in ((st, 0), (-st, 0), (0, sr), (0, -sr), (st, sr), (-st, -sr), (st, -sr), (-st, sr)):
                t2n, rn = t2 * math.exp(dt), min(r * math.exp(dr), 0.999)
                if rn >= 0.999 and r >= 0.999:
                    continue
                e = prob.error(_q(t2n, rn))
                if e < err and prob.robust(_q(t2n, rn), gammas):
                    err, t2, r, improved = e, t2n, rn, True
                    break
        st, sr = st / 2, sr / 2
    return err, t2, r
