"""FSMMDegradedSensing-v0 (issue 18, task 6): the degraded F/T sensor against its definition, tick by tick.

With exact sensors otherwise (``sensor_noise=False``), the F/T reading along X at the end of each
agent step equals the true force ``-F`` of the tick ``D`` ticks earlier (``D`` = the delay in
control ticks), plus the drifting bias ``b0 + r t`` of that tick, passed through the first-order
low-pass ``y_k = y_{k-1} + α (x_k - y_{k-1})``, ``α = 1 - exp(-2π f_c dt)`` (computed here), the
filter and the delay's ring started at the reading at reset.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym.control.observation import FORCE_SCALE_N

DT = 1e-3


def _readings(delay_s, corner_hz, bias, drift):
    env = gym.make("FSMMDegradedSensing-v0", controller="robust_force_fig4_7", sensor_noise=False, record_trace=True)
    env.reset(seed=2, options={"ft_delay_s": delay_s, "ft_lowpass_hz": corner_hz, "ft_bias_n": bias,
                               "ft_bias_drift_n_s": drift, "wall_stiffness": 1e4})
    forces, read = [env.unwrapped.physics.contact_force], []  # the reading at reset starts the filter and the ring
    for _ in range(200):
        obs, _, _, _, info = env.step(np.zeros(2, np.float32))
        forces += info["trace"]["contact_force"]
        read.append(float(obs[4]) * FORCE_SCALE_N)
    return np.array(forces), np.array(read)


def _expected(forces, delay_ticks, corner_hz, bias, drift):
    """The sensor's reading at reset and after each tick, from its definition (tick k ends at k DT)."""
    t = np.arange(forces.size) * DT
    x = -forces + bias + drift * t
    alpha = 1.0 - math.exp(-2 * math.pi * corner_hz * DT)
    y, out = x[0], np.empty_like(x)
    for k in range(x.size):
        y = x[k] if k == 0 else y + alpha * (x[k] - y)
        out[k] = y
    delayed = np.concatenate([np.full(delay_ticks, out[0]), out[:-delay_ticks or None]])
    return delayed[10::10]  # the observation after each agent step of 10 ticks


@pytest.mark.parametrize("delay_s, corner_hz, bias, drift", [(0.0, 80.0, 0.0, 0.0), (0.012, 150.0, 0.7, -0.3),
                                                             (0.02, 1e4, -0.5, 0.4)])
def test_the_reading_is_the_delayed_low_passed_biased_force(delay_s, corner_hz, bias, drift):
    forces, read = _readings(delay_s, corner_hz, bias, drift)
    expected = _expected(forces, int(round(delay_s / DT)), corner_hz, bias, drift)
    assert read == pytest.approx(expected, rel=1e-6, abs=1e-6)  # (the observation is float32)
