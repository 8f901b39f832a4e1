"""Closed-form kinematics and rigid-base dynamics of the planar two-link arm, written once.

These formulas are independent of MuJoCo and compiled (numba): the physics layer uses them for
the wall force at the tip, the torque map for ``τ = Jᵀ f``, the inner laws for ``J`` and
``M~ = (J M⁻¹ Jᵀ)⁻¹`` (report eq. 3.6) inside the batched core, and the linear models of
``fsmm_gym.validation`` for the rig's inertia; the tests check them against MuJoCo's own
``mj_jacSite`` / ``mj_fullM`` and against finite differences. ``PlanarArm`` is the same model
for callers in Python (NumPy arrays instead of tuples).

An arm's inertial constants travel into compiled code as one vector (``arm_constants``,
columns ``A_*``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fsmm_gym.sim.rig import LAB_ARM, PlanarArmSpec

# columns of an arm-constants vector: link lengths, link masses, centre-of-mass distances from
# each link's joint, inertias about the centres of mass, reflected rotor inertias of the joints
A_L1, A_L2, A_M1, A_M2, A_C1, A_C2, A_I1, A_I2, A_R1, A_R2 = range(10)
N_ARM = 10


def arm_constants(spec: PlanarArmSpec) -> np.ndarray:
    """The ``A_*`` vector of an arm (SI units) for the compiled functions of this module."""
    return np.array([*spec.link_lengths_m, *spec.link_masses_kg, *spec.com_distances_m,
                     *spec.com_inertias_kgm2, *spec.joint_armature_kgm2], dtype=np.float64)


@njit(cache=True)
def tip_position(x0, y0, l1, l2, q1, q2):
    """Tip (F/T sensor) position ``(x, y)``, m, of an arm with links ``l1``, ``l2`` m whose first
    joint is at ``(x0, y0)`` (zero: relative to the base)."""
    q12 = q1 + q2
    return x0 + l1 * math.cos(q1) + l2 * math.cos(q12), y0 + l1 * math.sin(q1) + l2 * math.sin(q12)


@njit(cache=True)
def point_jacobian(l1, r2, q1, q2):
    """``d p / d q`` of the point ``r2`` m along link 2 (``l1`` m: link 1), row-major
    ``(dx/dq1, dx/dq2, dy/dq1, dy/dq2)``; ``r2 = l2`` gives the tip's Jacobian ``J``, and
    ``(l1, r2) = (c1, 0)`` that of link 1's centre of mass."""
    q12 = q1 + q2
    s12, c12 = r2 * math.sin(q12), r2 * math.cos(q12)
    return -l1 * math.sin(q1) - s12, -s12, l1 * math.cos(q1) + c12, c12


@njit(cache=True)
def mass_matrix(arm, q2):
    """Joint-space inertia ``(M11, M12, M22)`` of the arm on a rigid base (``arm``: ``A_*``
    vector), reflected rotor inertia included, kg·m²; it depends on the elbow angle only."""
    m2, l1, c2 = arm[A_M2], arm[A_L1], arm[A_C2]
    h = m2 * l1 * c2 * math.cos(q2)
    m22 = arm[A_I2] + m2 * c2**2
    m11 = arm[A_I1] + arm[A_M1] * arm[A_C1]**2 + m22 + m2 * l1**2 + 2.0 * h + arm[A_R1]
    return m11, m22 + h, m22 + arm[A_R2]


@njit(cache=True, error_model="numpy")
def task_space_inertia(arm, q1, q2):
    """``M~ = (J M⁻¹ Jᵀ)⁻¹ = J⁻ᵀ M J⁻¹`` at the tip, ``(M~11, M~12, M~22)`` kg (symmetric), with
    ``det J = l1 l2 sin q2``; at the elbow singularity (``sin q2 = 0``) it is not finite."""
    l1, l2 = arm[A_L1], arm[A_L2]
    j00, j01, j10, j11 = point_jacobian(l1, l2, q1, q2)
    m11, m12, m22 = mass_matrix(arm, q2)
    det = l1 * l2 * math.sin(q2)
    ux, uy, wx, wy = j11 / det, -j10 / det, -j01 / det, j00 / det  # the columns u, w of J⁻¹
    mu_x, mu_y = m11 * ux + m12 * uy, m12 * ux + m22 * uy  # M u
    mw_x, mw_y = m11 * wx + m12 * wy, m12 * wx + m22 * wy  # M w
    return ux * mu_x + uy * mu_y, wx * mu_x + wy * mu_y, wx * mw_x + wy * mw_y


class PlanarArm:
    """Two revolute joints about +Z; angles in rad, lengths in m, base frame axes X, Y."""

    def __init__(self, spec: PlanarArmSpec = LAB_ARM) -> None:
        self.spec = spec
        self.constants = arm_constants(spec)
        self.l1, self.l2 = spec.link_lengths_m
        self.m1, self.m2 = spec.link_masses_kg
        self.c1, self.c2 = spec.com_distances_m
        self.i1, self.i2 = spec.com_inertias_kgm2
        self.a1, self.a2 = spec.joint_armature_kgm2

    def tip_position(self, q1: float, q2: float) -> tuple[float, float]:
        """Tip (F/T sensor) position relative to the base, m."""
        return tip_position(0.0, 0.0, self.l1, self.l2, float(q1), float(q2))

    def jacobian(self, q1: float, q2: float) -> np.ndarray:
        """d(tip)/d(q), 2x2."""
        return np.array(point_jacobian(self.l1, self.l2, float(q1), float(q2))).reshape(2, 2)

    def mass_matrix(self, q1: float, q2: float) -> np.ndarray:
        """Joint-space inertia of the arm on a rigid base, including reflected rotor inertia."""
        del q1  # the inertia of a planar two-link arm depends on the elbow angle only
        m11, m12, m22 = mass_matrix(self.constants, float(q2))
        return np.array([[m11, m12], [m12, m22]])

    def task_space_inertia(self, q1: float, q2: float) -> np.ndarray:
        """The report's M~ = (J M^-1 J^T)^-1 at the tip, kg."""
        t11, t12, t22 = task_space_inertia(self.constants, float(q1), float(q2))
        return np.array([[t11, t12], [t12, t22]])

    def inverse_kinematics(self, x: float, y: float, elbow_sign: float = 1.0) -> tuple[float, float]:
        """Joint angles that put the tip at (x, y); elbow_sign=+1 gives q2 > 0."""
        cos_q2 = (x * x + y * y - self.l1**2 - self.l2**2) / (2.0 * self.l1 * self.l2)
        if not -1.0 <= cos_q2 <= 1.0:
            raise ValueError(f"tip position ({x}, {y}) m is out of the arm's reach")
        q2 = elbow_sign * math.acos(cos_q2)
        q1 = math.atan2(y, x) - math.atan2(self.l2 * math.sin(q2), self.l1 + self.l2 * math.cos(q2))
        return q1, q2
