"""Inner control laws stated once, as linear blocks, and their compiled runtime.

Every analytical baseline is an ``ImpedanceLaw``: the desired impedance ``m_d s² + b_d s + k_d``
(isotropic), optional continuous SISO ``Block``s applied per task axis, and one of two
structures (report chapter 3), in the base axes of the task space:

* ``FORCE_BASED`` (eqs 3.6, 3.17, 3.35, 3.24/3.26):
  ``f = Q⁻¹[ M~ m_d⁻¹ (f_e − b_d v − k_d (x − X_0) − K_b(s) a_b) ] − f_e``
* ``POSITION_BASED`` (eqs 3.42–3.44, 3.58):
  ``f = G_s G_d w + M~ s² G_d w − f_e + k_s (X_0 − x) − b_s v``,  ``w = Q⁻¹ f_e``

with the blocks ``lag_inverse`` (``Q⁻¹``, switched in at ``q_enable_time_s``, bumpless),
``base_filter`` (``K_b``, on the accelerometer) and, for the position-based structure,
``servo_impedance = G_s G_d`` and ``inertia_impedance = s² G_d``. A force-based law's ``b_d`` and
``k_d`` may vary per episode and tick (``L_VARIABLE``: read from the law state, where
``fsmm_gym.control.impedance`` moves them); with ``k_d = 0`` the spring term is its limit ``-F*`` along
the wall normal (no set-point). ``x`` is the measured tip
position relative to the base, ``v = J(q) q̇`` its rate, ``M~ = (J M⁻¹ Jᵀ)⁻¹`` the nominal
task-space inertia, evaluated quasi-statically in the compiled law itself (closed form,
``fsmm_gym.sim.kinematics``; re-evaluated at the measured joints when one has moved more than
``REFRESH_RAD`` since the last evaluation: over 1 mrad ``M~`` changes by < 0.3 %), and the
set-point ``X_0 = (nominal_wall_x + F*/k_d, contact_y + y_s)`` with ``y_s`` the tangential offset a
task may schedule (``fsmm_gym.sim.sensors.MeasurementRow.setpoint_column``; 0 by default).

From this one statement ``fsmm_gym.validation`` builds the linear models (transfer
functions, state spaces) and ``LawProgram`` the runtime: each block discretized once with
Tustin's method at the control period (``fsmm_gym.control.discrete``) and run by the compiled
``law_command`` inside the batched core.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from fsmm_gym.control.controller import RigSpec, resolve_controller
from fsmm_gym.control.discrete import MAX_ORDER, N_FILTER, Block, filter_reset, filter_step, pack_filter, steady_gain
from fsmm_gym.errors import ControllerMismatchError, InvalidParameterError
from fsmm_gym.sim.kinematics import A_L1, A_L2, N_ARM, point_jacobian, task_space_inertia, tip_position

FORCE_BASED, POSITION_BASED = "force_based", "position_based"
STRUCTURES = (FORCE_BASED, POSITION_BASED)
REFRESH_RAD = 1e-3  # joint motion (rad) after which J and M~ are re-evaluated

# law parameters (one vector per law)
(L_POSITION, L_BD, L_KD, L_INV_MD, L_KS, L_BS, L_HAS_Q, L_Q_TICK, L_HAS_BASE, L_WALL_X, L_CONTACT_Y,
 L_FIXED, L_VARIABLE, L_PRE_LAG) = range(14)
L_Q = 14  # then four packed filters: Q⁻¹, K_b, G_s G_d, s² G_d
L_BASE, L_SERVO, L_INERTIA = L_Q + N_FILTER, L_Q + 2 * N_FILTER, L_Q + 3 * N_FILTER
L_ARM = L_Q + 4 * N_FILTER  # then the nominal arm's constants (fsmm_gym.sim.kinematics.arm_constants)
N_LAW = L_ARM + N_ARM
# law state (one row per episode): tick, Q active, started, the applied (b_d, k_d) of a variable
# impedance (L_VARIABLE set: fsmm_gym.control.impedance), then 2 axes x MAX_ORDER states per filter
S_TICK, S_Q_ACTIVE, S_STARTED, S_BD, S_KD = range(5)
Z_Q, Z_BASE, Z_SERVO, Z_INERTIA = (5 + 2 * MAX_ORDER * k for k in range(4))
N_LAW_STATE = 5 + 8 * MAX_ORDER
# task-model cache (one row per episode): evaluated?, q at evaluation (2), J (2x2), M~ (2x2)
T_HAS, T_QREF, T_JAC, T_INERTIA = 0, 1, 3, 7
N_TASK = 11
N_LAW_WORK = 10  # law_command's scratch: tip position, velocity, set-point, and two force pairs


@dataclass(frozen=True)
class ImpedanceLaw:
    """One analytical law: structure, impedance and blocks (module docstring).

    Attributes:
        structure: ``FORCE_BASED`` or ``POSITION_BASED``.
        m_d: Desired mass, kg. b_d: desired damping, N·s/m. k_d: desired stiffness, N/m.
        lag_inverse: ``Q⁻¹(s)`` or None (``Q = 1``).
        q_enable_time_s: When ``Q⁻¹`` is switched in, s after reset.
        base_filter: ``K_b(s)`` on the accelerometer (force-based structure) or None.
        servo: ``(b_s, k_s)`` of the PD servo ``G_s = b_s s + k_s`` (position-based structure).
    """

    structure: str
    m_d: float
    b_d: float
    k_d: float
    lag_inverse: Block | None = None
    q_enable_time_s: float = 0.0
    base_filter: Block | None = None
    servo: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if self.structure not in STRUCTURES:
            raise InvalidParameterError("structure", self.structure, f"must be one of {STRUCTURES}")
        if (self.servo is not None) != (self.structure == POSITION_BASED):
            raise InvalidParameterError("servo", self.servo, "a position-based law needs a servo, a force-based one none")
        if self.base_filter is not None and self.structure != FORCE_BASED:
            raise InvalidParameterError("base_filter", self.base_filter, "only the force-based structure feeds back a_b")

    @property
    def desired_impedance(self) -> tuple[float, float, float]:
        """``(m_d, b_d, k_d)``: the denominator of ``G_d``."""
        return (self.m_d, self.b_d, self.k_d)

    @property
    def servo_impedance(self) -> Block:
        """``G_s G_d = (b_s s + k_s)/(m_d s² + b_d s + k_d)`` (position-based)."""
        return Block(tuple(self.servo or (0.0, 0.0)), self.desired_impedance)

    @property
    def inertia_impedance(self) -> Block:
        """``s² G_d = s²/(m_d s² + b_d s + k_d)`` (position-based)."""
        return Block((1.0, 0.0, 0.0), self.desired_impedance)


def as_law(controller: object) -> ImpedanceLaw:
    """The ``ImpedanceLaw`` itself, the one a controller states through ``law()``, or that of
    the controller a name stands for (``fsmm_gym.control.controller.resolve_controller``).

    Raises:
        ControllerMismatchError: If the object states no ``ImpedanceLaw`` (a controller that
            cannot run in the batched core, or that no linear model can be built for).
        UnknownParameterError: For a name that is no controller's, listing the names.
    """
    if isinstance(controller, ImpedanceLaw):
        return controller
    if isinstance(controller, str):
        controller = resolve_controller(controller)
    state = getattr(controller, "law", None)
    if not callable(state):
        raise ControllerMismatchError(
            f"controller {type(controller).__name__} states no law: it needs law() returning an "
            "fsmm_gym.control.law.ImpedanceLaw (see fsmm_gym.control.controller.Controller) to run in the batched core")
    law = state()
    if not isinstance(law, ImpedanceLaw):
        raise ControllerMismatchError(f"{type(controller).__name__}.law() returned {type(law).__name__}, "
                                      "not an fsmm_gym.control.law.ImpedanceLaw")
    return law


def law_of(controller: object, spec: RigSpec) -> ImpedanceLaw:
    """The law a controller (or the controller a name stands for) states (``as_law``), checked
    against the rig (its ``check_rig``; a mismatch of a named controller names it)."""
    name = controller if isinstance(controller, str) else None
    if name is not None:
        controller = resolve_controller(name)
    check = getattr(controller, "check_rig", None)
    if callable(check):
        try:
            check(spec)
        except ControllerMismatchError as exc:
            if name is None:
                raise
            raise ControllerMismatchError(f"controller {name!r}: {exc}") from None
    return as_law(controller)


def law_parameters(law: ImpedanceLaw, spec: RigSpec) -> np.ndarray:
    """The law discretized at ``spec.control_dt_s`` and packed for ``law_command``."""
    p = np.zeros(N_LAW)
    dt = spec.control_dt_s
    p[L_POSITION] = float(law.structure == POSITION_BASED)
    p[L_BD], p[L_KD], p[L_INV_MD] = law.b_d, law.k_d, 1.0 / law.m_d
    if law.servo is not None:
        p[L_BS], p[L_KS] = law.servo
        _pack_started(law.servo_impedance, "servo_impedance", dt, p, L_SERVO)
        _pack_started(law.inertia_impedance, "inertia_impedance", dt, p, L_INERTIA)
    if law.lag_inverse is not None:
        p[L_HAS_Q], p[L_Q_TICK] = 1.0, math.ceil(law.q_enable_time_s / dt - 1e-9)
        _pack_started(law.lag_inverse, "lag_inverse", dt, p, L_Q)
    if law.base_filter is not None:
        p[L_HAS_BASE] = 1.0
        pack_filter(law.base_filter, dt, p, L_BASE)
    p[L_WALL_X] = spec.nominal_wall_x
    p[L_CONTACT_Y] = spec.contact_position[1] if spec.task_dim == 2 else 0.0
    if spec.arm is not None:
        p[L_ARM:L_ARM + N_ARM] = spec.arm.constants
    p[L_FIXED] = float(spec.arm is None)
    return p


def _pack_started(block: Block, name: str, dt: float, p: np.ndarray, offset: int) -> None:
    """Pack a block that starts from the steady state of its first input (it must have one)."""
    pack_filter(block, dt, p, offset)
    if not math.isfinite(steady_gain(p, offset)):
        raise InvalidParameterError(name, block, "integrates (pole at s = 0): it cannot start from a steady state")


def reset_task_model(spec: RigSpec, row: np.ndarray) -> None:
    """Clear a task-model row at reset (the fixed 1-D model: J = 1, M~ = m, evaluated once)."""
    row[:] = 0.0
    if spec.arm is None:
        row[T_HAS], row[T_JAC], row[T_INERTIA] = 1.0, 1.0, spec.nominal_tip_mass


@njit(cache=True)
def refresh_task_model(lp, meas, tm):
    """Evaluate J and M~ of the law's nominal arm (``lp[L_ARM:]``) into the task-model row ``tm``
    at the measured joints ``meas[:2]`` unless they are within ``REFRESH_RAD`` of its last
    evaluation (a fixed 1-D model is never re-evaluated)."""
    if lp[L_FIXED] != 0.0:
        return
    q1, q2 = meas[0], meas[1]
    if not (tm[T_HAS] == 0.0 or abs(q1 - tm[T_QREF]) > REFRESH_RAD or abs(q2 - tm[T_QREF + 1]) > REFRESH_RAD):
        return
    arm = lp[L_ARM:L_ARM + N_ARM]
    tm[T_HAS], tm[T_QREF], tm[T_QREF + 1] = 1.0, q1, q2
    tm[T_JAC], tm[T_JAC + 1], tm[T_JAC + 2], tm[T_JAC + 3] = point_jacobian(arm[A_L1], arm[A_L2], q1, q2)
    m11, m12, m22 = task_space_inertia(arm, q1, q2)
    tm[T_INERTIA], tm[T_INERTIA + 1], tm[T_INERTIA + 2], tm[T_INERTIA + 3] = m11, m12, m12, m22


@njit(cache=True, inline="always")
def _q_stage(lp, ls, n, u, at):
    """``Q⁻¹`` per axis of ``u[at:at + n]`` from its enable tick on (bumpless start); identity otherwise (in place)."""
    if lp[L_HAS_Q] == 0.0:
        return
    if ls[S_Q_ACTIVE] == 0.0:
        if ls[S_TICK] < lp[L_Q_TICK]:
            return
        for i in range(n):
            filter_reset(lp, L_Q, ls, Z_Q + MAX_ORDER * i, u[at + i])
        ls[S_Q_ACTIVE] = 1.0
    for i in range(n):
        u[at + i] = filter_step(lp, L_Q, ls, Z_Q + MAX_ORDER * i, u[at + i])


@njit(cache=True, inline="always")
def _times_inertia(tm, n, u, at):
    """``u[at:at + n] = M~ u[at:at + n]`` with the task model's M~ (in place)."""
    m = T_INERTIA
    if n == 1:
        u[at] = tm[m] * u[at]
    else:
        u0 = tm[m] * u[at] + tm[m + 1] * u[at + 1]
        u[at + 1] = tm[m + 2] * u[at] + tm[m + 3] * u[at + 1]
        u[at] = u0


