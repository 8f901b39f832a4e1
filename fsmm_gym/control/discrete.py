"""Discrete SISO LTI filters for the control loop: Tustin discretization and one recursion.

Every continuous block of a law (``fsmm_gym.control.law``: ``Q⁻¹``, the acceleration filter, the
position-based force filters) is discretized **once** with the bilinear (Tustin) transform
``s = (2/T)(z - 1)/(z + 1)`` through ``scipy.signal.cont2discrete(..., method="bilinear")``,
without frequency pre-warping. Tustin keeps a stable filter stable, maps the DC gain exactly
(``z = 1`` <-> ``s = 0``) and, at ``T = 1 ms``, warps frequencies by ``tan(wT/2)/(wT/2) - 1``:
0.08 % at 100 rad/s (16 Hz), far above every corner of these filters (0.3-100 rad/s) and the
base modes (5-10 Hz).

A discretized filter is *packed* into a parameter vector (``pack_filter``: order, ``b_0..b_n``,
``a_1..a_n``) and runs as a direct-form-II-transposed recursion, ``filter_step``, compiled; a
filter started on a live signal starts from the steady state of its first input
(``filter_reset``), so that it does not kick. ``DiscreteFilter`` is the same recursion for one
signal from Python (tests, analysis).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.signal import cont2discrete

from fsmm_gym.errors import InvalidParameterError

DISCRETIZATION_METHOD = "bilinear"
MAX_ORDER = 3
N_FILTER = 1 + (MAX_ORDER + 1) + MAX_ORDER  # order, b_0..b_3, a_1..a_3


@dataclass(frozen=True)
class Block:
    """A continuous SISO transfer function ``num(s)/den(s)`` (highest power first), per axis.

    The blocks of a law (``fsmm_gym.control.law.ImpedanceLaw``) and of a ``DiscreteFilter``; defined here,
    below the law, because discretizing one is this module's job.
    """

    num: tuple[float, ...]
    den: tuple[float, ...]


def tustin(num: Sequence[float], den: Sequence[float], dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """``(b, a)`` of ``num(s)/den(s)`` at period ``dt_s``: ``b_0..b_n`` and ``a_1..a_n`` (``a_0 = 1``).

    Raises:
        InvalidParameterError: For an improper or degenerate transfer function or ``dt_s <= 0``.
    """
    num_c = np.trim_zeros(np.asarray(num, dtype=float), "f")
    den_c = np.trim_zeros(np.asarray(den, dtype=float), "f")
    if not (math.isfinite(dt_s) and dt_s > 0):
        raise InvalidParameterError("dt_s", dt_s, "must be a finite number > 0")
    if den_c.size == 0 or not np.all(np.isfinite(den_c)) or not np.all(np.isfinite(num_c)):
        raise InvalidParameterError("den", list(den), "must be finite with a nonzero leading coefficient")
    if num_c.size > den_c.size:
        raise InvalidParameterError("num", list(num), f"transfer function is improper (den={list(den)})")
    if num_c.size == 0:
        num_c = np.zeros(1)
    if den_c.size == 1:  # a static gain: nothing to discretize
        return np.array([num_c[-1] / den_c[0]]), np.zeros(0)
    numd, dend, _ = cont2discrete((num_c, den_c), dt_s, method=DISCRETIZATION_METHOD)
    b, a = np.atleast_1d(np.squeeze(numd)), np.asarray(dend, dtype=float)
    b = np.concatenate([np.zeros(a.size - b.size), b])
    return b / a[0], (a / a[0])[1:]


def pack_filter(block: Block, dt_s: float, out: np.ndarray, offset: int) -> None:
    """Discretize ``block`` and write it into ``out[offset:offset + N_FILTER]``."""
    b, a = tustin(block.num, block.den, dt_s)
    if a.size > MAX_ORDER:
        raise InvalidParameterError("den", list(block.den), f"order {a.size} exceeds {MAX_ORDER}")
    out[offset:offset + N_FILTER] = 0.0
    out[offset] = a.size
    out[offset + 1:offset + 1 + b.size] = b
    out[offset + 2 + MAX_ORDER:offset + 2 + MAX_ORDER + a.size] = a


@njit(cache=True)
def filter_step(p, off, z, zoff, u):
    """Feed one sample to the packed filter ``p[off:]`` with state ``z[zoff:]``; return its output."""
    n = int(p[off])
    b, a = off + 1, off + 2 + MAX_ORDER
    if n == 0:
        return p[b] * u
    y = p[b] * u + z[zoff]
    for i in range(n - 1):
        z[zoff + i] = p[b + i + 1] * u - p[a + i] * y + z[zoff + i + 1]
    z[zoff + n - 1] = p[b + n] * u - p[a + n - 1] * y
    return y


@njit(cache=True)
def steady_gain(p, off):
    """The packed filter's gain at ``z = 1`` (its DC gain); inf or nan if it integrates."""
    n = int(p[off])
    b, a = off + 1, off + 2 + MAX_ORDER
    sb, sa = 0.0, 0.0
    for i in range(n + 1):
        sb += p[b + i]
    for i in range(n):
        sa += p[a + i]
    return sb / (1.0 + sa)


