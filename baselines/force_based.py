"""Force-based impedance control of the report (sections 3.1, 3.3-3.5).

All three laws share one form, in the task space (1-D: ``M~ = m``, the nominal end-effector
mass; 2-DOF: ``M~ = spec.task_space_inertia(q)``, eq. 3.6 with ``M_d = m_d I``,
``B_d = b_d I``, ``K_d = k_d I``, gravity and Coriolis terms neglected as in the report):

    f_a = Q^-1[ M~ M_d^-1 (f_e - B_d dx' - K_d dx - K(s) X_b_hat) ] - f_e,   K(s) = b_d s + k_d

* ``ForceBasedImpedance`` (eqs. 3.6, 3.17): ``Q = 1``, ``X_b_hat = 0``. In 1-D this is
  ``F = -(m/m_d) K(s) dX_m + (m/m_d - 1) F_e`` with ``K(s) = b_d s + k_d``.
* ``RobustForceBasedImpedance`` (eq. 3.35): the lag filter ``Q(s) = (tau1 s + 1)/(tau2 s + 1)``,
  ``Q^-1`` per axis, from ``q_enable_time_s`` on.
* ``AccelerationFeedbackImpedance`` (eqs. 3.24, 3.26): ``X_b_hat = a_b/(s + a)^2`` from the
  accelerometer, so that ``-(M~/m_d) K X_b_hat = D(s) s^2 X_b`` with
  ``D(s) = -(m/m_d) K(s)/(s + a)^2``; the filter ``K(s)/(s + a)^2`` runs per axis from rest
  (zero state: the base is at rest when an episode starts).

``dx = X_m - X_0`` is the measured (relative) tip displacement, ``dx'`` its rate from the
encoder velocity, ``f_e`` the F/T reading (force of the wall on the tip, negative X when
pressing).
"""

from __future__ import annotations

from fsmm_gym import analysis
from fsmm_gym.control.law import FORCE_BASED, Block, ImpedanceLaw

from .base import ImpedanceBaseline, check_number

ACCEL_CORNER_DEFAULT_RAD_S = 2.0


class ForceBasedImpedance(ImpedanceBaseline):
    """Force-based impedance control (report eqs. 3.6 / 3.17), no base-motion compensation.

    Args:
        m_d: Desired mass (kg), > 0.
        b_d: Desired damping (N·s/m), >= 0.
        k_d: Desired stiffness (N/m), > 0.
        task_dim: 1 or 2 to restrict the controller to such rigs; ``None`` fits both.
    """

    def __init__(self, m_d: float, b_d: float, k_d: float, *, task_dim: int | None = None) -> None:
        super().__init__(m_d, b_d, k_d, task_dim=task_dim)

    def admittance(self, m: float, G_b):
        """Eq. 3.27 (with Q: eq. 3.36)."""
        K = analysis.impedance_gain(self.b_d, self.k_d)
        return analysis.force_based_admittance(m, self.m_d, K, G_b, Q=self.lag_filter())

    def law(self) -> ImpedanceLaw:
        return ImpedanceLaw(FORCE_BASED, self.m_d, self.b_d, self.k_d, self._lag_inverse(),
                            self.q_enable_time_s or 0.0, self._base_filter())

    def _base_filter(self) -> Block | None:
        """``K(s)/(s + a)^2`` on the accelerometer, or None without base-motion compensation."""
        return None


class RobustForceBasedImpedance(ForceBasedImpedance):
    """Robust force-based impedance control (report eq. 3.35) with ``Q = (tau1 s+1)/(tau2 s+1)``.

    ``Q^-1`` acts per axis on ``M~ M_d^-1 (f_e - B_d dx' - K_d dx)``. Before
    ``q_enable_time_s`` (counted as control ticks since ``reset``) the law is the plain
    force-based one; at the switch ``Q^-1`` starts from the steady state of its current input,
    so the command is continuous (bumpless). ``q_enable_time_s=0`` uses ``Q`` from the start
    (Fig 4.7); ``1.0`` reproduces Fig 4.6 (``Q`` switched in at t = 1 s).

    Args:
        m_d: Desired mass (kg), > 0.
        b_d: Desired damping (N·s/m), >= 0.
        k_d: Desired stiffness (N/m), > 0.
        tau1: Zero time constant of ``Q`` (s), ``0 < tau1 < tau2``.
        tau2: Pole time constant of ``Q`` (s).
        q_enable_time_s: When ``Q`` is switched in (s from reset), >= 0.
        task_dim: 1 or 2 to restrict the controller to such rigs; ``None`` fits both.

    Raises:
        InvalidParameterError: For a parameter out of its domain (e.g. ``tau1 >= tau2``).
    """

    def __init__(self, m_d: float, b_d: float, k_d: float, tau1: float = 0.01, tau2: float = 0.1,
                 q_enable_time_s: float = 0.0, *, task_dim: int | None = None) -> None:
        super().__init__(m_d, b_d, k_d, task_dim=task_dim)
        self._set_q(tau1, tau2, q_enable_time_s)


class AccelerationFeedbackImpedance(ForceBasedImpedance):
    """Force-based impedance control with base-acceleration feedback (report eqs. 3.24, 3.26).

    The accelerometer reading ``s^2 X_b`` (per base axis) passes through
    ``D(s) = -(m/m_d) K(s)/(s + a)^2``; ``a`` > 0 keeps the double integration from drifting.
    The default ``a = 2 rad/s`` (0.32 Hz) is ~1/20 of the base's first mode (5-10 Hz): there
    ``1/(s + a)^2`` is within 0.2 % in gain and 5.2° in phase of ``1/s^2`` at 7 Hz, while the
    estimate's random walk from white accelerometer noise stays bounded (its DC gain
    ``1/a^2`` = 0.25 s^2).

    Args:
        m_d: Desired mass (kg), > 0.
        b_d: Desired damping (N·s/m), >= 0.
        k_d: Desired stiffness (N/m), > 0.
        a: Corner of the acceleration filter (rad/s), > 0.
        task_dim: 1 or 2 to restrict the controller to such rigs; ``None`` fits both.
    """

    def __init__(self, m_d: float, b_d: float, k_d: float, a: float = ACCEL_CORNER_DEFAULT_RAD_S, *,
                 task_dim: int | None = None) -> None:
        super().__init__(m_d, b_d, k_d, task_dim=task_dim)
        self.a = check_number("a", a, positive=True)

    def _base_filter(self) -> Block:
        a = self.a
        return Block((self.b_d, self.k_d), (1.0, 2.0 * a, a * a))  # the base starts at rest: zero state

    def admittance(self, m: float, G_b):
        """Eqs. 3.24 and 3.26: the force-based admittance with D(s) s^2 X_b fed back."""
        K = analysis.impedance_gain(self.b_d, self.k_d)
        D = analysis.acceleration_feedback_filter(m, self.m_d, K, self.a)
        return analysis.accel_feedback_admittance(m, self.m_d, K, G_b, D)
