"""The task of ``FSMMDegradedSensing-v0``: ``FSMMContact-v0``'s force step with a degraded F/T sensor
(issue 18, task 6: a robustness axis, reported apart).

Per episode (``fsmm_gym.sim.sensors``' effects, scheduled on the sensor channels): the F/T reading is
delayed by ``ft_delay_s`` (0–20 ms), low-passed at ``ft_lowpass_hz`` (50–200 Hz, log-uniform,
first order, before quantization) and biased along the wall normal by ``ft_bias_n`` (±1 N) drifting
at ``ft_bias_drift_n_s`` (±0.5 N/s) from the start. Nobody is told these numbers; the metrics are
computed on the true force. Reward, cost and end are the defaults.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fsmm_gym.tasks.base import TickTimes
from fsmm_gym.tasks.force_step import ContactTask
from fsmm_gym.tasks.parameters import ParameterInfo


def _info(name: str, unit: str, meaning: str, low: float, high: float) -> ParameterInfo:
    return ParameterInfo(name, unit, meaning, low=low, low_inclusive=True, high=high)


class DegradedSensingTask(ContactTask):
    """The force step of ``ContactTask`` with a delayed, low-passed, drifting F/T sensor (module docstring)."""

    channels = ("normal_force_target", "force_sensor_delay_s", "force_sensor_lowpass_hz", "force_sensor_bias")
    schedule_parameters = ("preload_force", "target_force", "ft_delay_s", "ft_lowpass_hz", "ft_bias_n",
                           "ft_bias_drift_n_s")
    parameter_ranges = {
        "ft_delay_s": (_info("ft_delay_s", "s", "delay of the F/T reading", 0.0, 0.06), 0.01, "uniform", 0.0, 0.02),
        "ft_lowpass_hz": (_info("ft_lowpass_hz", "Hz", "corner of the F/T low-pass", 1.0, 1e4), 100.0, "loguniform",
                          50.0, 200.0),
        "ft_bias_n": (_info("ft_bias_n", "N", "F/T bias along X at the start", -100.0, 100.0), 0.0, "uniform",
                      -1.0, 1.0),
        "ft_bias_drift_n_s": (_info("ft_bias_drift_n_s", "N/s", "drift rate of that bias", -100.0, 100.0), 0.0,
                              "uniform", -0.5, 0.5),
    }

    def schedules(self, times: TickTimes, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        shape = times.end_s.shape
        bias = np.zeros(shape + (self.model.task_dim,))
        bias[..., 0] = p["ft_bias_n"] + p["ft_bias_drift_n_s"] * times.end_s
        return {"normal_force_target": self.target_forces(p, times.end_s),
                "force_sensor_delay_s": np.broadcast_to(p["ft_delay_s"], shape),
                "force_sensor_lowpass_hz": np.broadcast_to(p["ft_lowpass_hz"], shape),
                "force_sensor_bias": bias}