@njit(cache=True, inline="always")
def tip_velocity(tm, n, meas, v, at=0):
    """``v = J(q) q̇`` (m/s, base axes) of a measurement row with the task model's J, into ``v[at:at + n]``."""
    j = T_JAC
    if n == 1:
        v[at] = tm[j] * meas[1]
    else:
        v[at] = tm[j] * meas[2] + tm[j + 1] * meas[3]
        v[at + 1] = tm[j + 2] * meas[2] + tm[j + 3] * meas[3]


# where law_command keeps its vectors in its scratch ``work`` (N_LAW_WORK floats), at offsets rather than in
# slices (a slice is a new array, whose reference count changes unless the scratch is a borrowed view)
W_X, W_V, W_X0, W_U, W_G = 0, 2, 4, 6, 8


@njit(cache=True)
def law_command(lp, ls, tm, n, meas, out, pre_lag, work):
    """Tip force (N, base axes) into ``out`` for a measurement row, the task model ``tm`` first
    re-evaluated at these joints where they moved (``refresh_task_model``). With ``L_PRE_LAG``
    set (force-based), ``pre_lag`` (N) is added in front of ``Q⁻¹``. ``work`` is scratch of
    ``N_LAW_WORK`` floats (the caller allocates it once, not every tick): the tip position, its
    velocity, the set-point, the force-based inner term and the position-based inertia term
    (``W_*``). The measured force is ``meas[2 n:3 n]``."""
    refresh_task_model(lp, meas, tm)
    tip_velocity(tm, n, meas, work, W_V)
    if n == 1:
        work[W_X] = meas[0] + lp[L_WALL_X]
    else:
        work[W_X], work[W_X + 1] = tip_position(0.0, 0.0, lp[L_ARM + A_L1], lp[L_ARM + A_L2], meas[0], meas[1])
        work[W_X0 + 1] = lp[L_CONTACT_Y]
        if meas.shape[0] > 5 * n + 2:  # a full measurement row carries the set-point's tangential offset
            work[W_X0 + 1] += meas[5 * n + 2]
    b_d, k_d = lp[L_BD], lp[L_KD]
    if lp[L_VARIABLE] != 0.0:
        b_d, k_d = ls[S_BD], ls[S_KD]
    fe = 2 * n  # the measured force's first column
    if k_d != 0.0:
        work[W_X0] = lp[L_WALL_X] + meas[4 * n] / k_d
    if lp[L_POSITION] == 0.0:
        for i in range(n):
            kxb = 0.0
            if lp[L_HAS_BASE] != 0.0:
                kxb = filter_step(lp, L_BASE, ls, Z_BASE + MAX_ORDER * i, meas[3 * n + i])
            spring = k_d * (work[W_X + i] - work[W_X0 + i]) if k_d != 0.0 else (-meas[4 * n] if i == 0 else 0.0)
            work[W_U + i] = meas[fe + i] - b_d * work[W_V + i] - spring - kxb
        _times_inertia(tm, n, work, W_U)
        for i in range(n):
            work[W_U + i] *= lp[L_INV_MD]
        if lp[L_PRE_LAG] != 0.0:
            for i in range(n):
                work[W_U + i] += pre_lag[i]
        _q_stage(lp, ls, n, work, W_U)
        for i in range(n):
            out[i] = work[W_U + i] - meas[fe + i]
    else:
        for i in range(n):
            work[W_U + i] = meas[fe + i]
        _q_stage(lp, ls, n, work, W_U)
        if ls[S_STARTED] == 0.0:
            for i in range(n):
                filter_reset(lp, L_SERVO, ls, Z_SERVO + MAX_ORDER * i, work[W_U + i])
                filter_reset(lp, L_INERTIA, ls, Z_INERTIA + MAX_ORDER * i, work[W_U + i])
            ls[S_STARTED] = 1.0
        for i in range(n):
            out[i] = filter_step(lp, L_SERVO, ls, Z_SERVO + MAX_ORDER * i, work[W_U + i])
            work[W_G + i] = filter_step(lp, L_INERTIA, ls, Z_INERTIA + MAX_ORDER * i, work[W_U + i])
        _times_inertia(tm, n, work, W_G)
        k_s, b_s = lp[L_KS], lp[L_BS]
        for i in range(n):
            out[i] += work[W_G + i] - meas[fe + i] + k_s * (work[W_X0 + i] - work[W_X + i]) - b_s * work[W_V + i]
    ls[S_TICK] += 1.0


