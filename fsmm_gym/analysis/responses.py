"""Sampled responses of transfer functions: the data objects the plots take."""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
from numpy.typing import ArrayLike, NDArray

from fsmm_gym.analysis._poly import eval_jw, tf_polys
from fsmm_gym.errors import InvalidParameterError


@dataclass(frozen=True)
class FrequencyResponse:
    """G(jω) sampled on a frequency grid.

    Attributes:
        omega: Frequencies, rad/s.
        values: Complex G(jω), in the units of G.
        label: Legend text.
    """

    omega: NDArray[np.float64]
    values: NDArray[np.complex128]
    label: str = ""

    @property
    def magnitude(self) -> NDArray[np.float64]:
        """|G(jω)|."""
        return np.abs(self.values)

    @property
    def phase_deg(self) -> NDArray[np.float64]:
        """∠G(jω) in degrees, in (−180°, 180°]."""
        return np.degrees(np.angle(self.values))

    def above(self, omega_min: float) -> FrequencyResponse:
        """The part of the response at ω >= ``omega_min`` (rad/s)."""
        keep = self.omega >= omega_min
        return FrequencyResponse(self.omega[keep], self.values[keep], self.label)


@dataclass(frozen=True)
class StepResponse:
    """Unit-step response y(t) of a transfer function.

    Attributes:
        time: Time points, s.
        output: Response to a unit step input (for an admittance: m per N of force).
        label: Legend text.
    """

    time: NDArray[np.float64]
    output: NDArray[np.float64]
    label: str = ""


def check_omega(omega: ArrayLike) -> NDArray[np.float64]:
    """``omega`` as a 1-D array of finite frequencies > 0 rad/s, or raise."""
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise InvalidParameterError("omega", omega, "must be a non-empty 1-D array of finite frequencies > 0 rad/s")
    return w


def frequency_response(G: control.TransferFunction, omega: ArrayLike, label: str = "") -> FrequencyResponse:
    """Sample G(jω).

    Args:
        G: SISO transfer function.
        omega: Frequencies, rad/s, > 0.
        label: Legend text for plots.
    """
    num, den = tf_polys(G, "G")
    w = check_omega(omega)
    return FrequencyResponse(w, eval_jw(num, w) / eval_jw(den, w), label)


def step_response(G: control.TransferFunction, t_final: float, n: int = 2000, label: str = "") -> StepResponse:
    """Unit-step response of G on [0, t_final] s with ``n`` samples (``control.step_response``)."""
    tf_polys(G, "G")
    t_final = float(t_final)
    if not (np.isfinite(t_final) and t_final > 0):
        raise InvalidParameterError("t_final", t_final, "must be finite and > 0 s")
    res = control.step_response(G, np.linspace(0.0, t_final, int(n)))
    return StepResponse(np.asarray(res.time, float), np.asarray(res.outputs, float).ravel(), label)
