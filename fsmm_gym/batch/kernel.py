"""The compiled inner loop of the batched core: B episodes advanced by one agent step.

``advance_batch`` runs, for every active slot of a batch and every control tick of the step,
the pieces that the layers below define once: the task's schedules for the tick (the
``StepInputs.schedule`` columns of ``fsmm_gym.tasks.base.CHANNELS``: the wall moved by
``fsmm_gym.sim.wall.schedule_wall``, external forces on the base and tip, a command
disturbance, the set-point's tangential offset, F/T bias and delay), the inner law
(``fsmm_gym.control.law.law_command``, which re-evaluates its task-space model in place), the
torque map (``torque_map``, here), the physics with its wall (``fsmm_gym.sim.physics.advance``),
the sensors (``fsmm_gym.sim.sensors.measure``) and the compiled contact terms
(``fsmm_gym.tasks.contact_terms.tick_costs``); at the end of a slot's step it evaluates their
reward and cost (``step_reward``) and encodes the observation
(``fsmm_gym.control.observation.encode_row``). It records the true signals of every tick (the trace).
Slots are independent: a slot's numbers never depend on the others, so results do not depend
on the batch size or on which episodes share a batch. ``advance_slot`` is one slot's whole step;
``advance_batch`` runs the slots in turn and ``advance_batch_threaded`` shares them among numba's
threads, with the same numbers.

Its inputs come in five groups (named tuples of arrays and numbers, one field per option):
``StepConstants`` (what the batch's options fix), ``SlotTables`` (each slot's persistent rows),
``StepInputs`` (this step's actions and schedules), ``StepOutputs`` (what the step produced) and
``SlotScratch`` (each slot's working vectors). The core owns every array of them, and the drivers
use them through borrowed views (``fsmm_gym.batch.borrowed``: no reference count to change at
every tick).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from fsmm_gym.batch.borrowed import borrowed_fields
from fsmm_gym.control.impedance import impedance_observation, impedance_tick
from fsmm_gym.sim.kinematics import point_jacobian
from fsmm_gym.control.law import L_PRE_LAG, N_LAW_WORK, S_BD, S_KD, law_command, tip_velocity
from fsmm_gym.sim.native import P_QACC, P_QPOS, f64_view
from fsmm_gym.control.observation import FORCE_SCALE_N, INTEGRAL_LIMIT_S, encode_row
from fsmm_gym.control.passivity import tank_step
from fsmm_gym.control.supervisor import G_GATE, supervisor_tick
from fsmm_gym.sim.physics import MODEL_1D, advance
from fsmm_gym.sim.wall import (S_FORCE, S_PENETRATION, S_TANGENTIAL, S_TIP_X, S_TIP_Y, W_BASE_FX, W_DAMPING, W_STIFFNESS,
                               W_TIP_FX, W_X, W_X_NOMINAL, schedule_wall)
from fsmm_gym.sim.sensors import measure
from fsmm_gym.tasks.base import (CH_BASE_FORCE, CH_FORCE_BIAS, CH_FORCE_DELAY, CH_FORCE_LOWPASS, CH_SETPOINT,
                                 CH_TIP_FORCE, CH_WALL_DAMPING, CH_WALL_POSITION, CH_WALL_STIFFNESS, COL_BASE_FORCE,
                                 COL_COMMAND, COL_FORCE_BIAS, COL_FORCE_DELAY, COL_FORCE_LOWPASS, COL_SETPOINT,
                                 COL_TARGET, COL_TIP_FORCE, COL_WALL_DAMPING, COL_WALL_POSITION, COL_WALL_STIFFNESS)
from fsmm_gym.tasks.contact_terms import COST_TERMS, N_ACCUMULATORS, REWARD_TERMS, step_reward, tick_costs

# columns of a slot's step-output row: the task's per-tick sums first (fsmm_gym.tasks.force_step.A_*), then
O_TICKS, O_SATURATED, O_CLIPPED, O_EFFORT, O_DIVERGED = range(N_ACCUMULATORS, N_ACCUMULATORS + 5)
O_REWARD = N_ACCUMULATORS + 5  # then the reward terms, cost, cost terms (fsmm_gym.tasks.force_step.step_reward)
N_STEP_TERMS = len(REWARD_TERMS) + 1 + len(COST_TERMS)  # fsmm_gym.batch.readouts.STEP_TERMS
N_OUT = O_REWARD + 1 + N_STEP_TERMS
# columns of a slot's info row (the per-step info, written by ``write_info``): readouts after the
# step, the step terms, then the base acceleration and the commanded force (task_dim each) and,
# in the variable-impedance mode, the applied (b_d, k_d); ``info_width`` gives the whole row
(I_TIME, I_TARGET, I_CONTACT, I_MEASURED, I_PENETRATION, I_IN_CONTACT, I_DIVERGED, I_CLIPPED,
 I_SATURATION) = range(9)
I_TERMS = 9
I_BASE_ACCELERATION = I_TERMS + N_STEP_TERMS


def info_width(n: int) -> int:
    """Columns of an info row for task dimension ``n`` (``I_*``, the vectors, the impedance pair)."""
    return I_BASE_ACCELERATION + 2 * n + 2


class StepConstants(NamedTuple):
    """What a batch's options fix for its whole life (``fsmm_gym.batch.core.BatchedCore``)."""

    kind: int  # fsmm_gym.sim.physics.MODEL_1D or MODEL_RIG
    n: int  # task dimension
    substeps: int  # physics steps per control tick
    has_law: bool  # an inner law runs (else the action is the whole command)
    law_params: np.ndarray  # fsmm_gym.control.law.law_parameters
    sensor_consts: np.ndarray  # fsmm_gym.sim.sensors.SensorSuite.constants
    torque_consts: np.ndarray  # torque_map
    task_consts: np.ndarray  # fsmm_gym.tasks.base.Task.constants
    scheduled: np.ndarray  # (len(CHANNELS),) bool: the channels the task schedules (fsmm_gym.tasks.base)
    obs_width: int  # the observation's columns the kernel writes (the task's own entries follow)
    setpoint_at: int  # the measurement row's set-point column (fsmm_gym.sim.sensors.MeasurementRow)
    obs_consts: np.ndarray  # fsmm_gym.control.observation.ObservationLayout.constants
    scale: float  # the held value of an action is action x scale
    residual_alpha: float  # low-pass of the residual per tick (0: applied as held)
    integral_dt: float  # control period of the force-error integral (0: not observed)
    impedance_consts: np.ndarray  # fsmm_gym.control.impedance (variable-impedance mode)
    impedance_at: int  # where the tail holds the applied impedance (-1: residual mode)
    tank_consts: np.ndarray  # (capacity J, control dt s) of the energy tank
    tank_at: int  # where the tail holds the tank level (-1: no tank)
    supervisor_consts: np.ndarray  # fsmm_gym.control.supervisor (empty: no residual supervisor)
    control_dt: float  # s


