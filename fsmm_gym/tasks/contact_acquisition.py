"""The task of ``FSMMContactAcquisition-v0``: approach the wall from free space, touch, regulate (issue 18, task 2).

Each episode starts with the tip ``approach_gap_m`` (0.5–5 cm, drawn per episode and not observed)
before the nominal wall, at rest; the target is ``target_force`` (15–40 N) from the start. The
impact excites the base mode (rebound, chatter); the best approach speed depends on the wall and
the base, which no controller is told. ``info`` adds ``step_contact_start_s``, the end time of the
step's first control tick in contact (-1 if none: the first step whose value is not -1 is the touch). Reward, cost and end are the defaults (``fsmm_gym.tasks.base.Task``;
losing contact costs after ``contact_grace_s``, so an env of this task is usually made with a
longer grace); episodes last ``EPISODE_S``.

The target is on from reset, so the task's ``force_step_time_s`` is 0 (the option is ignored): the
metrics (``fsmm_gym.evaluation.metrics``) score the approach, the impact and the regulation alike —
the force error from ``FORCE_ERROR_DELAY_S`` (0.5 s) on, so that a slow approach costs; every
contact loss after the first touch (a bounce), the overshoot of the impact.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fsmm_gym.tasks.base import MAX_INITIAL_GAP_M, StepTrace, Task, TaskOptions, TickTimes
from fsmm_gym.tasks.models import ContactModel
from fsmm_gym.tasks.parameters import ParameterInfo

EPISODE_S = 4.0
GAP_LOW_M, GAP_HIGH_M = 0.005, MAX_INITIAL_GAP_M


class ContactAcquisitionTask(Task):
    """Start ``approach_gap_m`` from the wall and regulate ``target_force`` (module docstring)."""

    schedule_parameters = ("target_force",)
    parameter_ranges = {"approach_gap_m": (
        ParameterInfo("approach_gap_m", "m", "gap between the tip and the nominal wall at reset", low=0.0,
                      low_inclusive=True, high=MAX_INITIAL_GAP_M), 0.02, "uniform", GAP_LOW_M, GAP_HIGH_M)}
    info_keys = ("step_contact_start_s",)

    def __init__(self, model: ContactModel, options: TaskOptions = TaskOptions()) -> None:
        super().__init__(model, options)
        self.force_step_time_s = 0.0  # the target is on from reset (module docstring)

    def initial_arm_positions(self, p: Mapping[str, float]) -> tuple[float, ...]:
        return self.model.initial_arm_positions(p["approach_gap_m"])

    def schedules(self, times: TickTimes, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {"normal_force_target": np.broadcast_to(p["target_force"], times.end_s.shape)}

    def info(self, step: StepTrace) -> dict[str, np.ndarray]:
        """``step_contact_start_s``: the end time of the step's first tick in contact, else -1."""
        touched = step.contact_force > 0.0
        valid = np.arange(touched.shape[1])[None, :] < step.valid_ticks[:, None]
        touched &= valid
        first = np.argmax(touched, axis=1)
        rows = np.arange(touched.shape[0])
        return {"step_contact_start_s": np.where(touched.any(axis=1), step.times.end_s[rows, first], -1.0)}
