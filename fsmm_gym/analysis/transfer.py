"""Transfer functions of the 1-DOF FSMM contact model (report chapter 3, eqs 3.11–3.59).

Every function returns a ``control.TransferFunction`` in the Laplace variable s
(rad/s). Admittances map the contact force F_e (N) to the end-effector displacement
X_e (m), so they are in m/N.

The report writes the admittances with explicit ``1/(m s²)`` factors (eqs 3.27, 3.51,
3.59). Here each one is multiplied out by hand into a single ratio of polynomials, so
the s² factors cancel exactly instead of through ``control.minreal`` (whose tolerance
could also cancel nearby pole/zero pairs that are physical). The derivation of each
polynomial form is written next to the code, and the tests check every one of them
against the report's formula at points s = jω.
"""

from __future__ import annotations

import math
from typing import Literal

import control
import numpy as np

from fsmm_gym.analysis._poly import (
    ONE,
    S2,
    Poly,
    check_nonnegative,
    check_positive,
    make_tf,
    padd,
    pmul,
    tf_polys,
)
from fsmm_gym.errors import InvalidParameterError

Scheme = Literal["force-based", "position-based"]


def base_transfer_function(m_b: float, b_b: float, k_b: float) -> control.TransferFunction:
    """G_b(s) = 1/(m_b s² + b_b s + k_b): base displacement per reactive force (eq 3.16).

    Args:
        m_b: Base (carried) mass, kg, > 0.
        b_b: Base damping, N·s/m, >= 0.
        k_b: Base stiffness, N/m, >= 0.

    Returns:
        G_b(s) in m/N.
    """
    m_b = check_positive("m_b", m_b, "kg")
    b_b = check_nonnegative("b_b", b_b, "N·s/m")
    k_b = check_nonnegative("k_b", k_b, "N/m")
    return make_tf(ONE, [m_b, b_b, k_b])


def modal_base_transfer_function(
    m_b: float, natural_frequency_hz: float, damping_ratio: float
) -> control.TransferFunction:
    """G_b(s) of a base given by its mass, natural frequency and damping ratio.

    ``k_b = m_b (2π f_b)²`` and ``b_b = 2 ζ sqrt(k_b m_b)``.

    Args:
        m_b: Carried mass, kg, > 0.
        natural_frequency_hz: f_b, Hz, > 0.
        damping_ratio: ζ, dimensionless, >= 0.
    """
    m_b = check_positive("m_b", m_b, "kg")
    f_b = check_positive("natural_frequency_hz", natural_frequency_hz, "Hz")
    zeta = check_nonnegative("damping_ratio", damping_ratio)
    k_b = m_b * (2.0 * math.pi * f_b) ** 2
    return base_transfer_function(m_b, 2.0 * zeta * math.sqrt(k_b * m_b), k_b)


def lag_filter(tau1: float, tau2: float) -> control.TransferFunction:
    """Q(s) = (τ1 s + 1)/(τ2 s + 1), the lag compensator of §3.5–3.6 (0 < τ1 < τ2).

    Args:
        tau1: Zero time constant τ1, s.
        tau2: Pole time constant τ2, s; must exceed τ1.

    Raises:
        InvalidParameterError: If a time constant is not positive and finite, or
            τ1 >= τ2 (that would be a lead filter, not a lag filter).
    """
    tau1 = check_positive("tau1", tau1, "s")
    tau2 = check_positive("tau2", tau2, "s")
    if tau1 >= tau2:
        raise InvalidParameterError("tau1", tau1, f"must be < tau2={tau2!r} s for a lag filter")
    return make_tf([tau1, 1.0], [tau2, 1.0])


def impedance_gain(b_d: float, k_d: float) -> control.TransferFunction:
    """K(s) = b_d s + k_d, the damping-and-stiffness part of the desired impedance.

    Args:
        b_d: Desired damping, N·s/m, >= 0.
        k_d: Desired stiffness, N/m, >= 0.
    """
    b_d = check_nonnegative("b_d", b_d, "N·s/m")
    k_d = check_nonnegative("k_d", k_d, "N/m")
    return make_tf([b_d, k_d], ONE)