class SlotTables(NamedTuple):
    """Every slot's rows that persist from step to step (row ``b``: slot ``b``)."""

    pointers: np.ndarray  # (B, N_POINTERS) MuJoCo pointers (fsmm_gym.sim.native)
    walls: np.ndarray  # (B, N_WALL) fsmm_gym.sim.physics
    states: np.ndarray  # (B, N_STATE) fsmm_gym.sim.physics
    meas: np.ndarray  # (B, sensor row) the last measurement
    stds: np.ndarray  # (B, 2) sensor noise
    law_state: np.ndarray  # (B, N_LAW_STATE)
    task_model: np.ndarray  # (B, N_TASK) the law's quasi-static J and M~
    ticks: np.ndarray  # (B,) control ticks of the episode so far
    residual: np.ndarray  # (B, d) the low-passed applied force, N
    commands: np.ndarray  # (B, d) the last tick's command, N
    tail: np.ndarray  # (B, tail) the observation's extra entries
    obs: np.ndarray  # (B, obs size) float32
    measured_force: np.ndarray  # (B,) F/T along the wall normal at the last observation, N
    supervisor: np.ndarray  # (B, N_SUPERVISOR_STATE) fsmm_gym.control.supervisor


class StepInputs(NamedTuple):
    """One agent step's inputs (tick ``k`` of the step: column ``k``)."""

    actions: np.ndarray  # (B, action size) normalized actions
    push: np.ndarray  # (B, action size) scratch: the held value of the action
    schedule: np.ndarray  # (B, L, N_SCHEDULE_COLUMNS) the task's channels (fsmm_gym.tasks.base), L >= T ticks
    schedule_start: np.ndarray  # (B,) int64: the episode tick before each slot's first schedule row
    offsets: np.ndarray  # (B,) int64 scratch: the schedule row of each slot's first tick of this step
    noise: np.ndarray  # (B, T, 2 d) standard normal sensor noise
    active: np.ndarray  # (B,) bool


