"""The variable-impedance action mode: the agent sets the inner law's damping and stiffness.

With ``action_mode="variable_impedance"`` the action of an env with a force-based law is two
numbers in [-1, 1] that select, linearly within ``ImpedanceBounds``, target values of the law's
desired damping ``b_d`` (N·s/m) and stiffness ``k_d`` (N/m), both task axes alike (the law is
isotropic); ``m_d`` stays the law's (the rate condition below is for a constant inertia). The
applied values start each episode at the law's own and move toward the targets at every control
tick (``impedance_tick``) under two bounds:

* ``|ḃ_d| <= max_damping_rate`` (N·s/m per s; 100 by default, 1 N·s/m per agent step: a policy
  that modulates the damping quickly with what it observes closes a parametric loop, force
  ``ḃ``-modulated by the relative velocity, that the frozen-impedance check cannot see; at
  1000 N·s/m/s a trained SAC policy grew base or contact oscillations in 6 of 12,000 stress
  episodes, at 100 in none of them, README issue 12);
* ``k̇_d + α ḃ_d <= 2 α (k_d + k_w,min)``, with ``α = alpha_fraction · b_d,min / m_d``
  (1/s, so that ``α < b_d / m_d`` always). Lowering ``k_d`` is never limited.

The second is the condition of Kronander & Billard (2016, "Stability considerations for
variable impedance control", IEEE T-RO 32(5)) for ``m_d ẍ + b(t) ẋ + k(t) x = 0``: with
``V = ẋ²/2 + α x ẋ + (k + α b) x² / (2 m_d)`` one gets
``V̇ = -(b/m_d - α) ẋ² - (2 α k - k̇ - α ḃ) x² / (2 m_d) <= 0``. In contact the stiffness the
tip sees is ``k_d`` plus the wall's, so it is applied with ``k = k_d + k_w,min``, the softest
wall the bound is stated for (1e3 N/m, the benchmark's walls); it says nothing before contact.
It concerns the ideal impedance about its equilibrium; that every frozen impedance of the box
keeps contact stable on the actual rig (its delays, lag filter and base) is what
``fsmm_gym.evaluation.impedance_bounds`` checks on the sampled linear model of the nominal rig.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from numba import njit

from fsmm_gym.errors import InvalidParameterError, UnknownParameterError, require_positive_number
from fsmm_gym.control.law import FORCE_BASED, S_BD, S_KD, ImpedanceLaw

ACTION_MODES = ("residual", "variable_impedance")
IMPEDANCE_ACTION_SIZE = 2  # (b_d, k_d) targets
# compiled constants (ImpedanceBounds.constants)
V_B_LOW, V_B_HIGH, V_K_LOW, V_K_HIGH, V_DB_MAX, V_ALPHA, V_K_WALL, V_DT = range(8)
N_IMPEDANCE = 8


def _range(name: str, value: Any, low_ok: float, *, strict: bool) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)
    except (TypeError, ValueError, OverflowError):
        raise InvalidParameterError(name, value, "must be a pair (low, high) of numbers") from None
    ok = math.isfinite(lo) and math.isfinite(hi) and (lo > low_ok if strict else lo >= low_ok) and hi > lo
    if not ok:
        raise InvalidParameterError(name, value, f"must be finite with {'>' if strict else '>='} {low_ok} "
                                    "<= low < high")
    return lo, hi


@dataclass(frozen=True)
class ImpedanceBounds:
    """Where and how fast the variable impedance may move (module docstring).

    Attributes:
        damping_n_s_per_m: ``(low, high)`` of ``b_d``, N·s/m; low > 0.
        stiffness_n_per_m: ``(low, high)`` of ``k_d``, N/m; low >= 0 (at 0 nothing holds the tip
            along the wall: the default keeps 10 N/m).
        max_damping_rate: Bound on ``|ḃ_d|``, N·s/m per s; below ``2 min_wall_stiffness_n_per_m``
            so that the stiffness bound stays positive.
        min_wall_stiffness_n_per_m: Softest wall the rate bound is stated for, N/m.
        alpha_fraction: ``α`` as a fraction of ``b_d,min / m_d``, in (0, 1).
    """

    damping_n_s_per_m: tuple[float, float] = (100.0, 1000.0)
    stiffness_n_per_m: tuple[float, float] = (10.0, 2000.0)
    max_damping_rate: float = 100.0
    min_wall_stiffness_n_per_m: float = 1e3
    alpha_fraction: float = 0.5

    def __post_init__(self) -> None:
        object.__setattr__(self, "damping_n_s_per_m", _range("damping_n_s_per_m", self.damping_n_s_per_m, 0.0,
                                                             strict=True))
        object.__setattr__(self, "stiffness_n_per_m", _range("stiffness_n_per_m", self.stiffness_n_per_m, 0.0,
                                                             strict=False))
        for name in ("max_damping_rate", "min_wall_stiffness_n_per_m", "alpha_fraction"):
            require_positive_number(name, getattr(self, name))
        if self.alpha_fraction >= 1.0:
            raise InvalidParameterError("alpha_fraction", self.alpha_fraction, "must be < 1 (alpha < b_d / m_d)")
        if self.max_damping_rate >= 2.0 * self.min_wall_stiffness_n_per_m:
            raise InvalidParameterError("max_damping_rate", self.max_damping_rate,
                                        f"must be < 2 min_wall_stiffness_n_per_m = {2 * self.min_wall_stiffness_n_per_m}")

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any] | None) -> ImpedanceBounds:
        """Bounds from an env kwarg (a mapping of these attributes; None: the defaults)."""
        if values is None:
            return cls()
        if not isinstance(values, Mapping):
            raise InvalidParameterError("impedance_bounds", values, "must be a mapping of ImpedanceBounds fields or None")
        known = list(cls.__dataclass_fields__)
        for name in values:
            if name not in known:
                raise UnknownParameterError(name, known, where="impedance_bounds key")
        return cls(**values)

    def check_law(self, law: ImpedanceLaw) -> None:
        """Raise InvalidParameterError unless ``law`` is force-based and its impedance lies in the box."""
        if law.structure != FORCE_BASED:
            raise InvalidParameterError("action_mode", "variable_impedance",
                                        f"needs a force-based law (the controller's is {law.structure})")
        (b_lo, b_hi), (k_lo, k_hi) = self.damping_n_s_per_m, self.stiffness_n_per_m
        if not (b_lo <= law.b_d <= b_hi and k_lo <= law.k_d <= k_hi):
            raise InvalidParameterError("impedance_bounds", self, f"must contain the law's own impedance "
                                        f"(b_d={law.b_d}, k_d={law.k_d}), where every episode starts")

    def alpha(self, m_d: float) -> float:
        """``α`` of the stiffness-rate bound for a desired mass ``m_d`` (kg), 1/s."""
        return self.alpha_fraction * self.damping_n_s_per_m[0] / m_d

    def constants(self, law: ImpedanceLaw, control_dt_s: float) -> np.ndarray:
        """The packed constants of ``impedance_tick`` for ``law`` (checked) at a control period."""
        self.check_law(law)
        c = np.zeros(N_IMPEDANCE)
        c[V_B_LOW], c[V_B_HIGH] = self.damping_n_s_per_m
        c[V_K_LOW], c[V_K_HIGH] = self.stiffness_n_per_m
        c[V_DB_MAX], c[V_ALPHA] = self.max_damping_rate * control_dt_s, self.alpha(law.m_d)
        c[V_K_WALL], c[V_DT] = self.min_wall_stiffness_n_per_m, control_dt_s
        return c

    def targets(self, action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(b_d, k_d)`` targets of normalized actions (..., 2), clipped to [-1, 1] as the env does."""
        a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
        (b_lo, b_hi), (k_lo, k_hi) = self.damping_n_s_per_m, self.stiffness_n_per_m
        return b_lo + 0.5 * (a[..., 0] + 1.0) * (b_hi - b_lo), k_lo + 0.5 * (a[..., 1] + 1.0) * (k_hi - k_lo)

    def to_dict(self) -> dict[str, Any]:
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


