"""Linear closed loops of the contact, to hold the simulator against the theory.

Written from the report's equations rather than from the simulator, so that the two can be
compared (``tests/test_theory_vs_sim.py``, ``bench/theory_vs_sim.py``):

* :func:`closed_loop`, :func:`step_response`: the 1-DOF contact (report Fig 3.2) with its
  reference input, continuous time (derivation below).
* :func:`sampled_closed_loop`, :func:`growth_rate`: the same loop sampled as the env runs it
  (1 kHz hold, Tustin filters, backward-difference velocity; optionally the env's
  semi-implicit Euler physics), to quantify what the sampling changes.
* :func:`rig_closed_loop`, :func:`rig_admittance`, :func:`rig_growth_rate`: the 2-DOF rig of
  Table 4.1 linearized about its contact pose (base X, Y and both joints), continuous or
  sampled; :func:`rig_admittance` is its X_tip/F_wall, the 2-DOF analogue of T(s).
* :func:`simulated_growth_rate`: the growth rate of a small kick about the contact
  equilibrium in the simulator itself, the instability detector of the sweeps;
  :func:`stiffness_edges` / :func:`bisect_edge` find where a test flips.

Plant (Fig 3.2; ``x_b`` base, ``x_m`` the end-effector relative to the base as the encoder
measures it, ``X_e = x_b + x_m`` the tip in the world, measured from the wall surface, +X
into the wall):

    m (ẍ_b + ẍ_m) = F + F_e                       (eq 3.11, the end-effector)
    m_b ẍ_b = −k_b x_b − b_b ẋ_b − F              (eq 3.16: X_b = −G_b F, the reaction)
    F_e = −k_w X_e − b_w Ẋ_e                      (the wall; valid while F_e < 0, in contact)

Control laws (the measured displacement is relative, ``δX_m = x_m − X_0``; the reference
``X_0 = F*/k_d`` is the impedance spring's set-point ``F*/k_d`` inside the wall; ``r = m/m_d``
with the controller's nominal ``m``):

* force-based (eqs 3.17, 3.35, 3.24/3.26):
  ``F = r Q⁻¹ [F_e − b_d ẋ_m − k_d (x_m − X_0) − K(s)/(s+a)² ẍ_b] − F_e``
  (``Q = 1`` without the lag filter; the ``ẍ_b`` term only with base-acceleration feedback,
  where ``r K/(s+a)² ẍ_b = −D(s) s² X_b``);
* position-based (eqs 3.44, 3.42, 3.58), ``G_s = b_s s + k_s``, ``G_d = 1/(m_d s² + K)``:
  ``F = G_s (X_0 + G_f F_e − x_m)`` with ``G_s G_f = (G_s + m s²) G_d Q⁻¹ − 1``.

The derivative of ``K(s) δX_m`` and of the servo ``G_s`` acts on the measurement only
(``ẋ_m`` from the encoder): ``X_0`` steps with the target force and is not differentiated,
which is what the baselines implement; literally ``K(s)(x_m − X_0)`` would add an impulse
``b_d ΔX_0 δ(t)`` at each step of the target.

Eliminating F gives, with ``F = C_f F_e − C_x x_m + C_0 F* + C_a s² x_b`` and
``Δ = 1 + (C_x + C_a s²) G_b``, the closed form

    X_e [m s² Δ + C_x + k_w (C_f + Δ)] = C_0 F*,        F_c = −F_e = (k_w + b_w s) X_e,

whose wall-free part ``(C_f + Δ)/(m s² Δ + C_x)`` is the admittance T(s) of eq 3.23/3.27;
:func:`closed_loop` builds the same loop as a state-space interconnection of the blocks
above, and the tests check that its poles are the roots of ``den T + k_w num T``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from fsmm_gym.errors import InvalidParameterError

LAW_INPUTS = ("F_e", "x_m", "v_m", "a_b", "F_star")

# Force-based 1-D parameter sets whose continuous theory has a *finite* unstable range in the
# 1-D env (m = 10 kg, G_b = 1/(15 s² + 150 s + 37500)). At high frequency the force-based
# admittance tends to −1/(m_d ω²)·e^{jφ} with φ ≈ (b_d/ω)[m/(m_d m_b) + 1/m_d − 1/m_b], so
# the Nyquist plot returns below the negative real axis (and the range closes) only when
# m_d < m + m_b = 25 kg; the shipped 1-D sets (m_d = 50 and 25 kg) have semi-infinite
# ranges. "fig3_8" is the report's own example (m_d = 1, b_d = 1.4, k_d = 1: 1 rad/s,
# ζ = 0.7, m/m_d = 10); "md20" keeps the rig's 1 Hz, ζ = 0.7 with m_d = 20 kg.
FINITE_RANGE_EXAMPLES = {
    "force_md20_1d": {"m_d": 20.0, "b_d": 2 * 0.7 * 2 * math.pi * 20.0, "k_d": 20.0 * (2 * math.pi) ** 2},
    "force_fig3_8_1d": {"m_d": 1.0, "b_d": 1.4, "k_d": 1.0},
}


def example_controller(name: str) -> object:
    """A force-based 1-D baseline of ``FINITE_RANGE_EXAMPLES`` (``task_dim=1``)."""
    from fsmm_gym.baselines import ForceBasedImpedance

    if name not in FINITE_RANGE_EXAMPLES:
        raise InvalidParameterError("name", name, f"must be one of {sorted(FINITE_RANGE_EXAMPLES)}")
    return ForceBasedImpedance(**FINITE_RANGE_EXAMPLES[name], task_dim=1)


def stiffness_edges(is_unstable, k_min: float = 1e2, k_max: float = 1e7, n_grid: int = 61,
                    rtol: float = 1e-3) -> list[float]:
    """Stiffnesses in [k_min, k_max] where ``is_unstable(k)`` flips: log grid, then bisection."""
    ks = np.geomspace(k_min, k_max, n_grid)
    flags = [bool(is_unstable(k)) for k in ks]
    out = []
    for i in range(n_grid - 1):
        if flags[i] != flags[i + 1]:
            a, b = (ks[i], ks[i + 1]) if not flags[i] else (ks[i + 1], ks[i])
            out.append(bisect_edge(is_unstable, a, b, rtol))
    return out


def edges_to_ranges(edges: list[float], unstable_at_min: bool, k_min: float, k_max: float) -> list[tuple[float, float]]:
    """Unstable intervals from sorted flip points and the state at ``k_min``."""
    pts = [k_min, *edges, k_max]
    state = unstable_at_min
    out = []
    for a, b in zip(pts[:-1], pts[1:]):
        if state:
            out.append((a, b))
        state = not state
    return out
PLANT_OUTPUTS = ("F_e", "x_m", "v_m", "a_b", "F_c", "X_e", "x_b")
CLOSED_LOOP_OUTPUTS = ("F_c", "a_b", "x_m", "x_b", "F")


@dataclass(frozen=True)
class OneDofContact:
    """The Fig 3.2 plant against a wall (SI units).

    Attributes:
        m: End-effector mass, kg.
        m_b: Base mass, kg.
        b_b: Base damping, N·s/m.
        k_b: Base stiffness, N/m.
        k_w: Wall stiffness, N/m.
        b_w: Wall damping, N·s/m.
    """

    m: float = 10.0
    m_b: float = 15.0
    b_b: float = 150.0
    k_b: float = 37500.0
    k_w: float = 1e4
    b_w: float = 0.0

    def __post_init__(self) -> None:
        for name in ("m", "m_b", "k_w"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise InvalidParameterError(name, v, "must be finite and > 0")
        for name in ("b_b", "k_b", "b_w"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise InvalidParameterError(name, v, "must be finite and >= 0")


def plant(p: OneDofContact) -> control.StateSpace:
    """The plant in contact: states (x_b, ẋ_b, x_m, ẋ_m), input F, outputs ``PLANT_OUTPUTS``."""
    m, mb, bb, kb, kw, bw = p.m, p.m_b, p.b_b, p.k_b, p.k_w, p.b_w
    # a_b = (−k_b x_b − b_b v_b − F)/m_b ;  F_e = −k_w (x_b + x_m) − b_w (v_b + v_m)
    # a_m = (F + F_e)/m − a_b
    ab = np.array([-kb / mb, -bb / mb, 0.0, 0.0])
    ab_f = -1.0 / mb
    fe = np.array([-kw, -bw, -kw, -bw])
    am = fe / m - ab
    am_f = 1.0 / m - ab_f
    A = np.array([[0, 1, 0, 0], ab, [0, 0, 0, 1], am], dtype=float)
    B = np.array([[0.0], [ab_f], [0.0], [am_f]])
    C = np.array([fe, [0, 0, 1, 0], [0, 0, 0, 1], ab, -fe, [1, 0, 1, 0], [1, 0, 0, 0]], dtype=float)
    D = np.array([[0.0], [0.0], [0.0], [ab_f], [0.0], [0.0], [0.0]])
    return control.ss(A, B, C, D, inputs=["F"], outputs=list(PLANT_OUTPUTS), name="plant")


def _q_inv(ctrl: object) -> tuple[list[float], list[float]]:
    tau1 = getattr(ctrl, "tau1", None)
    if tau1 is None:
        return [1.0], [1.0]
    return [float(ctrl.tau2), 1.0], [float(tau1), 1.0]  # Q⁻¹ = (τ2 s + 1)/(τ1 s + 1)


def law_transfer_functions(ctrl: object, m_nominal: float) -> dict[str, tuple[list[float], list[float]]]:
    """The control law as (num, den) per input of ``LAW_INPUTS``: F = Σ G_i u_i.

    ``ctrl`` is a baseline of ``fsmm_gym.baselines`` (read through its parameters: ``m_d``,
    ``b_d``, ``k_d``, optional ``b_s``/``k_s`` (position-based), ``a`` (acceleration feedback),
    ``tau1``/``tau2`` (lag filter, in its switched-in state)); ``m_nominal`` is the mass the
    controller assumes (``RigSpec.nominal_tip_mass``).
    """
    m_d, b_d, k_d = float(ctrl.m_d), float(ctrl.b_d), float(ctrl.k_d)
    nq, dq = _q_inv(ctrl)
    mul = np.polymul
    if hasattr(ctrl, "b_s"):  # position-based
        b_s, k_s = float(ctrl.b_s), float(ctrl.k_s)
        den_gd = [m_d, b_d, k_d]
        # (G_s + m s²) G_d Q⁻¹ − 1
        num_f = np.polysub(mul([m_nominal, b_s, k_s], nq), mul(den_gd, dq))
        return {
            "F_e": (list(num_f), list(mul(den_gd, dq))),
            "x_m": ([-k_s], [1.0]),
            "v_m": ([-b_s], [1.0]),
            "a_b": ([0.0], [1.0]),
            "F_star": ([k_s / k_d], [1.0]),  # k_s X_0
        }
    r = m_nominal / m_d
    out = {
        "F_e": (list(np.polysub(r * np.asarray(nq), dq)), list(dq)),  # r Q⁻¹ − 1
        "x_m": (list(-r * k_d * np.asarray(nq)), list(dq)),
        "v_m": (list(-r * b_d * np.asarray(nq)), list(dq)),
        "a_b": ([0.0], [1.0]),
        "F_star": (list(r * np.asarray(nq)), list(dq)),  # r Q⁻¹ k_d X_0
    }
    a = getattr(ctrl, "a", None)
    if a is not None:  # − r K/(s + a)² ẍ_b  (no Q in this law)
        out["a_b"] = ([-r * b_d, -r * k_d], [1.0, 2.0 * a, a * a])
    return out


def law_blocks(ctrl: object, m_nominal: float) -> list[control.StateSpace]:
    """One SISO state-space realization per input of ``LAW_INPUTS``, in that order."""
    tfs = law_transfer_functions(ctrl, m_nominal)
    return [control.ss(control.tf(*tfs[k])) for k in LAW_INPUTS]


def control_law(ctrl: object, m_nominal: float) -> control.StateSpace:
    """The law as a state-space block, inputs ``LAW_INPUTS``, output F."""
    blocks = law_blocks(ctrl, m_nominal)
    n = sum(b.nstates for b in blocks)
    A, B = np.zeros((n, n)), np.zeros((n, len(blocks)))
    C, D = np.zeros((1, n)), np.zeros((1, len(blocks)))
    i = 0
    for j, b in enumerate(blocks):
        k = b.nstates
        A[i:i + k, i:i + k], B[i:i + k, j:j + 1], C[:, i:i + k] = b.A, b.B, b.C
        D[0, j] = b.D[0, 0]
        i += k
    return control.ss(A, B, C, D, inputs=list(LAW_INPUTS), outputs=["F"], name="law")


def closed_loop(ctrl: object, p: OneDofContact, m_nominal: float | None = None) -> control.StateSpace:
    """Closed loop from the target force F* (N) to ``CLOSED_LOOP_OUTPUTS``, linear contact.

    The law ``F = C_c x_c + D_c y + D_r F*`` (y the plant outputs ``LAW_INPUTS[:-1]``) and the
    plant ``x' = A x + B F``, ``y = C x + D F`` close through ``(1 − D_c D) F = C_c x_c +
    D_c C x + D_r F*`` (D holds the accelerometer's feedthrough of F).

    Args:
        ctrl: A 1-D baseline controller (see :func:`law_transfer_functions`).
        p: The plant and wall.
        m_nominal: The mass the controller assumes; defaults to ``p.m``.
    """
    m_nom = p.m if m_nominal is None else float(m_nominal)
    G, K = plant(p), control_law(ctrl, m_nom)
    idx = [PLANT_OUTPUTS.index(n) for n in LAW_INPUTS[:-1]]
    Cy, Dy = G.C[idx, :], G.D[idx, :]
    Dc, Dr = K.D[:, :-1], K.D[:, -1:]
    Bc, Br = K.B[:, :-1], K.B[:, -1:]
    gain = 1.0 / (1.0 - float((Dc @ Dy)[0, 0]))  # F = gain (C_c x_c + D_c C x + D_r F*)
    Fx = gain * (Dc @ Cy)  # d F / d x
    Fc = gain * K.C  # d F / d x_c
    Fr = gain * Dr  # d F / d F*
    n, nc = G.nstates, K.nstates
    A = np.zeros((n + nc, n + nc))
    A[:n, :n] = G.A + G.B @ Fx
    A[:n, n:] = G.B @ Fc
    A[n:, :n] = Bc @ (Cy + Dy @ Fx)
    A[n:, n:] = K.A + Bc @ Dy @ Fc
    B = np.vstack([G.B @ Fr, Bc @ Dy @ Fr + Br])
    out = [PLANT_OUTPUTS.index(n_) for n_ in CLOSED_LOOP_OUTPUTS[:-1]]
    C = np.vstack([np.hstack([G.C[out, :] + G.D[out, :] @ Fx, G.D[out, :] @ Fc]), np.hstack([Fx, Fc])])
    D = np.vstack([G.D[out, :] @ Fr, Fr])
    return control.ss(A, B, C, D, inputs=["F_star"], outputs=list(CLOSED_LOOP_OUTPUTS), name="closed_loop")


def closed_form_force_tf(ctrl: object, p: OneDofContact, m_nominal: float | None = None) -> control.TransferFunction:
    """F_c/F* from the closed form of the module docstring (a cross-check of :func:`closed_loop`)."""
    m_nom = p.m if m_nominal is None else float(m_nominal)
    g = {k: control.tf(*v) for k, v in law_transfer_functions(ctrl, m_nom).items()}
    s = control.tf("s")
    G_b = control.tf([1.0], [p.m_b, p.b_b, p.k_b])
    # F = C_f F_e − C_x x_m + C_0 F* + C_a s² x_b, with −C_x x_m = g_x x_m + g_v s x_m
    C_f, C_x, C_0, C_a = g["F_e"], -(g["x_m"] + g["v_m"] * s), g["F_star"], g["a_b"]
    delta = 1 + (C_x + C_a * s * s) * G_b
    wall = control.tf([p.b_w, p.k_w], [1.0])
    return wall * C_0 / (p.m * s * s * delta + C_x + wall * (C_f + delta))


def target_profile(t: np.ndarray, preload: float, target: float, step_time_s: float) -> np.ndarray:
    """The env's target force: ``preload`` before ``step_time_s``, ``target`` from then on."""
    return np.where(np.asarray(t) < step_time_s, preload, target).astype(float)


def initial_state(ctrl: object, p: OneDofContact, target0: float, m_nominal: float | None = None) -> np.ndarray:
    """Closed-loop state at t = 0: at rest, tip on the wall, reference filter in steady state.

    Everything starts at zero except the law's filter on the reference input F*, which the
    baselines start from the steady state of their first input (``SwitchedLagInverse``: the
    lag filter Q⁻¹ switched in bumplessly at tick 0); a zero state there would instead give
    the command a τ2/τ1-fold kick at t = 0. (The other filters' inputs, F_e, x_m, ẋ_m, ẍ_b,
    are all zero at t = 0, so their zero state is their steady state.)
    """
    m_nom = p.m if m_nominal is None else float(m_nominal)
    blocks = law_blocks(ctrl, m_nom)
    x0 = np.zeros(plant(p).nstates + sum(b.nstates for b in blocks))
    i = plant(p).nstates
    for name, b in zip(LAW_INPUTS, blocks):
        if name == "F_star" and b.nstates:
            x0[i:i + b.nstates] = -np.linalg.solve(b.A, b.B[:, 0] * target0)
        i += b.nstates
    return x0


def step_response(ctrl: object, p: OneDofContact, t: np.ndarray, preload: float, target: float,
                  step_time_s: float = 1.0, m_nominal: float | None = None) -> dict[str, np.ndarray]:
    """Linear response from rest with the tip on the wall (F_c = 0) to the target profile.

    The initial state is :func:`initial_state` (what the env's reset gives with
    ``initial_gap_m=0``). Valid while the linear response keeps F_c > 0.

    Returns:
        ``{"time", "F_c", "a_b", "x_m", "x_b", "F"}`` sampled at ``t`` (python-control
        ``forced_response``).
    """
    sys = closed_loop(ctrl, p, m_nominal)
    u = target_profile(t, preload, target, step_time_s)
    x0 = initial_state(ctrl, p, float(u[0]), m_nominal)
    r = control.forced_response(sys, T=np.asarray(t, dtype=float), U=u, X0=x0)
    y = np.atleast_2d(np.array(r.outputs, dtype=float))
    out = {"time": np.array(r.time, dtype=float)}
    for i, name in enumerate(CLOSED_LOOP_OUTPUTS):
        out[name] = y[i]
    return out


# -- the same loop sampled as the env runs it -------------------------------------------------
def sampled_closed_loop(ctrl: object, p: OneDofContact, dt: float = 1e-3, physics_dt: float = 5e-4,
                        m_nominal: float | None = None, integrator: str = "exact") -> tuple[control.StateSpace, np.ndarray]:
    """The loop as the 1-D env runs it: plant held (ZOH) over each control period ``dt``.

    What differs from :func:`closed_loop` is only the sampling, modelled as the env does it:

    * the command F_k, computed from the samples at t_k = k dt, is held over [t_k, t_k+1);
    * encoder and F/T are sampled at t_k; the encoder velocity is the backward difference
      (x_m[k] − x_m[k−1])/dt; the accelerometer reads the base acceleration at the start of
      the last physics substep, t_k − ``physics_dt`` (MuJoCo's ``qacc`` after ``mj_step``);
    * every filter of the law is the Tustin (bilinear) image of its continuous block, as in
      ``fsmm_gym.baselines.filters`` (Tustin is a substitution s → (2/dt)(z−1)/(z+1), so a
      cascade of Tustin filters is the Tustin image of the product).

    ``integrator="exact"``: the plant is integrated exactly between samples (sampled-data
    theory). ``"euler"``: as the env's semi-implicit Euler substeps (see
    :func:`close_loop_sampled`).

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
    """:func:`step_response` of :func:`sampled_closed_loop`, at t_k = k dt, k = 0 … n_ticks."""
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

    ``dt=None``: the continuous loop (:func:`closed_loop`); otherwise the sampled loop
    (:func:`sampled_closed_loop`), whose eigenvalues λ map to s = ln(λ)/dt. ``omega_min=0``
    gives the stability margin (σ > 0: unstable); ``omega_min > 0`` the oscillatory mode an
    envelope fit sees (:func:`envelope_growth` high-passes at 2 Hz).
    """
    if dt is None:
        s = np.linalg.eigvals(closed_loop(ctrl, p, m_nominal).A)
    else:
        lam = np.linalg.eigvals(sampled_closed_loop(ctrl, p, dt, physics_dt, m_nominal, integrator)[0].A).astype(complex)
        s = np.log(lam[lam != 0]) / dt
    s = s[np.abs(s.imag) >= omega_min]
    z = max(s, key=lambda x: x.real)
    return float(z.real), float(abs(z.imag))


# -- growth rate of the contact in the simulator ----------------------------------------------
class RampedReference:
    """A Controller wrapper: the inner law sees the target force ramped in, then a kick.

    An episode that starts on the wall with zero force and a stepped set-point kicks the
    contact hard (the position-based servo steps by k_s F*/k_d, 64 N for the Fig 4.8 gains),
    so that a barely stable mode can bounce the tip off the wall and never settle. With the
    target scaled by a half-cosine ramp over ``ramp_s`` the loop reaches its equilibrium
    quietly; at ``kick_time_s`` a force pulse of ``kick_n`` N (along X) for ``kick_s`` seconds
    is added to the command: a small perturbation about the contact equilibrium whose
    response shows the growth rate of the least stable mode.

    Only the public Controller protocol (bind/reset/command) and ``Measurement`` are used.
    """

    def __init__(self, inner: object, ramp_s: float = 0.8, kick_time_s: float = 1.0, kick_n: float = 0.5,
                 kick_s: float = 0.005) -> None:
        self.inner, self.ramp_s, self.kick_time_s = inner, float(ramp_s), float(kick_time_s)
        self.kick_n, self.kick_s = float(kick_n), float(kick_s)
        self._dt, self._tick = 1e-3, 0

    def bind(self, spec: object) -> None:
        self.inner.bind(spec)
        self._dt = spec.control_dt_s

    def reset(self) -> None:
        self.inner.reset()
        self._tick = 0

    def command(self, measurement: object) -> tuple[float, ...]:
        from fsmm_gym.controller import Measurement

        t = self._tick * self._dt
        self._tick += 1
        scale = 1.0 if t >= self.ramp_s else 0.5 * (1.0 - math.cos(math.pi * t / self.ramp_s))
        m = measurement
        f = list(self.inner.command(Measurement(m.joint_positions, m.joint_velocities, m.force,
                                                m.base_acceleration, m.target_force * scale)))
        if self.kick_time_s <= t < self.kick_time_s + self.kick_s:
            f[0] += self.kick_n
        return tuple(f)


@dataclass(frozen=True)
class SimulatedGrowth:
    """Growth of the perturbation in a simulated episode (:func:`simulated_growth_rate`).

    Attributes:
        sigma: Fitted growth rate of the oscillation envelope, 1/s (> 0: unstable); ``inf``
            when contact was lost so soon after the kick that no fit was possible.
        omega: Dominant oscillation frequency in the fit window, rad/s.
        fit_window_s: (t1, t2) of the fit.
        contact_lost_s: Time of the first contact loss after the kick, s, or None.
        diverged: The physics diverged.
        saturation_fraction: Fraction of control ticks with an actuator at its limit.
        time, contact_force, base_acceleration: The traces (1 kHz ticks; accel (n, dim)).
    """

    sigma: float
    omega: float
    fit_window_s: tuple[float, float]
    contact_lost_s: float | None
    diverged: bool
    saturation_fraction: float
    time: np.ndarray
    contact_force: np.ndarray
    base_acceleration: np.ndarray

    @property
    def unstable(self) -> bool:
        return self.diverged or self.sigma > 0.0


def envelope_growth(t: np.ndarray, y: np.ndarray, t1: float, t2: float) -> tuple[float, float]:
    """(σ, ω): slope of log|peaks| of ``y`` high-passed at 2 Hz over [t1, t2], and its frequency.

    The peaks of |y| are the envelope of a dominant oscillation sampled many times per period
    (a 50 rad/s mode gets 60 samples per half period at 1 kHz); a least-squares line through
    their logarithms gives the growth rate. Returns (nan, nan) with fewer than 4 peaks.
    """
    from scipy.signal import butter, find_peaks, sosfiltfilt

    fs = 1.0 / float(t[1] - t[0])
    y = sosfiltfilt(butter(2, 2.0, btype="highpass", fs=fs, output="sos"), np.asarray(y, dtype=float))
    pk, _ = find_peaks(np.abs(y))
    pk = pk[(t[pk] >= t1) & (t[pk] <= t2)]
    if pk.size:
        pk = pk[np.abs(y[pk]) > 1e-12 * np.abs(y[pk]).max()]  # below round-off: not a signal
    if pk.size < 4:
        return math.nan, math.nan
    sigma = float(np.polyfit(t[pk], np.log(np.abs(y[pk])), 1)[0])
    omega = float(math.pi / np.mean(np.diff(t[pk])))  # peaks of |y| come every half period
    return sigma, omega


def simulated_growth_rate(ctrl: object, wall_stiffness: float, *, env_id: str = "FSMMContact1D-v0",
                          duration_s: float = 5.0, options: dict | None = None, env_kwargs: dict | None = None,
                          ramp_s: float = 0.8, kick_time_s: float = 1.0, kick_n: float = 0.5,
                          settle_s: float = 0.5, signal: str = "base_acceleration") -> SimulatedGrowth:
    """Growth rate of a small perturbation about the contact equilibrium, simulated.

    The env runs noise-free and not randomized with ``ctrl`` wrapped in
    :class:`RampedReference` (target ramped in, then a kick at ``kick_time_s``), wall damping
    0 and the wall at its nominal place unless ``options`` say otherwise, and the target held
    at the preload (``force_step_time_s`` beyond the episode). The envelope of the base
    acceleration along X (``signal="contact_force"``: of the contact force) is fitted from
    ``kick_time_s + settle_s`` until the end or until 50 ms before the first loss of contact:
    the loop is linear only while the tip stays on the wall.
    """
    import gymnasium as gym

    import fsmm_gym  # noqa: F401  (registers the envs)

    wrapped = RampedReference(ctrl, ramp_s, kick_time_s, kick_n)
    kw = dict(controller=wrapped, sensor_noise=False, randomize=False, record_trace=True, initial_gap_m=0.0,
              agent_frequency_hz=10.0, force_step_time_s=1e6)
    kw.update(env_kwargs or {})
    agent_hz = kw["agent_frequency_hz"]
    env = gym.make(env_id, max_episode_steps=int(round(duration_s * agent_hz)), **kw)
    opts = dict(wall_stiffness=float(wall_stiffness), wall_damping=0.0, wall_position_offset=0.0)
    opts.update(options or {})
    env.reset(options=opts)
    forces: list[float] = []
    accel: list[tuple[float, ...]] = []
    saturated: list[bool] = []
    diverged = False
    n_act = env.action_space.shape
    while True:
        _, _, term, trunc, info = env.step(np.zeros(n_act))
        forces += info["trace"]["contact_force"]
        accel += info["trace"]["base_acceleration"]
        saturated += info["trace"]["actuator_saturated"]
        if term:
            diverged = bool(info.get("diverged", True))
        if term or trunc:
            break
    env.close()
    ctrl_dt = 1.0 / kw.get("control_frequency_hz", 1000.0)
    t = ctrl_dt * np.arange(1, len(forces) + 1)
    F = np.asarray(forces)
    A = np.asarray(accel, dtype=float).reshape(len(forces), -1)
    t1 = kick_time_s + settle_s
    t2 = t[-1] - 0.2
    lost = np.flatnonzero((F <= 0.0) & (t > kick_time_s))
    lost_s = float(t[lost[0]]) if lost.size else None
    if lost_s is not None:
        t2 = min(t2, lost_s - 0.05)
    if diverged:
        t2 = min(t2, t[-1] - 0.05)
    if t2 - t1 < 0.3:  # too short for the settle: fit what there is after the kick
        t1 = kick_time_s + 0.05
    y = A[:, 0] if signal == "base_acceleration" else F
    sigma, omega = envelope_growth(t, y, t1, t2) if t2 - t1 >= 0.1 else (math.nan, math.nan)
    if math.isnan(sigma) and (lost_s is not None or diverged):
        sigma = math.inf  # contact lost (or diverged) right after the kick: it grew
    sat = float(np.mean(saturated)) if saturated else 0.0
    return SimulatedGrowth(sigma, omega, (t1, t2), lost_s, diverged, sat, t, F, A)


def bisect_edge(is_unstable, k_stable: float, k_unstable: float, rtol: float = 0.005, max_iter: int = 40) -> float:
    """Geometric bisection for the stiffness where ``is_unstable(k)`` flips, to ``rtol``.

    Args:
        is_unstable: Callable k -> bool.
        k_stable: A stiffness where it is False.
        k_unstable: One where it is True (either side of ``k_stable``).
    """
    a, b = float(k_stable), float(k_unstable)
    for _ in range(max_iter):
        if abs(math.log(b / a)) <= rtol:
            break
        mid = math.sqrt(a * b)
        if is_unstable(mid):
            b = mid
        else:
            a = mid
    return math.sqrt(a * b)


# -- the 2-DOF rig, linearized about its contact pose -----------------------------------------
def _siso_ss(num, den) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    s = control.ss(control.tf(num, den))
    return np.asarray(s.A), np.asarray(s.B), np.asarray(s.C), np.asarray(s.D)


def _per_axis(blk, d: int):
    a, b, c, dd = blk
    eye = np.eye(d)
    return np.kron(eye, a), np.kron(eye, b), np.kron(eye, c), np.kron(eye, dd)


def task_space_law(ctrl: object, inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The baseline law in the task space as a continuous state space (A, B, C, D).

    Inputs ``[f_e (d), x_m (d), v_m (d), a_b (d), F* (1)]`` (d = 1 or 2 task axes, deviations
    from the contact pose; ``F*`` moves the set-point by ``F*/k_d`` along X), output the tip
    force f (d), with the isotropic impedance and ``M~ = inertia`` (d × d) of the baselines:

    * force-based: ``f = Q⁻¹[M~/m_d (f_e − b_d v_m − k_d (x_m − X_0) − K/(s+a)² a_b)] − f_e``;
    * position-based: ``f = G_s G_d w + M~ s² G_d w − f_e + k_s (X_0 − x_m) − b_s v_m``,
      ``w = Q⁻¹ f_e``.
    """
    M = np.atleast_2d(np.asarray(inertia, dtype=float))
    d = M.shape[0]
    m_d, b_d, k_d = float(ctrl.m_d), float(ctrl.b_d), float(ctrl.k_d)
    nq, dq = _q_inv(ctrl)
    q = _per_axis(_siso_ss(nq, dq), d)
    n_in = 4 * d + 1
    I = np.eye(d)
    S = {name: np.zeros((d, n_in)) for name in ("f", "x", "v", "a")}
    for i, name in enumerate(("f", "x", "v", "a")):
        S[name][:, i * d:(i + 1) * d] = I
    r = np.zeros((d, n_in))
    r[0, -1] = 1.0  # e_x F*
    if hasattr(ctrl, "b_s"):  # position-based
        b_s, k_s = float(ctrl.b_s), float(ctrl.k_s)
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
    a = getattr(ctrl, "a", None)
    if a is not None:
        h = _per_axis(_siso_ss([b_d, k_d], [1.0, 2.0 * a, a * a]), d)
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
    """Sampled closure as the envs run it (see :func:`sampled_closed_loop`), any dimension.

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
        from fsmm_gym.rig import CONTACT_JOINT_ANGLES_RAD

        return self.joint_angles or CONTACT_JOINT_ANGLES_RAD


def rig_mass_matrix(q: tuple[float, float], base_mass: float) -> np.ndarray:
    """Inertia of (x_b, y_b, q1, q2) for the arm of Table 4.1 on a translating platform, kg / kg·m².

    With p_i(q) the centre of mass of link i relative to the base, the kinetic energy
    ½ Σ m_i |ẋ_b + J_pi q̇|² + ½ Σ I_i ω_i² (+ the platform's ½ m_p |ẋ_b|²) gives
    ``[[M_tot I, Σ m_i J_pi], [Σ m_i J_piᵀ, M_arm(q)]]``; M_arm (with the reflected rotor
    inertia) is ``PlanarArm.mass_matrix``.
    """
    from fsmm_gym.kinematics import PlanarArm

    arm = PlanarArm()
    q1, q2 = q
    s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
    jp1 = arm.c1 * np.array([[-s1, 0.0], [c1, 0.0]])
    jp2 = np.array([[-arm.l1 * s1 - arm.c2 * s12, -arm.c2 * s12], [arm.l1 * c1 + arm.c2 * c12, arm.c2 * c12]])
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
    from fsmm_gym.kinematics import PlanarArm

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

    ``dt=None``: continuous; otherwise sampled as the env runs it (:func:`close_loop_sampled`).
    ``inertia`` is the controller's M~ (default: the nominal ``task_space_inertia`` at the pose).
    """
    from fsmm_gym.kinematics import PlanarArm

    if inertia is None:
        inertia = PlanarArm().task_space_inertia(*p.pose())
    P, K = rig_plant(p), task_space_law(ctrl, inertia)
    if dt is None:
        return close_loop(P, K, 8)
    return close_loop_sampled(P, K, 8, dt, physics_dt, {4: 2, 5: 3}, (6, 7), integrator, (range(4), range(4, 8)))


def rig_growth_rate(ctrl: object, p: RigContact, dt: float | None = None, physics_dt: float = 5e-4,
                    omega_min: float = 0.0, integrator: str = "exact", inertia: np.ndarray | None = None) -> tuple[float, float]:
    """(σ, ω) of the rig's least stable linear mode (see :func:`growth_rate`)."""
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
    from fsmm_gym.kinematics import PlanarArm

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