class StepOutputs(NamedTuple):
    """What one agent step produced per slot: ``out`` (zero at the start, ``N_OUT`` columns), the
    info rows and the trace."""

    out: np.ndarray  # (B, N_OUT)
    info: np.ndarray  # (B, info_width(d)) written by write_info
    trace_force: np.ndarray  # (B, T) contact force, N
    trace_accel: np.ndarray  # (B, T, d) base acceleration, m/s²
    trace_sat: np.ndarray  # (B, T) bool, an actuator saturated
    trace_tangential: np.ndarray  # (B, T) friction force on the tip along +Y, N
    trace_tip: np.ndarray  # (B, T, 2) tip position, world X and Y, m
    diverged: np.ndarray  # (B,) bool: the slot diverged in this step (False for an inactive one)


@njit(cache=True)
def torque_map(kind, force, q, consts, out):
    """Actuator commands for a tip force (N) at measured joints ``q``; return whether one saturated."""
    if kind == MODEL_1D:
        lim = consts[0]
        f = force[0]
        if abs(f) > lim:
            out[0] = lim if f > 0 else -lim
            return True
        out[0] = f
        return False
    l1, l2, lim1, lim2 = consts[0], consts[1], consts[2], consts[3]
    j00, j01, j10, j11 = point_jacobian(l1, l2, q[0], q[1])
    fx, fy = force[0], force[1]
    t1, t2 = j00 * fx + j10 * fy, j01 * fx + j11 * fy  # tau = J^T f
    saturated = abs(t1) > lim1 or abs(t2) > lim2
    if saturated:
        t1, t2 = max(-lim1, min(lim1, t1)), max(-lim2, min(lim2, t2))
    out[0], out[1] = t1, t2
    return saturated


@njit(cache=True)
def sensor_effects(n, s, sc, control_dt, effects):
    """The F/T effects of a tick's schedule row ``s`` (``sc``: the scheduled channels) into
    ``effects`` (``fsmm_gym.sim.sensors.measure``): bias per axis, delay in ticks, low-pass gain."""
    for i in range(n):
        effects[i] = s[COL_FORCE_BIAS + i] if sc[CH_FORCE_BIAS] else 0.0
    effects[n] = np.rint(s[COL_FORCE_DELAY] / control_dt) if sc[CH_FORCE_DELAY] else 0.0
    corner = s[COL_FORCE_LOWPASS] if sc[CH_FORCE_LOWPASS] else 0.0
    effects[n + 1] = 1.0 - np.exp(-2.0 * np.pi * corner * control_dt) if corner > 0.0 else 0.0


@njit(cache=True)
def _start_step(actions, scale, push, out):
    """Clip the agent's action, count what was clipped, its mean square, and the held value (action x scale)."""
    n = actions.shape[0]
    clipped, effort = 0.0, 0.0
    for i in range(n):
        a = actions[i]
        if abs(a) > 1.0:
            clipped += 1.0
        a = max(-1.0, min(1.0, a))
        effort += a * a
        push[i] = a * scale
    out[O_CLIPPED], out[O_EFFORT] = clipped, effort / n