def desired_admittance(m_d: float, K: control.TransferFunction) -> control.TransferFunction:
    """G_d(s) = 1/(m_d s² + K(s)), the target admittance (eq 3.38), m/N.

    Args:
        m_d: Desired mass, kg, > 0.
        K: Impedance gain K(s), N/m (see :func:`impedance_gain`).
    """
    m_d = check_positive("m_d", m_d, "kg")
    nk, dk = tf_polys(K, "K")
    return make_tf(dk, padd(m_d * pmul(S2, dk), nk))


def servo_gain(alpha: float, m: float, m_d: float, K: control.TransferFunction) -> control.TransferFunction:
    """G_s(s) = α (m/m_d) K(s), the servo controller of eq 3.57 (N/m).

    Args:
        alpha: Servo scale factor α, > 0 (α = 1 makes position-based equal force-based).
        m: End-effector mass, kg, > 0.
        m_d: Desired mass, kg, > 0.
        K: Impedance gain K(s).
    """
    alpha = check_positive("alpha", alpha)
    m, m_d = check_positive("m", m, "kg"), check_positive("m_d", m_d, "kg")
    nk, dk = tf_polys(K, "K")
    return make_tf(alpha * m / m_d * nk, dk)


def pd_servo(b_s: float, k_s: float) -> control.TransferFunction:
    """G_s(s) = b_s s + k_s, a PD position servo (N/m), for example the lab's 560.3 s + 25148.

    Args:
        b_s: Derivative gain, N·s/m, >= 0.
        k_s: Proportional gain, N/m, >= 0; b_s and k_s may not both be 0.
    """
    b_s = check_nonnegative("b_s", b_s, "N·s/m")
    k_s = check_nonnegative("k_s", k_s, "N/m")
    if b_s == 0.0 and k_s == 0.0:
        raise InvalidParameterError("k_s", k_s, "b_s and k_s cannot both be 0 (no servo)")
    return make_tf([b_s, k_s], ONE)


def _q_polys(Q: control.TransferFunction | None) -> tuple[Poly, Poly]:
    return (ONE, ONE) if Q is None else tf_polys(Q, "Q")


def _servo_polys(G_s: object) -> tuple[Poly, Poly]:
    ns, ds = tf_polys(G_s, "G_s")
    if not np.any(ns):
        raise InvalidParameterError("G_s", G_s, "must not be identically zero (G_s⁻¹ appears in eq 3.50)")
    return ns, ds


def _masses(m: float, m_d: float) -> tuple[float, float]:
    return check_positive("m", m, "kg"), check_positive("m_d", m_d, "kg")


def impedance_ratio(
    m: float, m_d: float, K: control.TransferFunction, Q: control.TransferFunction | None = None,
    scheme: Scheme = "force-based",
) -> control.TransferFunction:
    """A(s) = 1/(m s² G_d(s)) = m_d/m + K/(m s²) (eqs 3.28, 3.49), with the filter Q folded in.

    Args:
        m: End-effector mass, kg.
        m_d: Desired mass, kg.
        K: Impedance gain K(s).
        Q: Optional filter; ``None`` means Q = 1.
        scheme: ``"force-based"`` gives eq 3.36, A = K/(m s²) + (m_d/m) Q;
            ``"position-based"`` gives the product A·Q of eq 3.59.

    Returns:
        The dimensionless A(s) (or A(s)Q(s)) that enters T = (1/(m s²))(1+U)/(A+U).
    """
    m, m_d = _masses(m, m_d)
    nk, dk = tf_polys(K, "K")
    nq, dq = _q_polys(Q)
    if scheme == "force-based":  # (nk dq + m_d s² nq dk) / (m s² dk dq)
        return make_tf(padd(pmul(nk, dq), m_d * pmul(S2, nq, dk)), m * pmul(S2, dk, dq))
    if scheme == "position-based":  # (m_d s² dk + nk) nq / (m s² dk dq)
        return make_tf(pmul(padd(m_d * pmul(S2, dk), nk), nq), m * pmul(S2, dk, dq))
    raise InvalidParameterError("scheme", scheme, "must be 'force-based' or 'position-based'")


