"""Closed-form kinematics and rigid-base dynamics of the planar two-link arm.

These formulas are independent of MuJoCo: the physics layer uses them for the wall
force at the tip, the controllers use them for ``J`` and ``M~ = (J M^-1 J^T)^-1``
(report eq. 3.6), and the tests check them against MuJoCo's own
``mj_jacSite`` / ``mj_fullM``.
"""

from __future__ import annotations

import math

import numpy as np

from fsmm_gym.rig import LAB_ARM, PlanarArmSpec


try:  # the LAPACK gufuncs behind np.linalg.solve / inv, without their Python checks (same numbers, 2x faster)
    from numpy.linalg import _umath_linalg

    def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return _umath_linalg.solve(a, b, signature="dd->d")

    def _inv(a: np.ndarray) -> np.ndarray:
        return _umath_linalg.inv(a, signature="d->d")
except (ImportError, AttributeError):  # pragma: no cover (another numpy layout)
    _solve, _inv = np.linalg.solve, np.linalg.inv


class PlanarArm:
    """Two revolute joints about +Z; angles in rad, lengths in m, base frame axes X, Y."""

    def __init__(self, spec: PlanarArmSpec = LAB_ARM) -> None:
        self.spec = spec
        self.l1, self.l2 = spec.link_lengths_m
        self.m1, self.m2 = spec.link_masses_kg
        self.c1, self.c2 = spec.com_distances_m
        self.i1, self.i2 = spec.com_inertias_kgm2
        self.a1, self.a2 = spec.joint_armature_kgm2

    def tip_position(self, q1: float, q2: float) -> tuple[float, float]:
        """Tip (F/T sensor) position relative to the base, m."""
        q12 = q1 + q2
        return (
            self.l1 * math.cos(q1) + self.l2 * math.cos(q12),
            self.l1 * math.sin(q1) + self.l2 * math.sin(q12),
        )

    def jacobian(self, q1: float, q2: float) -> np.ndarray:
        """d(tip)/d(q), 2x2."""
        q12 = q1 + q2
        s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q12), math.cos(q12)
        return np.array(
            [
                [-self.l1 * s1 - self.l2 * s12, -self.l2 * s12],
                [self.l1 * c1 + self.l2 * c12, self.l2 * c12],
            ]
        )

    def mass_matrix(self, q1: float, q2: float) -> np.ndarray:
        """Joint-space inertia of the arm on a rigid base, including reflected rotor inertia."""
        del q1  # the inertia of a planar two-link arm depends on the elbow angle only
        h = self.m2 * self.l1 * self.c2 * math.cos(q2)
        m22 = self.i2 + self.m2 * self.c2**2
        m11 = self.i1 + self.m1 * self.c1**2 + m22 + self.m2 * self.l1**2 + 2.0 * h + self.a1
        m12 = m22 + h
        return np.array([[m11, m12], [m12, m22 + self.a2]])

    def task_space_inertia(self, q1: float, q2: float) -> np.ndarray:
        """The report's M~ = (J M^-1 J^T)^-1 at the tip, kg."""
        jac = self.jacobian(q1, q2)
        return _inv(jac @ _solve(self.mass_matrix(q1, q2), jac.T))

    def inverse_kinematics(self, x: float, y: float, elbow_sign: float = 1.0) -> tuple[float, float]:
        """Joint angles that put the tip at (x, y); elbow_sign=+1 gives q2 > 0."""
        cos_q2 = (x * x + y * y - self.l1**2 - self.l2**2) / (2.0 * self.l1 * self.l2)
        if not -1.0 <= cos_q2 <= 1.0:
            raise ValueError(f"tip position ({x}, {y}) m is out of the arm's reach")
        q2 = elbow_sign * math.acos(cos_q2)
        q1 = math.atan2(y, x) - math.atan2(self.l2 * math.sin(q2), self.l1 + self.l2 * math.cos(q2))
        return q1, q2