@njit(cache=True)
def write_info(c, t, x, y, b):
    """Slot ``b``'s info row (``I_*`` columns) after the step, from its tables and outputs (an
    inactive slot: its readouts with zero step terms)."""
    n, o, row = c.n, y.out[b], y.info[b]
    ticks = max(o[O_TICKS], 1.0)
    force = t.states[b, S_FORCE]
    row[I_TIME] = t.ticks[b] * c.control_dt
    row[I_TARGET] = x.schedule[b, x.offsets[b] + int(ticks) - 1, COL_TARGET]
    row[I_CONTACT], row[I_MEASURED], row[I_PENETRATION] = force, t.measured_force[b], t.states[b, S_PENETRATION]
    row[I_IN_CONTACT] = 1.0 if force > 0.0 else 0.0
    row[I_DIVERGED] = 1.0 if o[O_DIVERGED] != 0.0 else 0.0
    row[I_CLIPPED], row[I_SATURATION] = o[O_CLIPPED], o[O_SATURATED] / ticks
    for i in range(N_STEP_TERMS):
        row[I_TERMS + i] = o[O_REWARD + 1 + i]
    qacc = f64_view(t.pointers[b, P_QACC], n)
    for i in range(n):
        row[I_BASE_ACCELERATION + i], row[I_BASE_ACCELERATION + n + i] = qacc[i], t.commands[b, i]
    if c.impedance_at >= 0:
        row[I_BASE_ACCELERATION + 2 * n], row[I_BASE_ACCELERATION + 2 * n + 1] = t.law_state[b, S_BD], t.law_state[b, S_KD]
    elif c.supervisor_consts.shape[0] > 0:
        row[I_BASE_ACCELERATION + 2 * n] = t.supervisor[b, G_GATE]


class SlotScratch(NamedTuple):
    """Each slot's working vectors during its step (row ``b``: slot ``b``; ``slot_scratch``)."""

    cmd: np.ndarray  # (B, d) the tick's command, N
    torques: np.ndarray  # (B, d) the actuator commands
    residual: np.ndarray  # (B, d) the tick's residual force, N
    velocity: np.ndarray  # (B, d) the tip's velocity, m/s (the energy tank)
    ft: np.ndarray  # (B, d) the true F/T force
    effects: np.ndarray  # (B, d + 2) the F/T effects of the tick's schedule (sensor_effects)
    law_work: np.ndarray  # (B, N_LAW_WORK) the law's scratch


def slot_scratch(num_slots: int, n: int) -> SlotScratch:
    """A ``SlotScratch`` for ``num_slots`` slots of task dimension ``n`` (zeros)."""
    return SlotScratch(*(np.zeros((num_slots, width)) for width in (n, n, n, n, n, n + 2, N_LAW_WORK)))