@njit(cache=True)
def impedance_tick(c, action, ls):
    """Move the applied ``(b_d, k_d)`` in a law-state row one control tick toward the targets that
    the clipped normalized ``action`` selects, under the rate bounds (module docstring)."""
    b_target = c[V_B_LOW] + 0.5 * (action[0] + 1.0) * (c[V_B_HIGH] - c[V_B_LOW])
    k_target = c[V_K_LOW] + 0.5 * (action[1] + 1.0) * (c[V_K_HIGH] - c[V_K_LOW])
    b, k = ls[S_BD], ls[S_KD]
    db = max(-c[V_DB_MAX], min(c[V_DB_MAX], b_target - b))
    dk_max = c[V_ALPHA] * (2.0 * (k + c[V_K_WALL]) * c[V_DT] - db)
    ls[S_BD] = b + db
    ls[S_KD] = k + min(k_target - k, dk_max)


@njit(cache=True)
def impedance_observation(c, ls, out):
    """The applied ``(b_d, k_d)`` of a law-state row, normalized to [-1, 1] over the box, into ``out[:2]``."""
    out[0] = 2.0 * (ls[S_BD] - c[V_B_LOW]) / (c[V_B_HIGH] - c[V_B_LOW]) - 1.0
    out[1] = 2.0 * (ls[S_KD] - c[V_K_LOW]) / (c[V_K_HIGH] - c[V_K_LOW]) - 1.0
