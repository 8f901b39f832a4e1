"""The 1-DOF contact of report Fig 3.2 and its linear closed loop, continuous time.

Written from the report's equations rather than from the simulator, so that the two can be
compared (``tests/test_theory_vs_sim.py``, ``bench/theory_vs_sim.py``):
:func:`closed_loop`, :func:`step_response` give the contact with its reference input
(derivation below); :mod:`~fsmm_gym.validation.sampled` samples the same loop as the env runs it.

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
from fsmm_gym.control.law import POSITION_BASED, ImpedanceLaw, as_law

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


def _q_inv(law: ImpedanceLaw) -> tuple[list[float], list[float]]:
    """``Q⁻¹ = (τ2 s + 1)/(τ1 s + 1)`` as (num, den) in its switched-in state, or 1."""
    q = law.lag_inverse
    return ([1.0], [1.0]) if q is None else (list(q.num), list(q.den))


def law_transfer_functions(ctrl: object, m_nominal: float) -> dict[str, tuple[list[float], list[float]]]:
    """The control law as (num, den) per input of ``LAW_INPUTS``: F = Σ G_i u_i.

    Built from the law the controller states (``fsmm_gym.control.law.ImpedanceLaw``: structure, impedance,
    blocks; ``ctrl`` may be the law itself); ``m_nominal`` is the mass the controller assumes
    (``RigSpec.nominal_tip_mass``).

    Raises:
        ControllerMismatchError: For a controller that states no ``ImpedanceLaw``.
    """
    law = as_law(ctrl)
    m_d, b_d, k_d = law.desired_impedance
    nq, dq = _q_inv(law)
    mul = np.polymul
    if law.structure == POSITION_BASED:
        b_s, k_s = law.servo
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
    if law.base_filter is not None:  # − r Q⁻¹ K_b ẍ_b
        kb = law.base_filter
        out["a_b"] = (list(-r * mul(nq, kb.num)), list(mul(dq, kb.den)))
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
