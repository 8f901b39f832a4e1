"""Contact stability against a wall of unknown stiffness (report §3.5, NOTES.md).

A wall of stiffness k (N/m) closes the loop F_e = −k X_e around the admittance
T(s) = X_e/F_e = num/den, so the contact's characteristic polynomial is
``den(s) + k num(s)``. Its roots move continuously with k; they can only change half
plane where one of them crosses the imaginary axis, i.e. where T(jω) = −1/k (the
Nyquist plot of T crossing the negative real axis at −α gives the marginal stiffness
k = 1/α), or through infinity where the leading coefficient of den + k num vanishes.

:func:`analyze_contact_stability` collects those boundary stiffnesses (a dense log grid
of ω with root refinement, plus the real roots of Im[num(jω)·conj(den(jω))] so that
narrow pairs of crossings are not missed, plus the ω = 0 and ω → ∞ edges), then decides
each interval between them by the closed-loop poles at its log midpoint. The pole test
is the ground truth; the crossings only say where to look.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from fsmm_gym.analysis._poly import Poly, check_positive, eval_jw, padd, rhp, roots, tf_polys, trim
from fsmm_gym.errors import FreeSpaceUnstableError, InvalidParameterError

_POINTS_PER_DECADE = 300
_DEDUP_RTOL = 1e-4


@dataclass(frozen=True)
class Crossing:
    """One crossing of the negative real axis by the Nyquist plot of T(s).

    Attributes:
        omega: Frequency ω where T(jω) is real and negative, rad/s.
        stiffness: Marginal wall stiffness k = −1/T(jω), N/m.
    """

    omega: float
    stiffness: float


@dataclass(frozen=True)
class ContactStabilityResult:
    """Result of :func:`analyze_contact_stability`.

    Attributes:
        unstable_ranges: Disjoint, sorted closed intervals (k_lo, k_hi) of wall stiffness
            (N/m) inside [k_min, k_max] for which the contact is unstable; empty means
            stable for every k in [k_min, k_max].
        crossings: Every negative-real-axis crossing found (ω > 0), sorted by ω, including
            those whose stiffness lies outside [k_min, k_max].
        critical_stiffness: The smallest unstable stiffness in [k_min, k_max] (N/m), or
            ``None`` when there is none.
        free_space_poles: Poles of T(s) (k = 0), rad/s.
        k_min: Lower end of the analysed stiffness range, N/m.
        k_max: Upper end of the analysed stiffness range, N/m.
    """

    unstable_ranges: list[tuple[float, float]]
    crossings: tuple[Crossing, ...]
    critical_stiffness: float | None
    free_space_poles: NDArray[np.complex128]
    k_min: float
    k_max: float

    @property
    def stable(self) -> bool:
        """True when the contact is stable for every stiffness in [k_min, k_max]."""
        return not self.unstable_ranges


def _omega_grid(num: Poly, den: Poly) -> NDArray[np.float64]:
    """A log grid of ω spanning three decades beyond every pole and zero magnitude."""
    mags = np.abs(np.concatenate([roots(num), roots(den)]))
    mags = mags[mags > 0]
    lo, hi = (mags.min(), mags.max()) if mags.size else (1.0, 1.0)
    lo_d, hi_d = math.log10(lo) - 3.0, math.log10(hi) + 3.0
    return np.logspace(lo_d, hi_d, int((hi_d - lo_d) * _POINTS_PER_DECADE) + 1)


def _jw_parts(p: Poly) -> tuple[Poly, Poly]:
    """Real polynomials (in ω) of Re p(jω) and Im p(jω)."""
    n = p.size - 1
    c = p * (1j ** np.arange(n, -1, -1))
    return trim(c.real), trim(c.imag)


def _imag_roots(num: Poly, den: Poly) -> list[float]:
    """Positive real roots of Im[num(jω) conj(den(jω))], a real polynomial in ω."""
    nr, ni = _jw_parts(num)
    dr, di = _jw_parts(den)
    im = padd(np.polymul(ni, dr), -np.polymul(nr, di))
    if not np.any(im):
        return []
    r = roots(im)
    keep = (np.abs(r.imag) <= 1e-7 * np.abs(r)) & (r.real > 0)
    return sorted(float(x) for x in r[keep].real)


def find_crossings(num: Poly, den: Poly) -> list[Crossing]:
    """All ω > 0 with T(jω) = num/den real and negative, with their stiffness −1/T(jω).

    Args:
        num: Numerator of T, highest power first.
        den: Denominator of T, highest power first.
    """

    def im_t(w: float) -> float:
        return float((np.polyval(num, 1j * w) / np.polyval(den, 1j * w)).imag)

    w = _omega_grid(num, den)
    t = eval_jw(num, w) / eval_jw(den, w)
    sgn = np.sign(t.imag)
    found: list[float] = list(w[sgn == 0])
    for i in np.flatnonzero(sgn[:-1] * sgn[1:] < 0):
        found.append(brentq(im_t, w[i], w[i + 1], xtol=1e-14 * w[i], rtol=1e-14, maxiter=200))
    for w0 in _imag_roots(num, den):  # catches pairs of crossings closer than the grid spacing
        if all(abs(w0 - f) > _DEDUP_RTOL * f for f in found):
            a, b = w0 * (1 - 1e-6), w0 * (1 + 1e-6)
            found.append(brentq(im_t, a, b, xtol=1e-15 * w0) if im_t(a) * im_t(b) < 0 else w0)
    out: list[Crossing] = []
    for w0 in sorted(found):
        t0 = complex(np.polyval(num, 1j * w0) / np.polyval(den, 1j * w0))
        if np.isfinite(t0.real) and t0.real < 0.0 and abs(t0.imag) <= 1e-6 * abs(t0):
            out.append(Crossing(float(w0), -1.0 / t0.real))
    return out


def contact_poles(T: control.TransferFunction, stiffness: float) -> NDArray[np.complex128]:
    """Closed-loop poles of 1 + k T(s) = 0 (roots of den + k num), rad/s.

    Args:
        T: Admittance X_e/F_e, m/N.
        stiffness: Wall stiffness k, N/m, >= 0.
    """
    num, den = tf_polys(T, "T")
    k = float(stiffness)
    if not (math.isfinite(k) and k >= 0):
        raise InvalidParameterError("stiffness", stiffness, "must be finite and >= 0 N/m")
    return roots(padd(den, k * num))


def _unstable_at(num: Poly, den: Poly, k: float) -> bool:
    return rhp(roots(padd(den, k * num))).size > 0


def _edge_stiffnesses(num: Poly, den: Poly) -> list[float]:
    """Stiffnesses where a root sits at s = 0 (ω = 0) or passes through infinity."""
    out = []
    if num[-1] != 0.0 and den[-1] != 0.0 and -den[-1] / num[-1] > 0:
        out.append(-den[-1] / num[-1])  # T(0) < 0: den(0) + k num(0) = 0
    if num.size == den.size and -den[0] / num[0] > 0:
        out.append(-den[0] / num[0])  # leading coefficient of den + k num vanishes
    return out


def analyze_contact_stability(
    T: control.TransferFunction, k_min: float = 1e-2, k_max: float = 1e9
) -> ContactStabilityResult:
    """Wall stiffnesses k in [k_min, k_max] for which contact through T(s) is unstable.

    Args:
        T: Admittance X_e/F_e (m/N) of the controlled end-effector, stable in free space.
        k_min: Smallest wall stiffness analysed, N/m, > 0.
        k_max: Largest wall stiffness analysed, N/m, > k_min.

    Returns:
        A :class:`ContactStabilityResult`.

    Raises:
        FreeSpaceUnstableError: If T has a pole in the open right half-plane.
        InvalidParameterError: If T or the stiffness range is invalid.
    """
    num, den = tf_polys(T, "T")
    k_min, k_max = check_positive("k_min", k_min, "N/m"), check_positive("k_max", k_max, "N/m")
    if k_min >= k_max:
        raise InvalidParameterError("k_min", k_min, f"must be < k_max={k_max!r} N/m")
    poles = roots(den)
    bad = rhp(poles)
    if bad.size:
        raise FreeSpaceUnstableError(np.round(bad, 6).tolist())
    crossings = tuple(find_crossings(num, den))
    cuts = {c.stiffness for c in crossings} | set(_edge_stiffnesses(num, den))
    edges = [k_min, *sorted(k for k in cuts if k_min < k < k_max), k_max]
    ranges: list[tuple[float, float]] = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        if _unstable_at(num, den, math.sqrt(lo * hi)):
            if ranges and ranges[-1][1] == lo:
                ranges[-1] = (ranges[-1][0], hi)
            else:
                ranges.append((lo, hi))
    return ContactStabilityResult(
        unstable_ranges=ranges,
        crossings=crossings,
        critical_stiffness=ranges[0][0] if ranges else None,
        free_space_poles=poles,
        k_min=k_min,
        k_max=k_max,
    )


def unstable_stiffness_ranges(
    T: control.TransferFunction, k_min: float = 1e-2, k_max: float = 1e9
) -> list[tuple[float, float]]:
    """The unstable wall-stiffness intervals (N/m) of :func:`analyze_contact_stability`.

    An empty list means the contact is stable for every k in [k_min, k_max].
    """
    return analyze_contact_stability(T, k_min, k_max).unstable_ranges


def crossing_free(num: Poly, den: Poly, k_max: float) -> bool:
    """Fast sufficient test (used by the Q designer): free-space stable and no boundary in range.

    If T is stable at k = 0 and no crossing or edge stiffness lies in (0, k_max], no
    closed-loop root can reach the right half-plane for any k in [0, k_max].
    """
    if rhp(roots(den)).size:
        return False
    ks = [c.stiffness for c in find_crossings(num, den)] + _edge_stiffnesses(num, den)
    return not any(0.0 < k <= k_max for k in ks)
