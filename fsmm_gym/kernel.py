"""The compiled inner loop of the batched core: B episodes advanced by one agent step.

``advance_batch`` runs, for every active slot of a batch and every control tick of the step,
the pieces that the layers below define once: the inner law (``fsmm_gym.law.law_command``),
the torque map (``torque_map``, here), the physics with its wall (``fsmm_gym.physics.advance``),
the sensors (``fsmm_gym.sensors.measure``) and the task's per-tick terms
(``fsmm_gym.task.tick_costs``); at the end of a slot's step it evaluates the task's reward and
cost (``fsmm_gym.task.step_reward``) and encodes the observation
(``fsmm_gym.observation.encode_row``). It records the true signals of every tick (the trace).
Slots are independent: a slot's numbers never depend on the others, so results do not depend
on the batch size or on which episodes share a batch.

A slot stops early (and the call returns) when its law needs the task-space model evaluated
at the measured joints (``need_refresh``); the caller evaluates it and calls again, and the
slot resumes at the tick where it stopped (``progress``); its sums are kept in ``out``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fsmm_gym.impedance import impedance_observation, impedance_tick
from fsmm_gym.law import L_PRE_LAG, law_command, tip_velocity
from fsmm_gym.native import P_QACC, P_QPOS, f64_view
from fsmm_gym.observation import FORCE_SCALE_N, INTEGRAL_LIMIT_S, encode_row
from fsmm_gym.passivity import tank_step
from fsmm_gym.physics import MODEL_1D, S_FORCE, advance
from fsmm_gym.sensors import measure
from fsmm_gym.task import N_ACCUMULATORS, step_reward, tick_costs

# columns of a slot's step-output row: the task's per-tick sums first (fsmm_gym.task.A_*), then
O_TICKS, O_SATURATED, O_CLIPPED, O_EFFORT, O_STARTED, O_DIVERGED = range(N_ACCUMULATORS, N_ACCUMULATORS + 6)
O_REWARD = N_ACCUMULATORS + 6  # then 4 reward terms, cost, 3 cost terms (fsmm_gym.task.step_reward)
N_OUT = O_REWARD + 9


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
    q1, q12 = q[0], q[0] + q[1]
    s12, c12 = l2 * math.sin(q12), l2 * math.cos(q12)
    fx, fy = force[0], force[1]
    t2 = c12 * fy - s12 * fx  # tau = J^T f
    t1 = t2 + l1 * (math.cos(q1) * fy - math.sin(q1) * fx)
    saturated = abs(t1) > lim1 or abs(t2) > lim2
    if saturated:
        t1, t2 = max(-lim1, min(lim1, t1)), max(-lim2, min(lim2, t2))
    out[0], out[1] = t1, t2
    return saturated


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
    out[O_CLIPPED], out[O_EFFORT], out[O_STARTED] = clipped, effort / n, 1.0


@njit(cache=True)
def advance_batch(mj_step, kind, n, substeps, pointers, walls, states, meas, sensor_consts, stds, has_law,
                  law_params, law_state, task_model, torque_consts, task_consts, obs_consts, actions, scale,
                  disturbance, noise, targets, active, progress, ticks, need_refresh, push, residual_alpha, residual,
                  commands, tail, integral_dt, impedance_consts, impedance_at, tank_consts, tank_at, obs,
                  measured_force, out, trace_force, trace_accel, trace_sat):
    """Advance every active slot to the end of the step (or to a divergence or a refresh request).

    Per slot ``b``: ``actions[b]`` is the agent's normalized action (scaled by ``scale`` N and
    held over the step; with ``residual_alpha > 0`` the applied force ``residual[b]`` follows it
    through a first-order low-pass, ``r += alpha (push - r)`` at every tick). With
    ``impedance_at >= 0`` (the variable-impedance action mode, ``fsmm_gym.impedance``) the action
    instead moves the law's ``(b_d, k_d)`` after each tick's command (``impedance_tick`` with
    ``impedance_consts``), no force is added, and the applied impedance is observed at
    ``tail[b, impedance_at:impedance_at + 2]``. With ``L_PRE_LAG`` set in the law's parameters the
    residual enters in front of the law's ``Q⁻¹`` instead of after the law; with ``tank_at >= 0``
    an energy tank of ``tank_consts = (capacity J, control dt s)`` (``fsmm_gym.passivity``)
    scales it, its level kept and observed at ``tail[b, tank_at]``. ``noise[b, k]``, ``targets[b, k]`` and ``disturbance[b, k]`` belong to
    tick ``k`` of the step. ``out[b]`` must be zero at the start of the step; the observation
    (``obs[b]``) and ``measured_force[b]`` (F/T along the wall normal, N) are updated unless the
    slot diverged (its last finite observation stays). ``tail[b]`` holds the observation's extra
    entries (the privileged block, the applied impedance or the tank level, then the integrated
    force error when ``integral_dt > 0``:
    ``∫ (F* - F_measured) / FORCE_SCALE_N dt`` over the episode, s, clipped to ±INTEGRAL_LIMIT_S).
    Returns how many slots need a refresh.
    """
    n_ticks = targets.shape[1]
    cmd, tq, rr, vel = np.empty(n), np.empty(n), np.zeros(n), np.empty(n)
    pre_lag = law_params[L_PRE_LAG] != 0.0
    refreshes = 0
    for b in range(pointers.shape[0]):
        if not active[b]:
            continue
        o, ptr, m = out[b], pointers[b], meas[b]
        if o[O_STARTED] == 0.0:
            _start_step(actions[b], scale, push[b], o)
        k = progress[b]
        diverged = False
        while k < n_ticks:
            if impedance_at < 0:  # this tick's residual force (low-passed), committed once the tick runs
                for i in range(n):
                    rr[i] = push[b, i] if residual_alpha == 0.0 else (
                        residual[b, i] + residual_alpha * (push[b, i] - residual[b, i]))
            if has_law and not law_command(law_params, law_state[b], task_model[b], n, m, cmd, rr):
                need_refresh[b] = 1
                break
            if impedance_at >= 0:  # the action moves the law's impedance; no force is added
                impedance_tick(impedance_consts, push[b], law_state[b])
                for i in range(n):
                    cmd[i] = cmd[i] + disturbance[b, k, i]
            else:
                if residual_alpha > 0.0:
                    for i in range(n):
                        residual[b, i] = rr[i]
                if tank_at >= 0:  # the energy tank pays for the residual's work (fsmm_gym.passivity)
                    tip_velocity(task_model[b], n, m, vel)
                    tail[b, tank_at] = tank_step(tank_consts[0], tank_consts[1], tail[b, tank_at], rr, vel, n)
                if not has_law:
                    for i in range(n):
                        cmd[i] = rr[i]
                elif pre_lag:  # the residual entered in front of Q^-1 (law_command)
                    for i in range(n):
                        cmd[i] = cmd[i] + disturbance[b, k, i]
                else:
                    for i in range(n):
                        cmd[i] = (cmd[i] + disturbance[b, k, i]) + rr[i]
            for i in range(n):
                commands[b, i] = cmd[i]
            sat = torque_map(kind, cmd, m, torque_consts, tq)
            diverged = advance(mj_step, kind, ptr, walls[b], states[b], tq, substeps)
            ticks[b] += 1
            o[O_TICKS] += 1.0
            o[O_SATURATED] += sat
            if diverged:
                break
            qacc, qpos = f64_view(ptr[P_QACC], 2 * n), f64_view(ptr[P_QPOS], 2 * n)
            force = states[b, S_FORCE]
            trace_force[b, k] = force
            trace_sat[b, k] = sat
            for i in range(n):
                trace_accel[b, k, i] = qacc[i]
            tick_costs(task_consts, force, targets[b, k], qacc, n, ticks[b], o)
            measure(n, sensor_consts, stds[b], qpos[n:], force, qacc, targets[b, k], noise[b, k], m)
            if integral_dt > 0.0:
                j = tail.shape[1] - 1
                e = tail[b, j] + (m[4 * n] + m[2 * n]) / FORCE_SCALE_N * integral_dt  # F* - (-F/T_x)
                tail[b, j] = max(-INTEGRAL_LIMIT_S, min(INTEGRAL_LIMIT_S, e))
            k += 1
        progress[b] = k
        if need_refresh[b]:
            refreshes += 1
            continue
        o[O_DIVERGED] = 1.0 if diverged else 0.0
        step_reward(task_consts, o, o[O_TICKS], o[O_EFFORT], diverged, o[O_REWARD:O_REWARD + 9])
        if not diverged:
            if impedance_at >= 0:
                impedance_observation(impedance_consts, law_state[b], tail[b, impedance_at:])
            encode_row(obs_consts, n, m, tail[b], obs[b])
            measured_force[b] = -m[2 * n]
    return refreshes