def servo_uncertainty_gain(m: float, m_d: float, K: control.TransferFunction, G_s: object) -> control.TransferFunction:
    """B(s)A(s) = G_s (m_d s² + K)/(m s² + G_s) (eq 3.52), N/m.

    In the position-based scheme B A multiplies G_b where K does in the force-based one,
    so |B A G_b| is the uncertainty to bound (eq 3.56).
    """
    m, m_d = _masses(m, m_d)
    nk, dk = tf_polys(K, "K")
    ns, ds = _servo_polys(G_s)
    n_a = padd(m_d * pmul(S2, dk), nk)
    return make_tf(pmul(ns, n_a), pmul(padd(m * pmul(S2, ds), ns), dk))


def force_based_polys(m: float, m_d: float, K: tuple[Poly, Poly], G_b: tuple[Poly, Poly],
                      Q: tuple[Poly, Poly] = (ONE, ONE)) -> tuple[Poly, Poly]:
    """Polynomials of T_fb (eq 3.27/3.36) from (num, den) pairs; no validation.

    With K = nk/dk, G_b = nb/db, Q = nq/dq:
    A + K G_b = [(nk dq + m_d s² nq dk) db + m s² dq nk nb] / (m s² dk dq db) and
    1 + K G_b = (dk db + nk nb)/(dk db), so T = dq (dk db + nk nb) / [(nk dq + m_d s² nq dk) db + m s² dq nk nb].
    """
    (nk, dk), (nb, db), (nq, dq) = K, G_b, Q
    num = pmul(dq, padd(pmul(dk, db), pmul(nk, nb)))
    den = padd(pmul(padd(pmul(nk, dq), m_d * pmul(S2, nq, dk)), db), m * pmul(S2, dq, nk, nb))
    return num, den


def position_based_polys(m: float, m_d: float, K: tuple[Poly, Poly], G_s: tuple[Poly, Poly],
                         G_b: tuple[Poly, Poly], Q: tuple[Poly, Poly] = (ONE, ONE)) -> tuple[Poly, Poly]:
    """Polynomials of T_pb (eq 3.51/3.59) from (num, den) pairs; no validation.

    With P = m s² ds + ns and N_A = m_d s² dk + nk: B = m s² ns/P, A = N_A/(m s² dk), so
    1 + BAQ G_b = (P dk dq db + ns N_A nq nb)/(P dk dq db) and
    AQ + BAQ G_b = N_A nq (P db + m s² ns nb)/(m s² dk dq P db), hence
    T = (P dk dq db + ns N_A nq nb) / (N_A nq (P db + m s² ns nb)).
    """
    (nk, dk), (ns, ds), (nb, db), (nq, dq) = K, G_s, G_b, Q
    p = padd(m * pmul(S2, ds), ns)
    n_a = padd(m_d * pmul(S2, dk), nk)
    num = padd(pmul(p, dk, dq, db), pmul(ns, n_a, nq, nb))
    den = pmul(n_a, nq, padd(pmul(p, db), m * pmul(S2, ns, nb)))
    return num, den


def force_based_admittance(
    m: float, m_d: float, K: control.TransferFunction, G_b: control.TransferFunction,
    Q: control.TransferFunction | None = None,
) -> control.TransferFunction:
    """T_fb(s) = X_e/F_e of force-based impedance control on a flexible base, m/N.

    T = (1/(m s²))·(1 + K G_b)/(A + K G_b) with A = m_d/m + K/(m s²) (eqs 3.27–3.28), or,
    with the robust control law 3.35, A = K/(m s²) + (m_d/m) Q (eq 3.36).

    Args:
        m: End-effector mass along the contact normal, kg, > 0.
        m_d: Desired mass, kg, > 0.
        K: Impedance gain K(s) = b_d s + k_d (:func:`impedance_gain`).
        G_b: Base transfer function (:func:`base_transfer_function`).
        Q: Optional filter, typically :func:`lag_filter`; ``None`` means Q = 1.
    """
    m, m_d = _masses(m, m_d)
    return make_tf(*force_based_polys(m, m_d, tf_polys(K, "K"), tf_polys(G_b, "G_b"), _q_polys(Q)))


