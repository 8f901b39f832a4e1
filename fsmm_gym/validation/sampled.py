"""The 1-DOF loop sampled as the env runs it, and the growth rates of the linear loops.

:func:`sampled_closed_loop` is :func:`~fsmm_gym.validation.one_dof.closed_loop` sampled as the
env runs it (1 kHz hold, Tustin filters, backward-difference velocity; optionally the env's
semi-implicit Euler physics), to quantify what the sampling changes; :func:`growth_rate`
gives the least stable mode of either loop.
"""

from __future__ import annotations

import control
import numpy as np

from fsmm_gym.validation.one_dof import (
    CLOSED_LOOP_OUTPUTS,
    LAW_INPUTS,
    PLANT_OUTPUTS,
    OneDofContact,
    closed_loop,
    plant,
    target_profile,
)
from fsmm_gym.validation.task_space import close_loop_sampled, task_space_law


def sampled_closed_loop(ctrl: object, p: OneDofContact, dt: float = 1e-3, physics_dt: float = 5e-4,
                        m_nominal: float | None = None, integrator: str = "exact") -> tuple[control.StateSpace, np.ndarray]:
    """The loop as the 1-D env runs it: plant held (ZOH) over each control period ``dt``.

    What differs from :func:`~fsmm_gym.validation.one_dof.closed_loop` is only the sampling, modelled as
    the env does it:

    * the command F_k, computed from the samples at t_k = k dt, is held over [t_k, t_k+1);
    * encoder and F/T are sampled at t_k; the encoder velocity is the backward difference
      (x_m[k] − x_m[k−1])/dt; the accelerometer reads the base acceleration at the start of
      the last physics substep, t_k − ``physics_dt`` (MuJoCo's ``qacc`` after ``mj_step``);
    * every filter of the law is the Tustin (bilinear) image of its continuous block, as in
      ``fsmm_gym.baselines.filters`` (Tustin is a substitution s → (2/dt)(z−1)/(z+1), so a
      cascade of Tustin filters is the Tustin image of the product).

    ``integrator="exact"``: the plant is integrated exactly between samples (sampled-data
    theory). ``"euler"``: as the env's semi-implicit Euler substeps (see
    :func:`~fsmm_gym.validation.task_space.close_loop_sampled`).

    Returns:
        ``(sys, x0)``: a discrete ``control.StateSpace`` (time step ``dt``) from F*_k to
        ``CLOSED_LOOP_OUTPUTS`` at t_k (``a_b`` as the accelerometer reads it), and the
        state at rest with the reference filter in steady state for F* = 1 N (scale it by
        the first target).
    """
    m_nom = p.m if m_nominal is None else float(m_nominal)
    G = plant(p)
    meas = [PLANT_OUTPUTS.index(n_) for n_ in LAW_INPUTS[:-1]]
    extra = [PLANT_OUTPUTS.index(n_) for n_ in CLOSED_LOOP_OUTPUTS[:-1]]
    P = (G.A, G.B, G.C[meas + extra], G.D[meas + extra])
    K = task_space_law(ctrl, np.array([[m_nom]]))
    A, B, C, D = close_loop_sampled(P, K, 4, dt, physics_dt, {2: 1}, (3,), integrator, ([0, 2], [1, 3]))
    rows = [4, 3, 6, 7, 8]  # F_c, a_b as the accelerometer reads it, x_m, x_b, F
    C, D = C[rows], D[rows]
    sys = control.ss(A, B, C, D, dt, inputs=["F_star"], outputs=list(CLOSED_LOOP_OUTPUTS), name="sampled_loop")
    return sys, steady_law_state(A, B, K[0].shape[0], dt)


def steady_law_state(A: np.ndarray, B: np.ndarray, n_law: int, dt: float | None) -> np.ndarray:
    """Closed-loop state at rest with the law's states in steady state for r = 1 (bumpless start).

    The law states are the last ``n_law``; the plant and the rest start at zero, and the law
    sees only r (all measurements are zero at rest on the wall with zero force).
    """
    x0 = np.zeros(A.shape[0])
    if n_law:
        Az, Bz = A[-n_law:, -n_law:], B[-n_law:, 0]
        x0[-n_law:] = np.linalg.solve(np.eye(n_law) - Az, Bz) if dt else -np.linalg.solve(Az, Bz)
    return x0


def sampled_step_response(ctrl: object, p: OneDofContact, n_ticks: int, preload: float, target: float,
                          step_time_s: float = 1.0, dt: float = 1e-3, physics_dt: float = 5e-4,
                          m_nominal: float | None = None) -> dict[str, np.ndarray]:
    """:func:`~fsmm_gym.validation.one_dof.step_response` of :func:`sampled_closed_loop`, at t_k = k dt, k = 0 … n_ticks."""
    sys, x0 = sampled_closed_loop(ctrl, p, dt, physics_dt, m_nominal)
    t = dt * np.arange(n_ticks + 1)
    u = target_profile(t + 1e-9 * dt, preload, target, step_time_s)
    r = control.forced_response(sys, T=t, U=u, X0=x0 * u[0])
    y = np.atleast_2d(np.array(r.outputs, dtype=float))
    out = {"time": t}
    for i, name in enumerate(CLOSED_LOOP_OUTPUTS):
        out[name] = y[i]
    return out


def growth_rate(ctrl: object, p: OneDofContact, dt: float | None = None, physics_dt: float = 5e-4,
                m_nominal: float | None = None, omega_min: float = 0.0, integrator: str = "exact") -> tuple[float, float]:
    """(σ, ω) of the least stable closed-loop mode with frequency >= ``omega_min``, 1/s and rad/s.

    ``dt=None``: the continuous loop (:func:`~fsmm_gym.validation.one_dof.closed_loop`); otherwise the
    sampled loop (:func:`sampled_closed_loop`), whose eigenvalues λ map to s = ln(λ)/dt.
    ``omega_min=0`` gives the stability margin (σ > 0: unstable); ``omega_min > 0`` the
    oscillatory mode an envelope fit sees (:func:`~fsmm_gym.validation.simulated.envelope_growth`
    high-passes at 2 Hz).
    """
    if dt is None:
        s = np.linalg.eigvals(closed_loop(ctrl, p, m_nominal).A)
    else:
        lam = np.linalg.eigvals(sampled_closed_loop(ctrl, p, dt, physics_dt, m_nominal, integrator)[0].A).astype(complex)
        s = np.log(lam[lam != 0]) / dt
    s = s[np.abs(s.imag) >= omega_min]
    z = max(s, key=lambda x: x.real)
    return float(z.real), float(abs(z.imag))
