"""The baselines' law in the task space and its closure with a linear plant, any dimension.

Shared by the 1-D sampled loop (:mod:`~fsmm_gym.validation.sampled`) and the 2-DOF rig
(:mod:`~fsmm_gym.validation.rig`): :func:`task_space_law` is the law as a continuous state
space, :func:`close_loop` closes it continuously and :func:`close_loop_sampled` as the envs
run it (command held, Tustin filters, backward-difference velocity, late accelerometer).
"""

from __future__ import annotations

import control
import numpy as np

from fsmm_gym.errors import InvalidParameterError
from fsmm_gym.control.law import POSITION_BASED, as_law
from fsmm_gym.validation.one_dof import _q_inv


def _siso_ss(num, den) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    s = control.ss(control.tf(num, den))
    return np.asarray(s.A), np.asarray(s.B), np.asarray(s.C), np.asarray(s.D)


def _per_axis(blk, d: int):
    a, b, c, dd = blk
    eye = np.eye(d)
    return np.kron(eye, a), np.kron(eye, b), np.kron(eye, c), np.kron(eye, dd)


def task_space_law(ctrl: object, inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The law a controller states (``fsmm_gym.control.law``) in the task space as a continuous state space (A, B, C, D).

    Inputs ``[f_e (d), x_m (d), v_m (d), a_b (d), F* (1)]`` (d = 1 or 2 task axes, deviations
    from the contact pose; ``F*`` moves the set-point by ``F*/k_d`` along X), output the tip
    force f (d), with the isotropic impedance and ``M~ = inertia`` (d × d) of the baselines:

    * force-based: ``f = Q⁻¹[M~/m_d (f_e − b_d v_m − k_d (x_m − X_0) − K/(s+a)² a_b)] − f_e``;
    * position-based: ``f = G_s G_d w + M~ s² G_d w − f_e + k_s (X_0 − x_m) − b_s v_m``,
      ``w = Q⁻¹ f_e``.
    """
    law = as_law(ctrl)
    M = np.atleast_2d(np.asarray(inertia, dtype=float))
    d = M.shape[0]
    m_d, b_d, k_d = law.desired_impedance
    nq, dq = _q_inv(law)
    q = _per_axis(_siso_ss(nq, dq), d)
    n_in = 4 * d + 1
    I = np.eye(d)
    S = {name: np.zeros((d, n_in)) for name in ("f", "x", "v", "a")}
    for i, name in enumerate(("f", "x", "v", "a")):
        S[name][:, i * d:(i + 1) * d] = I
    r = np.zeros((d, n_in))
    r[0, -1] = 1.0  # e_x F*
    if law.structure == POSITION_BASED:
        b_s, k_s = law.servo
        g1 = _per_axis(_siso_ss([b_s, k_s], [m_d, b_d, k_d]), d)
        g2 = _per_axis(_siso_ss([1.0, 0.0, 0.0], [m_d, b_d, k_d]), d)
        aq, bq, cq, dq_ = q
        # w = cq xq + dq Sf u ; p1 = c1 x1 + d1 w ; p2 = c2 x2 + d2 w
        nqs, n1, n2 = aq.shape[0], g1[0].shape[0], g2[0].shape[0]
        A = np.zeros((nqs + n1 + n2,) * 2)
        B = np.zeros((nqs + n1 + n2, n_in))
        iq, i1, i2 = slice(0, nqs), slice(nqs, nqs + n1), slice(nqs + n1, nqs + n1 + n2)
        A[iq, iq], B[iq] = aq, bq @ S["f"]
        w_x = np.zeros((d, nqs + n1 + n2))
        w_x[:, iq] = cq
        w_u = dq_ @ S["f"]
        A[i1, i1] = g1[0]
        A[i1] += g1[1] @ w_x
        B[i1] = g1[1] @ w_u
        A[i2, i2] = g2[0]
        A[i2] += g2[1] @ w_x
        B[i2] = g2[1] @ w_u
        p1_x, p2_x = g1[3] @ w_x, g2[3] @ w_x
        p1_x[:, i1] += g1[2]
        p2_x[:, i2] += g2[2]
        C = p1_x + M @ p2_x
        D = (g1[3] + M @ g2[3]) @ w_u - S["f"] + k_s * (r / k_d - S["x"]) - b_s * S["v"]
        return A, B, C, D
    # force-based
    if law.base_filter is not None:
        h = _per_axis(_siso_ss(law.base_filter.num, law.base_filter.den), d)
    else:
        h = (np.zeros((0, 0)), np.zeros((0, d)), np.zeros((d, 0)), np.zeros((d, d)))
    aq, bq, cq, dq_ = q
    nh, nqs = h[0].shape[0], aq.shape[0]
    ih, iq = slice(0, nh), slice(nh, nh + nqs)
    A = np.zeros((nh + nqs,) * 2)
    B = np.zeros((nh + nqs, n_in))
    A[ih, ih], B[ih] = h[0], h[1] @ S["a"]
    # e = Sf u − k_d Sx u − b_d Sv u + r u − ch xh ;  g = cq xq + dq (M/m_d) e ; f = g − Sf u
    e_u = S["f"] - k_d * S["x"] - b_d * S["v"] + r
    e_x = np.zeros((d, nh + nqs))
    e_x[:, ih] = -h[2]
    Mm = M / m_d
    A[iq, iq] = aq
    A[iq] += bq @ Mm @ e_x
    B[iq] = bq @ Mm @ e_u
    C = dq_ @ Mm @ e_x
    C[:, iq] += cq
    D = dq_ @ Mm @ e_u - S["f"]
    return A, B, C, D


def close_loop(P: tuple, K: tuple, n_meas: int) -> tuple[np.ndarray, ...]:
    """Continuous closure: plant (A, B, C, D) whose first ``n_meas`` outputs feed the law K.

    K = (Ac, Bc, Cc, Dc) with inputs ``[y (n_meas), r (1)]``. Returns (A, B, C, D) from r to
    all plant outputs plus the command u, with states [plant; law].
    """
    A, B, C, D = P
    Ac, Bc, Cc, Dc = K
    Cy, Dy = C[:n_meas], D[:n_meas]
    Dcy, Dcr, Bcy, Bcr = Dc[:, :n_meas], Dc[:, n_meas:], Bc[:, :n_meas], Bc[:, n_meas:]
    G = np.linalg.inv(np.eye(B.shape[1]) - Dcy @ Dy)
    Ux, Uc, Ur = G @ Dcy @ Cy, G @ Cc, G @ Dcr  # u = Ux x + Uc xc + Ur r
    n, nc = A.shape[0], Ac.shape[0]
    Acl = np.zeros((n + nc, n + nc))
    Acl[:n, :n], Acl[:n, n:] = A + B @ Ux, B @ Uc
    Acl[n:, :n] = Bcy @ (Cy + Dy @ Ux)
    Acl[n:, n:] = Ac + Bcy @ Dy @ Uc
    Bcl = np.vstack([B @ Ur, Bcy @ Dy @ Ur + Bcr])
    Ccl = np.vstack([np.hstack([C + D @ Ux, D @ Uc]), np.hstack([Ux, Uc])])
    Dcl = np.vstack([D @ Ur, Ur])
    return Acl, Bcl, Ccl, Dcl


def close_loop_sampled(P: tuple, K: tuple, n_meas: int, dt: float, physics_dt: float,
                       velocity_of: dict[int, int], late_rows: tuple[int, ...],
                       integrator: str = "exact", pos_vel: tuple | None = None) -> tuple[np.ndarray, ...]:
    """Sampled closure as the envs run it, any dimension.

    See :func:`~fsmm_gym.validation.sampled.sampled_closed_loop` for the 1-D case.

    The command is held over ``dt``; measured rows are sampled at t_k except rows in
    ``velocity_of`` (row -> position row: backward difference over ``dt``) and ``late_rows``
    (read at t_k − ``physics_dt``: the accelerometer); K is Tustin-discretized as a whole.

    ``integrator="exact"`` integrates the plant exactly between samples (the sampled-data
    theory: only the controller is discrete). ``"euler"`` integrates it as MuJoCo's Euler
    integrator does, in ``dt/physics_dt`` substeps of semi-implicit Euler
    (v⁺ = v + h a(x, v, u), x⁺ = x + h v⁺; joint damping taken explicitly), which needs
    ``pos_vel = (position indices, velocity indices)`` of the plant state with ẋ_pos = x_vel.

    Returns (Φ, Γ, C, D) from r_k with state [x_k, x_{k−1}, u_{k−1}, z_k] and outputs
    [plant outputs at t_k (measured rows as the law reads them); u_k].
    """
    from scipy.linalg import expm
    from scipy.signal import cont2discrete

    A, B, C, D = P
    n, nu = A.shape[0], B.shape[1]
    n_sub = int(round(dt / physics_dt)) if physics_dt > 0 else 1

    if integrator == "euler":
        ip, iv = (np.asarray(i) for i in pos_vel)
        h = dt / n_sub
        E, Fu = np.eye(n), np.zeros((n, nu))
        # v⁺ = v + h (A_v x + B_v u);  x_p⁺ = x_p + h v⁺
        E[iv] += h * A[iv]
        Fu[iv] = h * B[iv]
        E[ip] += h * E[iv]
        Fu[ip] = h * Fu[iv]

    def propagate(k: int):
        if integrator == "euler":
            Ph, Gm = np.eye(n), np.zeros((n, nu))
            for _ in range(k):
                Ph, Gm = E @ Ph, E @ Gm + Fu
            return Ph, Gm
        tau = k * dt / n_sub
        if tau <= 0:
            return np.eye(n), np.zeros((n, nu))
        Mx = np.zeros((n + nu, n + nu))
        Mx[:n, :n], Mx[:n, n:] = A * tau, B * tau
        Ex = expm(Mx)
        return Ex[:n, :n], Ex[:n, n:]

    if integrator not in ("exact", "euler"):
        raise InvalidParameterError("integrator", integrator, "must be 'exact' or 'euler'")
    Phi, Gam = propagate(n_sub)
    Phi_a, Gam_a = propagate(n_sub - 1) if physics_dt > 0 else (Phi, Gam)
    Ac, Bc, Cc, Dc = K
    nc = Ac.shape[0]
    if nc:
        Ad, Bd, Cd, Dd, _ = cont2discrete((Ac, Bc, Cc, Dc), dt, method="bilinear")
    else:
        Ad, Bd, Cd, Dd = Ac, Bc, Cc, Dc
    ns = 2 * n + nu + nc
    ix, ixp, iu, iz = slice(0, n), slice(n, 2 * n), slice(2 * n, 2 * n + nu), slice(2 * n + nu, ns)
    My = np.zeros((n_meas, ns))
    for i in range(n_meas):
        if i in velocity_of:
            j = velocity_of[i]
            My[i, ix], My[i, ixp] = C[j] / dt, -C[j] / dt
        elif i in late_rows:
            My[i, ixp] = C[i] @ Phi_a
            My[i, iu] = C[i] @ Gam_a + D[i]
        else:
            My[i, ix] = C[i]  # (no feedthrough of u for these rows)
    L = Dd[:, :n_meas] @ My
    L[:, iz] += Cd
    lr = Dd[:, n_meas:]
    Acl = np.zeros((ns, ns))
    Bcl = np.zeros((ns, 1))
    Acl[ix] = Gam @ L
    Acl[ix, ix] += Phi
    Bcl[ix] = Gam @ lr
    Acl[ixp, ix] = np.eye(n)
    Acl[iu] = L
    Bcl[iu] = lr
    Acl[iz] = Bd[:, :n_meas] @ My
    Acl[iz, iz] += Ad
    Bcl[iz] = Bd[:, n_meas:]
    Cout = np.zeros((C.shape[0], ns))
    Cout[:, ix] = C
    Cout[:n_meas] = My  # measured rows as the law sees them
    Ccl = np.vstack([Cout, L])
    Dcl = np.vstack([np.zeros((C.shape[0], 1)), lr])
    return Acl, Bcl, Ccl, Dcl
