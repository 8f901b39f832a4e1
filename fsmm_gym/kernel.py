"""The compiled inner loop of the batched core: B episodes advanced by one agent step.

``advance_batch`` runs, for every active slot of a batch and every control tick of the step,
the pieces that the layers below define once: the inner law (``fsmm_gym.law.law_command``),
the torque map (``torque_map``, here), the physics with its wall (``fsmm_gym.physics.advance``)
and the sensors (``fsmm_gym.sensors.measure``), and records the true signals of each tick for
the task (``fsmm_gym.task``) to score. Slots are independent: a slot's numbers never depend on
the others, so results do not depend on the batch size or on which episodes share a batch.

A slot stops early (and the call returns) when its law needs the task-space model evaluated
at the measured joints (``need_refresh``); the caller evaluates it and calls again, and each
slot resumes at the tick where it stopped (``progress``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from fsmm_gym.law import law_command
from fsmm_gym.native import P_QACC, P_QPOS, f64_view
from fsmm_gym.physics import MODEL_1D, S_FORCE, advance
from fsmm_gym.sensors import measure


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
def advance_batch(mj_step, kind, n, substeps, pointers, walls, states, meas, sensor_consts, stds, has_law,
                  law_params, law_state, task_model, torque_consts, push, disturbance, noise, targets, active,
                  progress, ticks, ticks_run, saturated, need_refresh, commands, trace_force, trace_accel,
                  trace_sat):
    """Advance every active slot to the end of the step (or to a divergence or a refresh request).

    Per slot ``b``: ``push[b]`` is the agent's force (N), held over the step; ``noise[b, k]``,
    ``targets[b, k]`` and ``disturbance[b, k]`` belong to tick ``k`` of the step. Writes the
    measurement row, the tick counters, ``commands[b]`` (the last commanded tip force) and the
    trace of each completed tick (contact force, base acceleration, actuator saturated).
    """
    n_ticks = targets.shape[1]
    cmd, tq = np.empty(n), np.empty(n)
    for b in range(pointers.shape[0]):
        if not active[b]:
            continue
        k = progress[b]
        ptr, m = pointers[b], meas[b]
        while k < n_ticks:
            if has_law:
                if not law_command(law_params, law_state[b], task_model[b], n, m, cmd):
                    need_refresh[b] = 1
                    break
                for i in range(n):
                    cmd[i] = (cmd[i] + disturbance[b, k, i]) + push[b, i]
            else:
                for i in range(n):
                    cmd[i] = push[b, i]
            for i in range(n):
                commands[b, i] = cmd[i]
            sat = torque_map(kind, cmd, m, torque_consts, tq)
            diverged = advance(mj_step, kind, ptr, walls[b], states[b], tq, substeps)
            ticks[b] += 1
            ticks_run[b] += 1
            saturated[b] += sat
            if diverged:
                break
            qacc, qpos = f64_view(ptr[P_QACC], 2 * n), f64_view(ptr[P_QPOS], 2 * n)
            force = states[b, S_FORCE]
            trace_force[b, k] = force
            trace_sat[b, k] = sat
            for i in range(n):
                trace_accel[b, k, i] = qacc[i]
            measure(n, sensor_consts, stds[b], qpos[n:], force, qacc, targets[b, k], noise[b, k], m)
            k += 1
        progress[b] = k