@njit(cache=True)
def filter_reset(p, off, z, zoff, u0):
    """Set the state to the steady state of a constant input ``u0`` (the next output is the DC gain times ``u0``)."""
    n = int(p[off])
    b, a = off + 1, off + 2 + MAX_ORDER
    y0 = steady_gain(p, off) * u0
    acc = 0.0
    for i in range(n - 1, -1, -1):  # z_i = sum_{j > i} (b_j u0 - a_j y0)
        acc += p[b + i + 1] * u0 - p[a + i] * y0
        z[zoff + i] = acc


class DiscreteFilter:
    """``y = G(s) u`` discretized at period ``dt_s``; call ``step(u)`` once per period.

    Args:
        num: Numerator coefficients of ``G(s)``, highest power of ``s`` first.
        den: Denominator coefficients, highest power first; ``len(num) <= len(den)`` (proper).
        dt_s: Sampling period (s).

    Raises:
        InvalidParameterError: For an improper, degenerate or too high-order transfer function,
            or ``dt_s <= 0``.
    """

    def __init__(self, num: Sequence[float], den: Sequence[float], dt_s: float) -> None:
        block = Block(tuple(float(x) for x in num), tuple(float(x) for x in den))
        self._p = np.zeros(N_FILTER)
        pack_filter(block, dt_s, self._p, 0)
        self.num, self.den, self.dt_s = block.num, block.den, float(dt_s)
        self.order = int(self._p[0])
        self.b = tuple(self._p[1:2 + self.order].tolist())  # b0..bn of z^0..z^-n
        self.a = tuple(self._p[2 + MAX_ORDER:2 + MAX_ORDER + self.order].tolist())  # a1..an
        self._z = np.zeros(MAX_ORDER)

    @property
    def dc_gain(self) -> float:
        """``G(0)`` of the continuous filter (the discrete filter's gain at ``z = 1`` is the same)."""
        num, den = np.trim_zeros(np.asarray(self.num), "f"), np.trim_zeros(np.asarray(self.den), "f")
        if den[-1] == 0.0:
            return math.inf if num.size and num[-1] != 0.0 else math.nan
        return float(num[-1] / den[-1]) if num.size else 0.0

    def reset(self, u0: float | None = None) -> None:
        """Zero state, or (``u0`` given) the steady state of a constant input ``u0``.

        Raises:
            InvalidParameterError: If ``u0`` is given and the filter has a pole at ``s = 0``.
        """
        self._z[:] = 0.0
        if u0 is None or self.order == 0:
            return
        if not math.isfinite(steady_gain(self._p, 0)):
            raise InvalidParameterError("u0", u0, "the filter integrates; it has no steady state")
        filter_reset(self._p, 0, self._z, 0, float(u0))

    def step(self, u: float) -> float:
        """Feed one sample, return the filter output at the same instant."""
        return filter_step(self._p, 0, self._z, 0, float(u))
