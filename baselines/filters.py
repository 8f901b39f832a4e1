"""Discrete SISO LTI filters for the 1 kHz control loop, in plain Python floats.

Every continuous transfer function of the baselines (the lag filter's inverse ``Q^-1``, the
acceleration filter ``D``, the position-based force filter ``G_s G_f``) is discretized **once**,
at construction, with the bilinear (Tustin) transform ``s = (2/T)(z - 1)/(z + 1)`` through
``scipy.signal.cont2discrete(..., method="bilinear")``, without frequency pre-warping. Tustin
keeps a stable filter stable, maps the DC gain exactly (``z = 1`` <-> ``s = 0``) and, at
``T = 1 ms``, warps frequencies by ``tan(wT/2)/(wT/2) - 1``: 0.08 % at 100 rad/s (16 Hz), far
above every corner of these filters (0.3-100 rad/s) and the base modes (5-10 Hz).
``tests/test_baselines.py`` checks the per-tick code against ``scipy.signal.lsim`` of the
continuous filter and the DC gain.

Each tick runs a direct-form-II-transposed recursion over Python floats (no NumPy: about 1 µs
per filter and tick).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.signal import cont2discrete

from fsmm_gym.errors import InvalidParameterError

DISCRETIZATION_METHOD = "bilinear"


class DiscreteFilter:
    """``y = G(s) u`` discretized at period ``dt_s``; call ``step(u)`` once per period.

    Args:
        num: Numerator coefficients of ``G(s)``, highest power of ``s`` first.
        den: Denominator coefficients, highest power first; ``len(num) <= len(den)`` (proper).
        dt_s: Sampling period (s).

    Raises:
        InvalidParameterError: For an improper or degenerate transfer function or ``dt_s <= 0``.
    """

    def __init__(self, num: Sequence[float], den: Sequence[float], dt_s: float) -> None:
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
        self.num, self.den, self.dt_s = tuple(num_c.tolist()), tuple(den_c.tolist()), float(dt_s)
        self.order = den_c.size - 1
        if self.order == 0:  # a static gain: nothing to discretize
            b, a = np.array([num_c[-1] / den_c[0]]), np.ones(1)
        else:
            numd, dend, _ = cont2discrete((num_c, den_c), dt_s, method=DISCRETIZATION_METHOD)
            b, a = np.atleast_1d(np.squeeze(numd)), np.asarray(dend, dtype=float)
            b = np.concatenate([np.zeros(a.size - b.size), b])
            b, a = b / a[0], a / a[0]
        self.b: tuple[float, ...] = tuple(float(x) for x in b)  # b0..bn of z^0..z^-n
        self.a: tuple[float, ...] = tuple(float(x) for x in a[1:])  # a1..an (a0 = 1)
        self._z = [0.0] * self.order
        if self.order in (1, 2):  # the same recursion without the loop (the common cases)
            self._b0, self._b1, self._a1 = self.b[0], self.b[1], self.a[0]
            if self.order == 2:
                self._b2, self._a2 = self.b[2], self.a[1]
            self.step = self._step1 if self.order == 1 else self._step2  # type: ignore[method-assign]

    @property
    def dc_gain(self) -> float:
        """``G(0)`` of the continuous filter (the discrete filter's gain at ``z = 1`` is the same)."""
        if self.den[-1] == 0.0:
            return math.inf if self.num[-1] != 0.0 else math.nan
        return self.num[-1] / self.den[-1]

    def reset(self, u0: float | None = None) -> None:
        """Zero state, or (``u0`` given) the steady state of a constant input ``u0``.

        The steady state makes the next output ``dc_gain * u0`` when the input stays ``u0``,
        which is what a filter switched in, or started, on a live signal should do (bumpless).

        Raises:
            InvalidParameterError: If ``u0`` is given and the filter has a pole at ``s = 0``.
        """
        if u0 is None or self.order == 0:
            self._z = [0.0] * self.order
            return
        gain = sum(self.b) / (1.0 + sum(self.a))
        if not math.isfinite(gain):
            raise InvalidParameterError("u0", u0, "the filter integrates; it has no steady state")
        y0 = gain * u0
        z = [0.0] * self.order
        acc = 0.0
        for i in range(self.order - 1, -1, -1):  # z_i = sum_{j > i} (b_j u0 - a_j y0)
            acc += self.b[i + 1] * u0 - self.a[i] * y0
            z[i] = acc
        self._z = z

    def step(self, u: float) -> float:
        """Feed one sample, return the filter output at the same instant."""
        b, a, z, n = self.b, self.a, self._z, self.order
        if n == 0:
            return b[0] * u
        y = b[0] * u + z[0]
        for i in range(n - 1):
            z[i] = b[i + 1] * u - a[i] * y + z[i + 1]
        z[n - 1] = b[n] * u - a[n - 1] * y
        return y

    def _step1(self, u: float) -> float:  # ``step`` unrolled for order 1
        z = self._z
        y = self._b0 * u + z[0]
        z[0] = self._b1 * u - self._a1 * y
        return y

    def _step2(self, u: float) -> float:  # ``step`` unrolled for order 2
        z = self._z
        y = self._b0 * u + z[0]
        z[0] = self._b1 * u - self._a1 * y + z[1]
        z[1] = self._b2 * u - self._a2 * y
        return y


class FilterBank:
    """The same ``G(s)`` on each axis of a vector signal (one ``DiscreteFilter`` per axis)."""

    def __init__(self, num: Sequence[float], den: Sequence[float], dt_s: float, n_axes: int) -> None:
        self.filters = [DiscreteFilter(num, den, dt_s) for _ in range(n_axes)]

    def reset(self, u0: Sequence[float] | None = None) -> None:
        for i, f in enumerate(self.filters):
            f.reset(None if u0 is None else u0[i])

    def step(self, u: Sequence[float]) -> list[float]:
        f = self.filters
        if len(f) == 1:
            return [f[0].step(u[0])]
        return [f[0].step(u[0]), f[1].step(u[1])] if len(f) == 2 else [g.step(x) for g, x in zip(f, u)]


class SwitchedLagInverse:
    """``Q(s)^-1 = (tau2 s + 1)/(tau1 s + 1)`` per axis, switched in at a given tick.

    Before ``enable_tick`` the stage passes its input through (``Q = 1``). At the first tick
    at or after ``enable_tick`` its state is set to the steady state of the current input,
    so its output equals its input at the switch and the command does not jump (bumpless);
    from then on the filter runs. With ``enable_tick = 0`` the same steady-state start is used
    at the first tick of an episode (no ``tau2/tau1``-fold kick from a zero state).

    Args:
        tau1: Zero time constant of ``Q`` (s); ``0 < tau1 < tau2``.
        tau2: Pole time constant of ``Q`` (s).
        dt_s: Control period (s).
        n_axes: Number of signal components.
        enable_tick: Control tick from which ``Q^-1`` acts.
    """

    def __init__(self, tau1: float, tau2: float, dt_s: float, n_axes: int, enable_tick: int) -> None:
        self.bank = FilterBank((tau2, 1.0), (tau1, 1.0), dt_s, n_axes)
        self.enable_tick = enable_tick
        self.active = False

    def reset(self) -> None:
        self.active = False
        self.bank.reset()

    def step(self, u: Sequence[float], tick: int) -> list[float]:
        if not self.active:
            if tick < self.enable_tick:
                return list(u)
            self.bank.reset(u)
            self.active = True
        return self.bank.step(u)
