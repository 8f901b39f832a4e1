"""The 2-DOF rig of Table 4.1 linearized about its contact pose (base X, Y and both joints).

:func:`rig_closed_loop` and :func:`rig_growth_rate` give its closed loop with a baseline,
continuous or sampled; :func:`rig_admittance` is its X_tip/F_wall, the 2-DOF analogue of T(s).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from fsmm_gym.validation.task_space import close_loop, close_loop_sampled, task_space_law


@dataclass(frozen=True)
class RigContact:
    """The 2-DOF rig of Table 4.1 at its contact pose, against a wall (SI units).

    Attributes:
        k_w, b_w: Wall stiffness (N/m) and damping (N·s/m).
        base_mass: Platform mass, kg.
        base_stiffness, base_damping: Per horizontal axis (N/m, N·s/m).
        joint_angles: The pose, rad (the env's contact pose by default).
        base_stiffness_y: What-if knob, N/m: the base's Y stiffness (None: as X; 1e12 locks
            the base along Y, removing its Y mode).
        tip_y_stiffness: What-if knob, N/m: a spring holding the tip along Y, as a no-slip
            contact would (the F/T then reads its force). 0: the frictionless wall of the env.
    """

    k_w: float = 1e5
    b_w: float = 0.0
    base_mass: float = 11.97
    base_stiffness: float = 41977.40143871326
    base_damping: float = 38.17663392642317
    joint_angles: tuple[float, float] | None = None
    base_stiffness_y: float | None = None  # what-if: None = base_stiffness (1e12: base locked in Y)
    tip_y_stiffness: float = 0.0  # what-if: a spring holding the tip along the wall (no-slip contact)

    def pose(self) -> tuple[float, float]:
        from fsmm_gym.sim.rig import CONTACT_JOINT_ANGLES_RAD

        return self.joint_angles or CONTACT_JOINT_ANGLES_RAD


def rig_mass_matrix(q: tuple[float, float], base_mass: float) -> np.ndarray:
    """Inertia of (x_b, y_b, q1, q2) for the arm of Table 4.1 on a translating platform, kg / kg·m².

    With p_i(q) the centre of mass of link i relative to the base, the kinetic energy
    ½ Σ m_i |ẋ_b + J_pi q̇|² + ½ Σ I_i ω_i² (+ the platform's ½ m_p |ẋ_b|²) gives
    ``[[M_tot I, Σ m_i J_pi], [Σ m_i J_piᵀ, M_arm(q)]]``; M_arm (with the reflected rotor
    inertia) is ``PlanarArm.mass_matrix``.
    """
    from fsmm_gym.sim.kinematics import PlanarArm, point_jacobian

    arm = PlanarArm()
    q1, q2 = q
    jp1 = np.array(point_jacobian(arm.c1, 0.0, q1, q2)).reshape(2, 2)  # centre of mass of link 1
    jp2 = np.array(point_jacobian(arm.l1, arm.c2, q1, q2)).reshape(2, 2)  # ... and of link 2
    M = np.zeros((4, 4))
    M[:2, :2] = (base_mass + arm.m1 + arm.m2) * np.eye(2)
    M[:2, 2:] = arm.m1 * jp1 + arm.m2 * jp2
    M[2:, :2] = M[:2, 2:].T
    M[2:, 2:] = arm.mass_matrix(q1, q2)
    return M


RIG_OUTPUTS = ("f_ex", "f_ey", "x_mx", "x_my", "v_mx", "v_my", "a_bx", "a_by", "F_c", "x_b", "y_b")


def rig_plant(p: RigContact) -> tuple[np.ndarray, ...]:
    """Linearized rig in contact: states (q, q̇), q = (x_b, y_b, q1, q2); input the tip force u.

    ``M q̈ + D q̇ + K q = [0; Jᵀ u] + J_wᵀ F_w`` with ``F_w = −k_w X_tip − b_w Ẋ_tip`` along X,
    ``X_tip = x_b + J_x q_arm`` (frictionless wall: no force along Y). About an equilibrium
    the terms (∂Jᵀ/∂q)(u₀ + F_w₀) cancel (u₀ = −F_w₀), and the law's ``M~(q)`` multiplies a
    signal that is zero at equilibrium, so the linearization holds no preload terms.
    Outputs ``RIG_OUTPUTS``: the F/T force (base axes), tip position and velocity relative to
    the base (the encoder readings mapped by J), base acceleration, contact force, base X, Y.
    """
    from fsmm_gym.sim.kinematics import PlanarArm

    q = p.pose()
    arm = PlanarArm()
    J = arm.jacobian(*q)
    M = rig_mass_matrix(q, p.base_mass)
    Minv = np.linalg.inv(M)
    jw = np.array([1.0, 0.0, J[0, 0], J[0, 1]])  # d X_tip / d q
    jy = np.array([0.0, 1.0, J[1, 0], J[1, 1]])  # d Y_tip / d q
    k_by = p.base_stiffness if p.base_stiffness_y is None else p.base_stiffness_y
    K = (np.diag([p.base_stiffness, k_by, 0.0, 0.0]) + p.k_w * np.outer(jw, jw)
         + p.tip_y_stiffness * np.outer(jy, jy))
    Dm = np.diag([p.base_damping, p.base_damping, 0.0, 0.0]) + p.b_w * np.outer(jw, jw)
    Bq = np.zeros((4, 2))
    Bq[2:, :] = J.T
    A = np.zeros((8, 8))
    A[:4, 4:] = np.eye(4)
    A[4:, :4] = -Minv @ K
    A[4:, 4:] = -Minv @ Dm
    B = np.vstack([np.zeros((4, 2)), Minv @ Bq])
    Jx = np.zeros((2, 4))
    Jx[:, 2:] = J
    z4 = np.zeros(4)
    fx = np.concatenate([-p.k_w * jw, -p.b_w * jw])
    fy = np.concatenate([-p.tip_y_stiffness * jy, z4])
    rows = [fx, fy, np.concatenate([Jx[0], z4]), np.concatenate([Jx[1], z4]),
            np.concatenate([z4, Jx[0]]), np.concatenate([z4, Jx[1]]), A[4], A[5], -fx,
            np.eye(8)[0], np.eye(8)[1]]
    C = np.array(rows)
    D = np.zeros((len(rows), 2))
    D[6], D[7] = B[4], B[5]
    return A, B, C, D


def rig_closed_loop(ctrl: object, p: RigContact, dt: float | None = None, physics_dt: float = 5e-4,
                    inertia: np.ndarray | None = None, integrator: str = "exact") -> tuple[np.ndarray, ...]:
    """The rig's linear closed loop from F* to ``RIG_OUTPUTS`` + (u_x, u_y).

    ``dt=None``: continuous; otherwise sampled as the env runs it
    (:func:`~fsmm_gym.validation.task_space.close_loop_sampled`).
    ``inertia`` is the controller's M~ (default: the nominal ``task_space_inertia`` at the pose).
    """
    from fsmm_gym.sim.kinematics import PlanarArm

    if inertia is None:
        inertia = PlanarArm().task_space_inertia(*p.pose())
    P, K = rig_plant(p), task_space_law(ctrl, inertia)
    if dt is None:
        return close_loop(P, K, 8)
    return close_loop_sampled(P, K, 8, dt, physics_dt, {4: 2, 5: 3}, (6, 7), integrator, (range(4), range(4, 8)))


def rig_growth_rate(ctrl: object, p: RigContact, dt: float | None = None, physics_dt: float = 5e-4,
                    omega_min: float = 0.0, integrator: str = "exact", inertia: np.ndarray | None = None) -> tuple[float, float]:
    """(σ, ω) of the rig's least stable linear mode (see :func:`~fsmm_gym.validation.sampled.growth_rate`)."""
    A = rig_closed_loop(ctrl, p, dt, physics_dt, inertia, integrator)[0]
    if dt is None:
        s = np.linalg.eigvals(A)
    else:
        lam = np.linalg.eigvals(A).astype(complex)
        s = np.log(lam[lam != 0]) / dt
    s = s[np.abs(s.imag) >= omega_min]
    z = max(s, key=lambda x: x.real)
    return float(z.real), float(abs(z.imag))


def rig_admittance(ctrl: object, p: RigContact, inertia: np.ndarray | None = None) -> control.TransferFunction:
    """X_tip/F_w of the controlled rig without the wall (k_w = 0), the 2-DOF analogue of T(s).

    Breaking the loop at the wall, ``1 + k_w T(s) = 0`` gives the contact poles exactly as in
    the 1-D theory, so ``analyze_contact_stability`` applies unchanged.
    """
    from fsmm_gym.sim.kinematics import PlanarArm

    free = RigContact(k_w=0.0, b_w=0.0, base_mass=p.base_mass, base_stiffness=p.base_stiffness,
                      base_damping=p.base_damping, joint_angles=p.joint_angles,
                      base_stiffness_y=p.base_stiffness_y, tip_y_stiffness=p.tip_y_stiffness)
    A, B, C, D = rig_plant(free)
    q = free.pose()
    J = PlanarArm().jacobian(*q)
    jw = np.array([1.0, 0.0, J[0, 0], J[0, 1]])
    M = rig_mass_matrix(q, p.base_mass)
    # input F_w along X at the tip: generalized force jw F_w; as an extra plant input
    Bw = np.concatenate([np.zeros(4), np.linalg.solve(M, jw)])[:, None]
    if inertia is None:
        inertia = PlanarArm().task_space_inertia(*q)
    Ac, Bc, Cc, Dc = task_space_law(ctrl, inertia)
    # measured f_e is the wall force itself (an input now): y = C x + D u + E w
    E = np.zeros((C.shape[0], 1))
    E[0, 0] = 1.0
    E[6:8] = Bw[4:6]
    C = C.copy()
    C[0] = 0.0  # the wall term of f_ex is replaced by the input w
    n_meas = 8
    Cy, Dy, Ey = C[:n_meas], D[:n_meas], E[:n_meas]
    Dcy, Bcy = Dc[:, :n_meas], Bc[:, :n_meas]
    G = np.linalg.inv(np.eye(2) - Dcy @ Dy)
    Ux, Uc, Uw = G @ Dcy @ Cy, G @ Cc, G @ Dcy @ Ey
    n, nc = A.shape[0], Ac.shape[0]
    Acl = np.zeros((n + nc, n + nc))
    Acl[:n, :n], Acl[:n, n:] = A + B @ Ux, B @ Uc
    Acl[n:, :n] = Bcy @ (Cy + Dy @ Ux)
    Acl[n:, n:] = Ac + Bcy @ Dy @ Uc
    Bcl = np.vstack([B @ Uw + Bw, Bcy @ (Dy @ Uw + Ey)])
    c_tip = np.concatenate([jw, np.zeros(4 + nc)])[None, :]
    return control.tf(control.ss(Acl, Bcl, c_tip, np.zeros((1, 1))))
