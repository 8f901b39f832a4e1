"""The task of ``FSMMBaseShaker-v0``: hold the contact force while a shaker drives the base (issue 18, task 3).

The target steps from ``preload_force`` to ``hold_force_n`` (20–30 N) at ``force_step_time_s``; from
``SHAKER_START_S`` an external force along the wall normal (X) drives the platform, of amplitude
``shaker_amplitude_n`` (5–20 N), as one of (``shaker_kind``, the floor of a uniform draw in [0, 2)):

* 0, a **switching sine**: at ``shaker_ratio_1`` × the base mode's frequency
  (``base_natural_frequency_hz``), switching to ``shaker_ratio_2`` × at ``shaker_switch_s`` (3–4.5 s),
  both ratios in 0.5–1.5 (the phase continuous across the switch);
* 1, a **chirp** from 0.5 to 1.5 × the base mode over the shaken time.

No fixed linear law can reject an unknown narrowband disturbance over that whole band (Bode's
sensitivity integral), so the task leaves room for adaptation. Episodes last ``EPISODE_S``. The
controllers observe nothing of the shaker but what the accelerometer and the F/T sensor measure.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fsmm_gym.tasks.base import Task, TickTimes
from fsmm_gym.tasks.parameters import ParameterInfo

EPISODE_S = 6.0
SHAKER_START_S = 1.5  # after the force step has settled
RATIO_LOW, RATIO_HIGH = 0.5, 1.5
SHAKER_KINDS = ("switching_sine", "chirp")


def _info(name: str, unit: str, meaning: str, high: float) -> ParameterInfo:
    return ParameterInfo(name, unit, meaning, low=0.0, low_inclusive=True, high=high)


class BaseShakerTask(Task):
    """Hold ``hold_force_n`` while a sine or chirp near the base mode shakes the platform (module docstring)."""

    channels = ("normal_force_target", "base_force")
    schedule_parameters = ("preload_force", "hold_force_n", "base_natural_frequency_hz", "shaker_kind",
                           "shaker_amplitude_n", "shaker_ratio_1", "shaker_ratio_2", "shaker_switch_s")
    parameter_ranges = {
        "hold_force_n": (_info("hold_force_n", "N", "target normal force after the step", 500.0), 25.0, "uniform",
                         20.0, 30.0),
        "shaker_kind": (_info("shaker_kind", "", "floor of it indexes SHAKER_KINDS", 1.999999), 0.0, "uniform",
                        0.0, 1.999999),
        "shaker_amplitude_n": (_info("shaker_amplitude_n", "N", "amplitude of the shaker force", 1e3), 10.0, "uniform",
                               5.0, 20.0),
        "shaker_ratio_1": (_info("shaker_ratio_1", "", "first shaker frequency / base mode", 10.0), 1.0, "uniform",
                           RATIO_LOW, RATIO_HIGH),
        "shaker_ratio_2": (_info("shaker_ratio_2", "", "second shaker frequency / base mode", 10.0), 0.8, "uniform",
                           RATIO_LOW, RATIO_HIGH),
        "shaker_switch_s": (_info("shaker_switch_s", "s", "when the sine switches frequency", 100.0), 3.75, "uniform",
                            3.0, 4.5),
    }

    def shaker_phase(self, p: Mapping[str, np.ndarray], t: np.ndarray) -> np.ndarray:
        """The shaker's phase (rad) at times ``t`` (B, T) s (0 before SHAKER_START_S)."""
        f_base = p["base_natural_frequency_hz"]
        tau = np.maximum(t - SHAKER_START_S, 0.0)
        switch = np.maximum(p["shaker_switch_s"] - SHAKER_START_S, 0.0)
        f1, f2 = p["shaker_ratio_1"] * f_base, p["shaker_ratio_2"] * f_base
        sine = 2.0 * np.pi * np.where(tau < switch, f1 * tau, f1 * switch + f2 * (tau - switch))
        span = EPISODE_S - SHAKER_START_S
        rate = (RATIO_HIGH - RATIO_LOW) * f_base / span
        chirp = 2.0 * np.pi * (RATIO_LOW * f_base * tau + 0.5 * rate * tau**2)
        return np.where(np.floor(p["shaker_kind"]) == 0, sine, chirp)

    def schedules(self, times: TickTimes, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        target = np.where(times.end_s < self.force_step_time_s, p["preload_force"], p["hold_force_n"])
        force = np.zeros(times.start_s.shape + (self.model.task_dim,))
        on = times.start_s >= SHAKER_START_S
        force[..., 0] = np.where(on, p["shaker_amplitude_n"] * np.sin(self.shaker_phase(p, times.start_s)), 0.0)
        return {"normal_force_target": np.broadcast_to(target, times.end_s.shape), "base_force": force}
