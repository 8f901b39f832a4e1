"""The task of ``FSMMContact-v0``: press on the wall and follow a force step.

The target steps from ``preload_force`` to ``target_force`` at ``force_step_time_s``; the wall is
static and flat, nothing disturbs the rig, and the reward, cost and end are the defaults of
``fsmm_gym.tasks.base.Task`` (the compiled contact terms of ``fsmm_gym.tasks.contact_terms``,
re-exported here, and the end at a divergence).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fsmm_gym.tasks.base import Task, TickTimes
from fsmm_gym.tasks.contact_terms import (  # noqa: F401  (re-exported: the terms' old home)
    COST_ACCEL_LIMIT_M_S2, COST_FORCE_LIMIT_N, COST_TERMS, N_ACCUMULATORS, REWARD_TERMS, VIBRATION_REFERENCE_M_S2,
    RewardWeights, step_reward, tick_costs, tick_violations, violating_ticks)


class ContactTask(Task):
    """Press on the wall; the target steps from ``preload_force`` to ``target_force`` at
    ``force_step_time_s`` (the shared options of ``Task``)."""

    schedule_parameters = ("preload_force", "target_force")

    def schedules(self, times: TickTimes, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {"normal_force_target": self.target_forces(p, times.end_s)}

    def target_forces(self, p: Mapping[str, np.ndarray], times_s: np.ndarray) -> np.ndarray:
        """Target normal force (N) at ``times_s`` (B, T)."""
        return np.where(times_s < self.force_step_time_s, p["preload_force"], p["target_force"])
