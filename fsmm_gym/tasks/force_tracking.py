"""The task of ``FSMMForceTracking-v0``: follow a time-varying normal-force profile (issue 18, task 1).

After the preload (``preload_force`` until ``force_step_time_s``), each episode follows one of four
profiles, its kind and numbers drawn per episode from ``np_random`` (pin them with ``reset(options=...)``):

* ``profile_kind`` 0, **ramps**: a triangle wave between 10 and 40 N at ``ramp_rate_n_s`` (5–50 N/s);
* 1, **sine**: ``20 + sine_amplitude_n · sin(2π sine_frequency_hz τ)`` (5–15 N, 0.5–5 Hz);
* 2, **chirp**: ``20 + 10 sin φ(τ)``, the frequency rising linearly from 0.2 to 8 Hz over the profile;
* 3, **multi-step**: four levels ``step_level_1_n`` … ``step_level_4_n`` (10–35 N), each held a quarter
  of the profile;

with ``τ`` the time since the profile started (the kind is ``floor(profile_kind)`` of a uniform draw in
[0, 4)). A law tuned for the stiffest wall has far less bandwidth on the softest one, which the
static step of ``FSMMContact-v0`` hides. Episodes last ``EPISODE_S`` (600 agent steps at 100 Hz).
The observation adds ``target_preview``: the target ``PREVIEW_S`` ahead (/ 50 N), which every
controller may use. Reward, cost and end are the defaults (``fsmm_gym.tasks.base.Task``).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fsmm_gym.control.observation import FORCE_SCALE_N
from fsmm_gym.tasks.base import Task, TickTimes
from fsmm_gym.tasks.parameters import ParameterInfo

EPISODE_S = 6.0
PREVIEW_S = 0.05  # how far ahead target_preview looks, s
RAMP_LOW_N, RAMP_HIGH_N = 10.0, 40.0
SINE_MEAN_N, CHIRP_AMPLITUDE_N, CHIRP_START_HZ, CHIRP_END_HZ = 20.0, 10.0, 0.2, 8.0
N_STEP_LEVELS = 4
PROFILE_KINDS = ("ramp", "sine", "chirp", "multi_step")


def _info(name: str, unit: str, meaning: str, high: float) -> ParameterInfo:
    return ParameterInfo(name, unit, meaning, low=0.0, low_inclusive=True, high=high)


class ForceTrackingTask(Task):
    """Follow a ramp, sine, chirp or multi-step normal-force profile (module docstring)."""

    schedule_parameters = ("preload_force", "profile_kind", "ramp_rate_n_s", "sine_frequency_hz", "sine_amplitude_n",
                           *(f"step_level_{i + 1}_n" for i in range(N_STEP_LEVELS)))
    parameter_ranges = {
        "profile_kind": (_info("profile_kind", "", "profile: floor of it indexes PROFILE_KINDS", 3.999999), 1.0,
                         "uniform", 0.0, 3.999999),
        "ramp_rate_n_s": (_info("ramp_rate_n_s", "N/s", "slope of the ramps", 1e3), 20.0, "uniform", 5.0, 50.0),
        "sine_frequency_hz": (_info("sine_frequency_hz", "Hz", "frequency of the sine", 100.0), 2.0, "uniform",
                              0.5, 5.0),
        "sine_amplitude_n": (_info("sine_amplitude_n", "N", "amplitude of the sine", 100.0), 10.0, "uniform",
                             5.0, 15.0),
        **{f"step_level_{i + 1}_n": (_info(f"step_level_{i + 1}_n", "N", f"level {i + 1} of the multi-step", 500.0),
                                     20.0, "uniform", 10.0, 35.0) for i in range(N_STEP_LEVELS)},
    }
    observation_names = ("target_preview",)

    def profile_s(self) -> float:
        """How long the profile runs after the preload, s."""
        return EPISODE_S - self.force_step_time_s

    def target_forces(self, p: Mapping[str, np.ndarray], t: np.ndarray) -> np.ndarray:
        """Target normal force (N) at times ``t`` (B, T) s of episodes with parameters ``p`` ((B, 1) columns)."""
        tau = np.maximum(t - self.force_step_time_s, 0.0)
        kind = np.floor(p["profile_kind"])
        span = RAMP_HIGH_N - RAMP_LOW_N
        phase = np.mod(p["ramp_rate_n_s"] * tau, 2.0 * span)  # up, then down: a triangle wave
        ramp = RAMP_LOW_N + np.where(phase < span, phase, 2.0 * span - phase)
        sine = SINE_MEAN_N + p["sine_amplitude_n"] * np.sin(2.0 * np.pi * p["sine_frequency_hz"] * tau)
        duration = self.profile_s()
        rate = (CHIRP_END_HZ - CHIRP_START_HZ) / duration
        chirp = SINE_MEAN_N + CHIRP_AMPLITUDE_N * np.sin(2.0 * np.pi * (CHIRP_START_HZ * tau + 0.5 * rate * tau**2))
        which = np.minimum((tau / (duration / N_STEP_LEVELS)).astype(np.int64), N_STEP_LEVELS - 1)
        levels = np.concatenate([p[f"step_level_{i + 1}_n"] for i in range(N_STEP_LEVELS)], axis=1)
        steps = np.take_along_axis(levels, which, axis=1)
        profile = np.select([kind == 0, kind == 1, kind == 2], [ramp, sine, chirp], steps)
        return np.where(t < self.force_step_time_s, p["preload_force"], profile)

    def schedules(self, times: TickTimes, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {"normal_force_target": self.target_forces(p, times.end_s)}

    def observation(self, time_s: np.ndarray, p: Mapping[str, np.ndarray]) -> np.ndarray:
        return self.target_forces(p, time_s + PREVIEW_S) / FORCE_SCALE_N