@njit(cache=True)
def law_commands(lp, ls, tm, n, meas, out):
    """``law_command`` for every row of a batch (no residual in front of ``Q⁻¹``)."""
    none, work = np.zeros(n), np.empty(N_LAW_WORK)
    for b in range(meas.shape[0]):
        law_command(lp, ls[b], tm[b], n, meas[b], out[b], none, work)


class LawRuntime:
    """A law's state for ``num_slots`` independent signal streams, run from Python.

    The batched core keeps its own tables and calls ``law_command`` inside its compiled loop;
    this is the same runtime for callers that hold measurements instead of a simulation (a
    baseline's ``command`` and ``predict``).
    """

    def __init__(self, law: ImpedanceLaw, spec: RigSpec, num_slots: int = 1) -> None:
        self.law, self.spec, self.num_slots = law, spec, int(num_slots)
        self.params = law_parameters(law, spec)
        self.state = np.zeros((self.num_slots, N_LAW_STATE))
        self.task_model = np.zeros((self.num_slots, N_TASK))
        for b in range(self.num_slots):
            self.reset(b)

    def reset(self, slot: int) -> None:
        """Clear one stream's filter states and tick counter (start of an episode)."""
        self.state[slot] = 0.0
        reset_task_model(self.spec, self.task_model[slot])

    def commands(self, meas: np.ndarray) -> np.ndarray:
        """Tip forces (num_slots, task_dim) for measurement rows (num_slots, >= 4 d + 1)."""
        n = self.spec.task_dim
        out = np.zeros((self.num_slots, n))
        law_commands(self.params, self.state, self.task_model, n, meas, out)
        return out
