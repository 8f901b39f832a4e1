"""Polynomial helpers and input checks shared by the analysis modules (private).

Polynomials are 1-D float arrays of coefficients, highest power first (the
``numpy.polyval`` / ``control.tf`` convention).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsmm_gym.errors import InvalidParameterError

Poly = NDArray[np.float64]

S2: Poly = np.array([1.0, 0.0, 0.0])  # s²
ONE: Poly = np.array([1.0])
_CANCEL_RTOL = 1e-12  # a sum this small against its terms is an exact cancellation


def trim(p: ArrayLike) -> Poly:
    """Drop leading zero coefficients (keeps at least one coefficient)."""
    a = np.atleast_1d(np.asarray(p, dtype=float))
    nz = np.flatnonzero(a)
    return a[nz[0]:].copy() if nz.size else np.zeros(1)


def pmul(*ps: ArrayLike) -> Poly:
    """Product of polynomials."""
    out = ONE
    for p in ps:
        out = np.convolve(out, np.asarray(p, dtype=float))
    return trim(out)


def padd(*ps: ArrayLike) -> Poly:
    """Sum of polynomials; coefficients that cancel to round-off become exact zeros."""
    arrs = [np.atleast_1d(np.asarray(p, dtype=float)) for p in ps]
    n = max(a.size for a in arrs)
    padded = np.array([np.pad(a, (n - a.size, 0)) for a in arrs])
    total = padded.sum(axis=0)
    scale = np.abs(padded).sum(axis=0)
    total[np.abs(total) <= _CANCEL_RTOL * scale] = 0.0
    return trim(total)


def strip_common_s(num: Poly, den: Poly) -> tuple[Poly, Poly]:
    """Cancel the factors s^k common to ``num`` and ``den`` (exact: trailing zeros)."""
    while num.size > 1 and den.size > 1 and num[-1] == 0.0 and den[-1] == 0.0:
        num, den = num[:-1], den[:-1]
    return num, den


def make_tf(num: ArrayLike, den: ArrayLike) -> control.TransferFunction:
    """A ``control.TransferFunction`` from polynomials, s^k cancelled and denominator monic."""
    n, d = strip_common_s(trim(num), trim(den))
    if not np.any(d):
        raise InvalidParameterError("denominator", d.tolist(), "is identically zero")
    lead = d[0]
    return control.tf(n / lead, d / lead)


def tf_polys(G: object, name: str) -> tuple[Poly, Poly]:
    """(num, den) of a SISO continuous-time transfer function, or raise naming ``name``.

    A real number is accepted as a static gain.
    """
    if isinstance(G, (int, float, np.floating, np.integer)) and not isinstance(G, bool):
        g = check_finite(name, G)
        return np.array([g]), ONE.copy()
    if not isinstance(G, control.TransferFunction):
        raise InvalidParameterError(name, G, "must be a control.TransferFunction (or a real number)")
    if G.ninputs != 1 or G.noutputs != 1:
        raise InvalidParameterError(name, G, "must be single-input single-output")
    if G.dt not in (0, None):
        raise InvalidParameterError(name, G, "must be continuous-time")
    num, den = (trim(np.asarray(c[0][0], dtype=float)) for c in control.tfdata(G))
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise InvalidParameterError(name, G, "has non-finite coefficients")
    if not np.any(den):
        raise InvalidParameterError(name, G, "has a zero denominator")
    return num, den


def check_finite(name: str, value: object) -> float:
    """``value`` as a finite float, or raise InvalidParameterError."""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidParameterError(name, value, "must be a real number") from None
    if not math.isfinite(x):
        raise InvalidParameterError(name, value, "must be finite")
    return x


def check_positive(name: str, value: object, unit: str = "") -> float:
    """``value`` as a finite float > 0, or raise InvalidParameterError."""
    x = check_finite(name, value)
    if x <= 0.0:
        raise InvalidParameterError(name, value, f"must be > 0 {unit}".rstrip())
    return x


def check_nonnegative(name: str, value: object, unit: str = "") -> float:
    """``value`` as a finite float >= 0, or raise InvalidParameterError."""
    x = check_finite(name, value)
    if x < 0.0:
        raise InvalidParameterError(name, value, f"must be >= 0 {unit}".rstrip())
    return x


def check_range(name: str, bounds: Sequence[float], *, positive: bool = True) -> tuple[float, float]:
    """A closed interval (low, high) with low <= high, both finite (and > 0 if ``positive``)."""
    try:
        lo, hi = bounds
    except (TypeError, ValueError):
        raise InvalidParameterError(name, bounds, "must be a pair (low, high)") from None
    check = check_positive if positive else check_nonnegative
    lo, hi = check(f"{name}[0]", lo), check(f"{name}[1]", hi)
    if lo > hi:
        raise InvalidParameterError(name, bounds, "low must not exceed high")
    return lo, hi


def eval_jw(p: Poly, omega: NDArray[np.float64]) -> NDArray[np.complex128]:
    """p(jω) for an array of frequencies ω (rad/s)."""
    return np.polyval(p, 1j * omega)


def roots(p: Poly) -> NDArray[np.complex128]:
    """Roots of ``p``, computed with a frequency scaling that balances the coefficients.

    Exact zero roots (trailing zero coefficients) are returned as exact zeros.
    """
    p = trim(p)
    k = 0
    while p.size > 1 and p[-1] == 0.0:
        p, k = p[:-1], k + 1
    n = p.size - 1
    zeros = np.zeros(k, dtype=complex)
    if n <= 0:
        return zeros
    sigma = abs(p[-1] / p[0]) ** (1.0 / n)
    scaled = p * sigma ** np.arange(n, -1, -1.0)
    scaled = scaled / np.max(np.abs(scaled))
    return np.concatenate([np.roots(scaled).astype(complex) * sigma, zeros])


def rhp(r: NDArray[np.complex128], rtol: float = 1e-9) -> NDArray[np.complex128]:
    """The roots of ``r`` in the open right half-plane (with a relative tolerance)."""
    return r[r.real > rtol * np.maximum(1.0, np.abs(r))]
