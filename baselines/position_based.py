"""Position-based impedance control of the report (sections 3.2, 3.6).

A PD servo ``G_s = b_s s + k_s`` tracks the adjusted reference ``X_r = X_0 + G_f F_e``
(eqs. 3.37, 3.44): ``F = G_s (X_0 + G_f F_e - X_m)``, with the force filter of eq. 3.42

    G_f = G_p^-1 G_d Q^-1 - G_s^-1,   G_p^-1 = 1 + G_m^-1 G_s^-1,   G_m = 1/(m s^2),
    G_d = 1/(m_d s^2 + b_d s + k_d)

(``Q = 1`` for the plain law, the lag filter for eq. 3.58). Multiplying out,

    G_s G_f F_e = (G_s + m s^2) G_d Q^-1 F_e - F_e,

so the law is implemented as

    F = G_s G_d w + M~ (s^2 G_d w) - F_e + k_s (X_0 - X_m) - b_s X_m',   w = Q^-1 F_e,

where ``G_s G_d`` and ``s^2 G_d`` are proper filters (per axis, Tustin at the control period)
and contain the derivative ``b_s s G_f F_e`` exactly; the servo's own derivative uses the
encoder velocity ``X_m'`` (derivative on the measurement: the set-point ``X_0`` steps with the
target force and is not differentiated). ``m`` is the nominal end-effector mass; in the 2-DOF
rig the ``G_m^-1 = M~ s^2`` term uses the nominal ``M~ = spec.task_space_inertia(q)``
(quasi-static, as in eq. 3.10), while the servo and the desired impedance are isotropic.

The filters start from the steady state of the first force reading (an episode that begins
in contact does not kick); ``Q^-1`` is switched in bumplessly (``fsmm_gym.control.law``).
"""

from __future__ import annotations

from fsmm_gym import analysis
from fsmm_gym.control.law import POSITION_BASED, ImpedanceLaw

from .base import ImpedanceBaseline, check_number


class PositionBasedImpedance(ImpedanceBaseline):
    """Position-based impedance control (report eqs. 3.42-3.44) with a PD servo.

    Args:
        m_d: Desired mass (kg), > 0.
        b_d: Desired damping (N·s/m), >= 0.
        k_d: Desired stiffness (N/m), > 0.
        b_s: Servo derivative gain (N·s/m), >= 0.
        k_s: Servo proportional gain (N/m), > 0.
        task_dim: 1 or 2 to restrict the controller to such rigs; ``None`` fits both.

    Raises:
        InvalidParameterError: For a parameter out of its domain.
    """

    def __init__(self, m_d: float, b_d: float, k_d: float, b_s: float, k_s: float, *,
                 task_dim: int | None = None) -> None:
        super().__init__(m_d, b_d, k_d, task_dim=task_dim)
        self.b_s = check_number("b_s", b_s, nonnegative=True)
        self.k_s = check_number("k_s", k_s, positive=True)

    def admittance(self, m: float, G_b):
        """Eq. 3.46 with the PD servo (with Q: eq. 3.59)."""
        K = analysis.impedance_gain(self.b_d, self.k_d)
        return analysis.position_based_admittance(m, self.m_d, K, analysis.pd_servo(self.b_s, self.k_s), G_b,
                                                  Q=self.lag_filter())

    def law(self) -> ImpedanceLaw:
        return ImpedanceLaw(POSITION_BASED, self.m_d, self.b_d, self.k_d, self._lag_inverse(),
                            self.q_enable_time_s or 0.0, servo=(self.b_s, self.k_s))


class RobustPositionBasedImpedance(PositionBasedImpedance):
    """Robust position-based impedance control (report eq. 3.58), ``Q = (tau1 s+1)/(tau2 s+1)``.

    ``Q^-1`` filters the force reading before the force filter; before ``q_enable_time_s``
    (control ticks since ``reset``) the law is the plain position-based one, and the switch is
    bumpless. Fig 4.8: ``q_enable_time_s=6.2``; Fig 4.9: ``0`` (Q from the start).

    Args:
        m_d: Desired mass (kg), > 0.
        b_d: Desired damping (N·s/m), >= 0.
        k_d: Desired stiffness (N/m), > 0.
        b_s: Servo derivative gain (N·s/m), >= 0.
        k_s: Servo proportional gain (N/m), > 0.
        tau1: Zero time constant of ``Q`` (s), ``0 < tau1 < tau2``.
        tau2: Pole time constant of ``Q`` (s).
        q_enable_time_s: When ``Q`` is switched in (s from reset), >= 0.
        task_dim: 1 or 2 to restrict the controller to such rigs; ``None`` fits both.

    Raises:
        InvalidParameterError: For a parameter out of its domain (e.g. ``tau1 >= tau2``).
    """

    def __init__(self, m_d: float, b_d: float, k_d: float, b_s: float, k_s: float, tau1: float = 0.01,
                 tau2: float = 0.1, q_enable_time_s: float = 0.0, *, task_dim: int | None = None) -> None:
        super().__init__(m_d, b_d, k_d, b_s, k_s, task_dim=task_dim)
        self._set_q(tau1, tau2, q_enable_time_s)
