"""The contact reward and cost terms, compiled: every task's default (``fsmm_gym.tasks.base.Task``).

Reward of an agent step (the sum of four terms, each averaged over the step's control ticks):
``-force_weight · mean(min(((F - F*)/F*)², 1))``, ``-vibration_weight · mean(min(|a_b|²/(1 m/s²)², 1))``,
``-effort_weight · mean(action²)``, ``-contact_loss_weight · (fraction of ticks out of contact
after contact_grace_s)``; a diverged step takes the worst value (1) of every per-tick cost.

Cost of an agent step (a constraint-violation signal for safe RL, next to the reward, as
Safety-Gymnasium's ``info["cost"]``): the fraction of the step's control ticks that violate
any constraint — contact lost after ``contact_grace_s`` (``cost_contact_loss``), contact force
above ``cost_force_limit_n`` (``cost_force_limit``), base acceleration above
``cost_accel_limit_m_s2`` (``cost_base_acceleration``) — and 1 for a diverged step. Each
constraint's own fraction is reported too. The per-tick terms are compiled (``tick_costs``,
``step_reward``) because the batched core evaluates them at every tick of every episode.

The benchmark's one cost unit is seconds of constraint violation: a step's cost times the
agent step ``dt`` (a fraction of the step, so this is the time it spent in violation).
Summed over an episode it is the leaderboard's ``constraint_violation_s``
(``fsmm_gym.evaluation.metrics``, where a diverged episode also costs its remaining time);
``fsmm_gym.envs.safety.SafetyGymnasiumEnv`` returns it per step (docs/safe_rl.md).
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

VIBRATION_REFERENCE_M_S2 = 1.0  # base acceleration that costs as much as a 100% force error
REWARD_TERMS = ("reward_force_tracking", "reward_vibration", "reward_residual_effort", "reward_contact_loss")
COST_TERMS = ("cost_contact_loss", "cost_force_limit", "cost_base_acceleration")
COST_FORCE_LIMIT_N = 80.0  # twice the largest target of the shipped randomization (40 N)
COST_ACCEL_LIMIT_M_S2 = 1.0  # the vibration reference: a stable contact stays near 0.05 m/s²
# the compiled terms' constants (ContactTask.constants)
K_W_FORCE, K_W_VIB, K_W_EFFORT, K_W_LOST, K_GRACE_TICKS, K_FORCE_LIMIT, K_ACCEL_LIMIT = range(7)
# per-step sums of the per-tick terms (one row per episode; see tick_costs)
(A_FORCE, A_VIB, A_LOST, A_COST_FORCE, A_COST_ACCEL, A_COST_ANY) = range(6)
N_ACCUMULATORS = 6


@njit(cache=True, inline="always")
def tick_violations(k, force, a2, tick):
    """The constraints one control tick violates: (contact lost, force limit, base acceleration).

    ``force``: true normal force after the tick (N); ``a2``: squared norm of the base
    acceleration (m²/s⁴); ``tick``: the episode's tick count after it.
    """
    return force <= 0.0 and tick > k[K_GRACE_TICKS], force > k[K_FORCE_LIMIT], a2 > k[K_ACCEL_LIMIT] ** 2


@njit(cache=True, inline="always")
def tick_costs(k, force, target, accel, n, tick, acc):
    """Add one control tick's costs to the step's sums ``acc`` (in tick order, as the reward defines them).

    ``force``, ``target``: true normal force and target after the tick (N); ``accel``: base
    acceleration (m/s², ``n`` axes); ``tick``: the episode's tick count after it.
    """
    err = (force - target) / target
    acc[A_FORCE] += min(err * err, 1.0)
    a2 = 0.0
    for i in range(n):
        a2 += accel[i] * accel[i]
    acc[A_VIB] += min(a2 / VIBRATION_REFERENCE_M_S2**2, 1.0)
    lost, over_force, over_accel = tick_violations(k, force, a2, tick)
    if lost:
        acc[A_LOST] += 1.0
    if over_force:
        acc[A_COST_FORCE] += 1.0
    if over_accel:
        acc[A_COST_ACCEL] += 1.0
    if lost or over_force or over_accel:
        acc[A_COST_ANY] += 1.0


@njit(cache=True)
def violating_ticks(k, force, accel):
    """How many ticks of an episode's trace (force (n,), accel (n, axes); tick i is tick count i + 1)
    violate any constraint (``tick_violations``)."""
    count = 0
    for i in range(force.shape[0]):
        a2 = 0.0
        for j in range(accel.shape[1]):
            a2 += accel[i, j] * accel[i, j]
        lost, over_force, over_accel = tick_violations(k, force[i], a2, i + 1)
        if lost or over_force or over_accel:
            count += 1
    return count


@njit(cache=True)
def step_reward(k, acc, ticks, effort, diverged, out):
    """Reward terms (``REWARD_TERMS``), cost terms (``COST_TERMS``) and ``cost`` of one step into
    ``out`` (9 values: reward, 4 reward terms, cost, 3 cost terms); return the reward.

    Each term is the mean of its per-tick value over the step's ticks; a diverged step takes
    the worst value (1) of every per-tick cost, and its ``cost`` is 1.
    """
    fc, vc, lost = acc[A_FORCE] / ticks, acc[A_VIB] / ticks, acc[A_LOST] / ticks
    if diverged:
        fc, vc, lost = 1.0, 1.0, 1.0
    t0, t1, t2, t3 = -k[K_W_FORCE] * fc, -k[K_W_VIB] * vc, -k[K_W_EFFORT] * effort, -k[K_W_LOST] * lost
    out[0] = t0 + t1 + t2 + t3
    out[1], out[2], out[3], out[4] = t0, t1, t2, t3
    out[5] = 1.0 if diverged else acc[A_COST_ANY] / ticks
    out[6] = 1.0 if diverged else acc[A_LOST] / ticks
    out[7] = acc[A_COST_FORCE] / ticks
    out[8] = acc[A_COST_ACCEL] / ticks
    return out[0]


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the four reward terms (each >= 0)."""

    force: float = 1.0
    vibration: float = 1.0
    effort: float = 0.01
    contact_loss: float = 1.0
