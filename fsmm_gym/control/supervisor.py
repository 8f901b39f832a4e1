"""A residual supervisor: the learned correction is switched off for good once the contact force rings.

A simplex architecture (Sha 2001, "Using simplicity to control complexity", IEEE Software 18(4);
Seto et al. 1998) for residual policies: the inner law is the *safety controller*, whose
stability the analysis of ``fsmm_gym.analysis`` states, the learned residual the *performance
controller*, and a decision module watches a measured signal and hands control back to the law
alone when that signal says the contact is leaving its safe behaviour. Here the signal is the
F/T sensor's normal force ``f`` (N, every control tick), the decision a threshold on its
high-frequency content:

* ``y``: ``f`` through a second-order Butterworth high-pass of corner ``highpass_hz`` (bilinear
  transform with the corner prewarped; started at the episode's first reading, so a static
  preload passes nothing);
* ``m``: the running mean square of ``y``, ``m += β (y² - m)`` with ``β = 1 - exp(-dt / window_s)``;
* once the episode time is at least ``arm_s`` and ``√m > threshold_n``, the gate ``g`` falls from
  1 to 0 and stays there for the rest of the episode: the residual applied is ``g r``.

What it catches: a policy whose residual, held over each agent step, excites the contact mode
(a ripple at the hold's images, 100 ± f Hz and 200 ± f Hz at a 100 Hz agent rate, on stiff walls:
``results/rivals/lowpass/base_shaker.md``) or drives a contact oscillation above the corner. What it
does not: a slow oscillation below the corner (the base modes, 3-14 Hz), which a high-pass cannot
tell from the forced response to a shaker. ``arm_s`` keeps the transients of contact and of the
force step (which ring the contact mode under any law) from tripping it. The gate is observed by
no policy (an entry can put a supervisor on a model trained without one); it is reported in
``info["residual_supervisor_gate"]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from numba import njit

from fsmm_gym.checks import real_number
from fsmm_gym.errors import InvalidParameterError, UnknownParameterError

# compiled constants (ResidualSupervisor.constants)
U_B0, U_B1, U_B2, U_A1, U_A2, U_BETA, U_THRESHOLD_SQ, U_ARM_TICKS = range(8)
N_SUPERVISOR = 8
# a slot's state row: the filter's last inputs and outputs, the mean square, the gate
G_X1, G_X2, G_Y1, G_Y2, G_MEAN_SQUARE, G_GATE = range(6)
N_SUPERVISOR_STATE = 6


@dataclass(frozen=True)
class ResidualSupervisor:
    """When the residual is switched off (module docstring).

    Attributes:
        threshold_n: RMS of the high-passed normal force above which the residual is switched off, N.
        highpass_hz: Corner of the high-pass, Hz; below the control rate's Nyquist frequency.
        window_s: Time constant of the running mean square, s.
        arm_s: Episode time from which the supervisor may switch the residual off, s.
    """

    threshold_n: float
    highpass_hz: float = 50.0
    window_s: float = 0.05
    arm_s: float = 1.5

    def __post_init__(self) -> None:
        for name in ("threshold_n", "highpass_hz", "window_s"):
            object.__setattr__(self, name, real_number(name, getattr(self, name), positive=True))
        object.__setattr__(self, "arm_s", real_number("arm_s", self.arm_s))

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> ResidualSupervisor:
        """A supervisor from an env kwarg (a mapping of these attributes, ``threshold_n`` required)."""
        if not isinstance(values, Mapping):
            raise InvalidParameterError("residual_supervisor", values,
                                        "must be a mapping of ResidualSupervisor fields (threshold_n required) or None")
        known = list(cls.__dataclass_fields__)
        for name in values:
            if name not in known:
                raise UnknownParameterError(name, known, where="residual_supervisor key")
        if "threshold_n" not in values:
            raise InvalidParameterError("residual_supervisor", dict(values), "must give threshold_n (N)")
        return cls(**values)

    def constants(self, control_dt_s: float) -> np.ndarray:
        """The packed constants of ``supervisor_tick`` at a control period (s)."""
        nyquist = 0.5 / control_dt_s
        if self.highpass_hz >= nyquist:
            raise InvalidParameterError("highpass_hz", self.highpass_hz,
                                        f"must be below the control rate's Nyquist frequency, {nyquist:g} Hz")
        k = math.tan(math.pi * self.highpass_hz * control_dt_s)
        norm = 1.0 / (1.0 + math.sqrt(2.0) * k + k * k)
        c = np.zeros(N_SUPERVISOR)
        c[U_B0], c[U_B1], c[U_B2] = norm, -2.0 * norm, norm
        c[U_A1], c[U_A2] = 2.0 * (k * k - 1.0) * norm, (1.0 - math.sqrt(2.0) * k + k * k) * norm
        c[U_BETA] = -math.expm1(-control_dt_s / self.window_s)
        c[U_THRESHOLD_SQ] = self.threshold_n ** 2
        c[U_ARM_TICKS] = math.ceil(self.arm_s / control_dt_s - 1e-9)
        return c

    def to_dict(self) -> dict[str, float]:
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


def reset_supervisor(state: np.ndarray, force_n: float) -> None:
    """Start a slot's state row at the episode's first normal-force reading (N): the gate open."""
    state[:] = 0.0
    state[G_X1] = state[G_X2] = force_n
    state[G_GATE] = 1.0


@njit(cache=True)
def supervisor_tick(c, state, force_n, tick):
    """Feed one normal-force reading (N) at episode control tick ``tick``; return the gate."""
    y = (c[U_B0] * force_n + c[U_B1] * state[G_X1] + c[U_B2] * state[G_X2]
         - c[U_A1] * state[G_Y1] - c[U_A2] * state[G_Y2])
    state[G_X2], state[G_X1], state[G_Y2], state[G_Y1] = state[G_X1], force_n, state[G_Y1], y
    state[G_MEAN_SQUARE] += c[U_BETA] * (y * y - state[G_MEAN_SQUARE])
    if tick >= c[U_ARM_TICKS] and state[G_MEAN_SQUARE] > c[U_THRESHOLD_SQ]:
        state[G_GATE] = 0.0
    return state[G_GATE]