@njit(cache=True, inline="always")
def advance_slot(mj_step, c, t, x, y, w, b):
    """Slot ``b``'s share of ``advance_batch`` (its whole step; it reads and writes row ``b`` of the
    tables, inputs, outputs and working vectors ``w`` (``SlotScratch``) only, so slots can run in any
    order or at once)."""
    n, n_ticks, alpha, lp = c.n, y.trace_force.shape[1], c.residual_alpha, c.law_params
    x.offsets[b] = t.ticks[b] - x.schedule_start[b]  # the core refreshed the rows of every active slot
    if not x.active[b]:
        x.offsets[b] = min(max(x.offsets[b], 0), x.schedule.shape[1] - n_ticks)  # (rows of a finished episode)
        y.diverged[b] = False
        write_info(c, t, x, y, b)
        return
    cmd, tq, rr, vel = w.cmd[b], w.torques[b], w.residual[b], w.velocity[b]
    ft, effects, work = w.ft[b], w.effects[b], w.law_work[b]
    pre_lag = lp[L_PRE_LAG] != 0.0
    sc = c.scheduled
    wall_moves = sc[CH_WALL_STIFFNESS] or sc[CH_WALL_DAMPING] or sc[CH_WALL_POSITION]
    external = sc[CH_BASE_FORCE] or sc[CH_TIP_FORCE]
    sensed = sc[CH_FORCE_BIAS] or sc[CH_FORCE_DELAY] or sc[CH_FORCE_LOWPASS]
    supervised = c.supervisor_consts.shape[0] > 0
    o, ptr, m, push, tm, ls, tail = y.out[b], t.pointers[b], t.meas[b], x.push[b], t.task_model[b], t.law_state[b], t.tail[b]
    wall, sched, st, noise, resid = t.walls[b], x.schedule[b], t.states[b], x.noise[b], t.residual[b]
    _start_step(x.actions[b], c.scale, push, o)
    diverged = False
    for k in range(n_ticks):
        s = sched[x.offsets[b] + k]
        if wall_moves:
            schedule_wall(wall, s[COL_WALL_STIFFNESS] if sc[CH_WALL_STIFFNESS] else wall[W_STIFFNESS],
                          s[COL_WALL_DAMPING] if sc[CH_WALL_DAMPING] else wall[W_DAMPING],
                          s[COL_WALL_POSITION] if sc[CH_WALL_POSITION] else wall[W_X] - wall[W_X_NOMINAL],
                          c.control_dt)
        if external:
            for i in range(2):
                wall[W_BASE_FX + i] = s[COL_BASE_FORCE + i] if sc[CH_BASE_FORCE] else 0.0
                wall[W_TIP_FX + i] = s[COL_TIP_FORCE + i] if sc[CH_TIP_FORCE] else 0.0
        if c.impedance_at < 0:  # this tick's residual force (low-passed)
            for i in range(n):
                rr[i] = push[i] if alpha == 0.0 else resid[i] + alpha * (push[i] - resid[i])
            if supervised:
                for i in range(n):
                    rr[i] *= t.supervisor[b, G_GATE]
        if c.has_law:
            law_command(lp, ls, tm, n, m, cmd, rr, work)
        if c.impedance_at >= 0:  # the action moves the law's impedance; no force is added
            impedance_tick(c.impedance_consts, push, ls)
            for i in range(n):
                cmd[i] = cmd[i] + s[COL_COMMAND + i]
        else:
            if alpha > 0.0:
                for i in range(n):
                    resid[i] = rr[i]
            if c.tank_at >= 0:  # the energy tank pays for the residual's work (fsmm_gym.control.passivity)
                tip_velocity(tm, n, m, vel)
                tail[c.tank_at] = tank_step(c.tank_consts[0], c.tank_consts[1], tail[c.tank_at], rr, vel, n)
            if not c.has_law:
                for i in range(n):
                    cmd[i] = rr[i]
            elif pre_lag:  # the residual entered in front of Q^-1 (law_command)
                for i in range(n):
                    cmd[i] = cmd[i] + s[COL_COMMAND + i]
            else:
                for i in range(n):
                    cmd[i] = (cmd[i] + s[COL_COMMAND + i]) + rr[i]
        for i in range(n):
            t.commands[b, i] = cmd[i]
        sat = torque_map(c.kind, cmd, m, c.torque_consts, tq)
        diverged = advance(mj_step, c.kind, ptr, wall, st, tq, c.substeps)
        t.ticks[b] += 1
        o[O_TICKS] += 1.0
        o[O_SATURATED] += sat
        if diverged:
            break
        qacc, qpos = f64_view(ptr[P_QACC], 2 * n), f64_view(ptr[P_QPOS], 2 * n)
        force = st[S_FORCE]
        y.trace_force[b, k] = force
        y.trace_sat[b, k] = sat
        y.trace_tangential[b, k] = st[S_TANGENTIAL]
        y.trace_tip[b, k, 0], y.trace_tip[b, k, 1] = st[S_TIP_X], st[S_TIP_Y]
        for i in range(n):
            y.trace_accel[b, k, i] = qacc[i]
        tick_costs(c.task_consts, force, s[COL_TARGET], qacc, n, t.ticks[b], o)
        ft[0] = -force
        if n == 2:
            ft[1] = st[S_TANGENTIAL]
        if sensed:
            sensor_effects(n, s, sc, c.control_dt, effects)
        measure(n, c.sensor_consts, t.stds[b], qpos[n:], ft, qacc, s[COL_TARGET], noise[k], effects, m)
        if sc[CH_SETPOINT]:
            m[c.setpoint_at] = s[COL_SETPOINT]
        if supervised:
            supervisor_tick(c.supervisor_consts, t.supervisor[b], m[2 * n], t.ticks[b])
        if c.integral_dt > 0.0:
            j = tail.shape[0] - 1
            e = tail[j] + (m[4 * n] + m[2 * n]) / FORCE_SCALE_N * c.integral_dt  # F* - (-F/T_x)
            tail[j] = max(-INTEGRAL_LIMIT_S, min(INTEGRAL_LIMIT_S, e))
    o[O_DIVERGED] = 1.0 if diverged else 0.0
    y.diverged[b] = diverged
    step_reward(c.task_consts, o, o[O_TICKS], o[O_EFFORT], diverged, o[O_REWARD:N_OUT])
    if not diverged:
        if c.impedance_at >= 0:
            impedance_observation(c.impedance_consts, ls, tail[c.impedance_at:])
        encode_row(c.obs_consts, n, m, tail, t.obs[b, :c.obs_width])
        t.measured_force[b] = -m[2 * n]
    write_info(c, t, x, y, b)