def position_based_admittance(
    m: float, m_d: float, K: control.TransferFunction, G_s: object, G_b: control.TransferFunction,
    Q: control.TransferFunction | None = None,
) -> control.TransferFunction:
    """T_pb(s) = X_e/F_e of position-based impedance control on a flexible base, m/N.

    T = (1/(m s²))·(1 + B A Q G_b)/(A Q + B A Q G_b) (eq 3.59; Q = 1 gives eq 3.51) with
    A = 1/(m s² G_d), B = (G_s⁻¹ + 1/(m s²))⁻¹ and G_d = 1/(m_d s² + K).

    Args:
        m: End-effector mass, kg, > 0.
        m_d: Desired mass, kg, > 0.
        K: Impedance gain K(s).
        G_s: Servo controller, N/m: :func:`servo_gain` (eq 3.57), :func:`pd_servo`, or
            any SISO transfer function.
        G_b: Base transfer function.
        Q: Optional filter; ``None`` means Q = 1.
    """
    m, m_d = _masses(m, m_d)
    polys = position_based_polys(m, m_d, tf_polys(K, "K"), _servo_polys(G_s), tf_polys(G_b, "G_b"), _q_polys(Q))
    return make_tf(*polys)


def acceleration_feedback_filter(
    m: float, m_d: float, K: control.TransferFunction, a: float
) -> control.TransferFunction:
    """D(s) = −(m/m_d) K(s)/(s + a)², the drift-free base-acceleration filter (eq 3.26).

    Args:
        m: End-effector mass, kg, > 0.
        m_d: Desired mass, kg, > 0.
        K: Impedance gain K(s).
        a: Filter corner, rad/s, > 0 (a → 0 approaches the ideal eq 3.25).

    Returns:
        D(s) in N/(m/s²) = kg.
    """
    m, m_d = _masses(m, m_d)
    a = check_positive("a", a, "rad/s")
    nk, dk = tf_polys(K, "K")
    return make_tf(-(m / m_d) * nk, pmul(dk, [1.0, 2.0 * a, a * a]))


def accel_feedback_admittance(
    m: float, m_d: float, K: control.TransferFunction, G_b: control.TransferFunction, D: object,
) -> control.TransferFunction:
    """X_e/F_e with base-acceleration feedback D(s) s² X_b (control law 3.24), m/N.

    T = (1/(m s²))·(1 + H G_b)/(m_d/m + K/(m s²) + H G_b) with H = K + (m_d/m) D s².
    With H = nh/dh, N_A = m_d s² dk + nk: T = dk (dh db + nh nb)/(N_A dh db + m s² dk nh nb).

    Args:
        m: End-effector mass, kg.
        m_d: Desired mass, kg.
        K: Impedance gain K(s).
        G_b: Base transfer function.
        D: Acceleration filter (:func:`acceleration_feedback_filter`), kg.
    """
    m, m_d = _masses(m, m_d)
    nk, dk = tf_polys(K, "K")
    nb, db = tf_polys(G_b, "G_b")
    nd, dd = tf_polys(D, "D")
    nh = padd(m * pmul(nk, dd), m_d * pmul(S2, nd, dk))
    dh = m * pmul(dk, dd)
    n_a = padd(m_d * pmul(S2, dk), nk)
    num = pmul(dk, padd(pmul(dh, db), pmul(nh, nb)))
    den = padd(pmul(n_a, dh, db), m * pmul(S2, dk, nh, nb))
    return make_tf(num, den)