@njit(cache=True)
def advance_batch(mj_step, c, t, x, y, w):
    """Advance every active slot of the tables ``t`` (``SlotTables``) to the end of the step or
    to a divergence, with the constants ``c`` (``StepConstants``), the step's inputs ``x``
    (``StepInputs``), its outputs ``y`` (``StepOutputs``) and working vectors ``w`` (``SlotScratch``);
    ``mj_step`` is MuJoCo's C function. The groups' arrays are used through borrowed views
    (``fsmm_gym.batch.borrowed``): the caller owns them.

    Per slot ``b``: ``x.actions[b]`` is the agent's normalized action (scaled by ``c.scale`` N and
    held over the step; with ``c.residual_alpha > 0`` the applied force ``t.residual[b]`` follows it
    through a first-order low-pass, ``r += alpha (push - r)`` at every tick). With
    ``c.impedance_at >= 0`` (the variable-impedance action mode, ``fsmm_gym.control.impedance``) the action
    instead moves the law's ``(b_d, k_d)`` after each tick's command (``impedance_tick`` with
    ``c.impedance_consts``), no force is added, and the applied impedance is observed at
    ``tail[b, impedance_at:impedance_at + 2]``. With ``L_PRE_LAG`` set in the law's parameters the
    residual enters in front of the law's ``Q⁻¹`` instead of after the law; with ``c.tank_at >= 0``
    an energy tank of ``c.tank_consts = (capacity J, control dt s)`` (``fsmm_gym.control.passivity``)
    scales it, its level kept and observed at ``tail[b, tank_at]``. With ``c.supervisor_consts`` not
    empty a residual supervisor (``fsmm_gym.control.supervisor``) reads each tick's F/T normal force and
    its gate ``t.supervisor[b]`` scales the residual from the next tick on. ``y.out[b]`` must be zero at the
    start of the step; the observation (``t.obs[b]``) and ``t.measured_force[b]`` (F/T along the
    wall normal, N) are updated unless the slot diverged (its last finite observation stays).
    ``t.tail[b]`` holds the observation's extra entries (the privileged block, the applied
    impedance or the tank level, then the integrated force error when ``c.integral_dt > 0``:
    ``∫ (F* - F_measured) / FORCE_SCALE_N dt`` over the episode, s, clipped to ±INTEGRAL_LIMIT_S).
    Every slot's info row ``y.info[b]`` is written (``write_info``).
    """
    c, t, x, y, w = borrowed_fields(c), borrowed_fields(t), borrowed_fields(x), borrowed_fields(y), borrowed_fields(w)
    for b in range(t.pointers.shape[0]):
        advance_slot(mj_step, c, t, x, y, w, b)


@njit(cache=True)
def advance_batch_threaded(mj_step, c, t, x, y, w):
    """``advance_batch`` with the slots shared among numba's threads (as many as the calling thread's
    ``numba.set_num_threads`` says): the same numbers, bit for bit, since a slot's step runs whole on
    one thread. (Calling ``set_num_threads`` in here would keep numba from caching the function.)"""
    _slots_in_parallel(mj_step, borrowed_fields(c), borrowed_fields(t), borrowed_fields(x), borrowed_fields(y),
                       borrowed_fields(w))


@njit(cache=True, parallel=True)
def _slots_in_parallel(mj_step, c, t, x, y, w):
    """The threaded loop over slots, on borrowed views (numba's parallel loop cannot rebind its arguments)."""
    for b in prange(t.pointers.shape[0]):
        _slot_step(mj_step, c, t, x, y, w, b)


@njit(cache=True)
def _slot_step(mj_step, c, t, x, y, w, b):
    """``advance_slot``, called, not inlined, from the threaded loop: inlined into numba's parallel
    loop, the slot's tick counts were not written back."""
    advance_slot(mj_step, c, t, x, y, w, b)
