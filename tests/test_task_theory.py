"""Issue 18's tasks against linear theory (the 1-DOF model of report chapter 3, noise off).

* ``ForceTrackingTask`` (FSMMForceTracking-v0's task): the steady-state sine response of the robust
  force-based law follows the closed-loop transfer function ``F_c / F*`` of the independent linear
  model (``fsmm_gym.validation.closed_form_force_tf``): amplitude and phase at 1 and 4 Hz;
* ``ContactAcquisitionTask`` (FSMMContactAcquisition-v0's task): the end-effector pushed by a
  constant force ``P`` from rest hits an undamped wall ``k`` at the speed ``v`` it reached; energy
  gives the first impact's peak ``F = P + sqrt(P² + k m v²)`` (the force actuator drives the mass
  alone, so the base does not enter).
"""

from __future__ import annotations

import cmath
import math

import gymnasium as gym
import numpy as np
import pytest

import fsmm_gym  # noqa: F401
from fsmm_gym import validation as S
from fsmm_gym.baselines import load_baseline
from fsmm_gym.sim.wall import W_X
from fsmm_gym.tasks.contact_acquisition import ContactAcquisitionTask
from fsmm_gym.tasks.force_tracking import SINE_MEAN_N, ForceTrackingTask

K_W, AMPLITUDE = 2e4, 10.0


@pytest.mark.parametrize("frequency_hz", [1.0, 4.0])
def test_a_sine_target_is_followed_as_the_linear_loop_says(frequency_hz):
    ctrl = load_baseline("robust_force_1d")
    env = gym.make("FSMMContact1D-v0", task=ForceTrackingTask, controller=ctrl, sensor_noise=False, randomize=False,
                   initial_gap_m=0.0, record_trace=True, max_episode_steps=500)
    _, info = env.reset(options={"wall_stiffness": K_W, "wall_damping": 0.0, "wall_position_offset": 0.0,
                                 "profile_kind": 1.0, "sine_frequency_hz": frequency_hz,
                                 "sine_amplitude_n": AMPLITUDE, "preload_force": SINE_MEAN_N})
    p = info["params"]
    forces = []
    for _ in range(500):
        _, _, terminated, _, step = env.step(np.zeros(1, np.float32))
        forces += step["trace"]["contact_force"]
        assert not terminated
    t = np.arange(1, len(forces) + 1) * 1e-3
    late = t > 3.0  # 2 s after the sine started at 1 s: the loop's transients are gone
    w = 2 * math.pi * frequency_hz
    tau = t[late] - env.unwrapped.force_step_time_s
    fit = np.linalg.lstsq(np.c_[np.sin(w * tau), np.cos(w * tau), np.ones_like(tau)], np.asarray(forces)[late],
                          rcond=None)[0]
    gain, phase = math.hypot(fit[0], fit[1]) / AMPLITUDE, math.atan2(fit[1], fit[0])
    plant = S.OneDofContact(m=p["ee_mass"], m_b=p["base_mass"], b_b=p["base_damping"], k_b=p["base_stiffness"],
                            k_w=K_W, b_w=0.0)
    h = complex(S.closed_form_force_tf(ctrl, plant)(1j * w))
    assert gain == pytest.approx(abs(h), rel=0.03)
    assert phase == pytest.approx(cmath.phase(h), abs=0.05)
    assert fit[2] == pytest.approx(SINE_MEAN_N * abs(complex(S.closed_form_force_tf(ctrl, plant)(1e-9j))), rel=0.03)


@pytest.mark.parametrize("push_n, gap_m, k", [(20.0, 0.01, 1e5), (40.0, 0.02, 3e4)])
def test_the_first_impact_peaks_as_energy_says(push_n, gap_m, k):
    env = gym.make("FSMMContact1D-v0", task=ContactAcquisitionTask, sensor_noise=False, randomize=False,
                   record_trace=True, contact_grace_s=10.0)
    _, info = env.reset(options={"approach_gap_m": gap_m, "wall_stiffness": k, "wall_damping": 0.0,
                                 "wall_position_offset": 0.0})
    m = info["params"]["ee_mass"]
    core = env.unwrapped.core
    action = np.array([push_n / env.unwrapped.max_command_force], np.float32)
    tip_x, force = [], []
    for _ in range(200):  # 2 s: the touch and the first impact
        _, _, terminated, _, step = env.step(action)
        n = len(step["trace"]["contact_force"])
        tip_x += core.trace_tip[0, :n, 0].tolist()
        force += step["trace"]["contact_force"]
        assert not terminated
    x, f = np.array(tip_x), np.array(force)
    touch = int(np.argmax(f > 0))
    dt = 1e-3
    # the speed at the wall: constant acceleration P/m from the mean speed of the last free tick, at its midpoint
    v_mid, x_mid = (x[touch - 1] - x[touch - 2]) / dt, 0.5 * (x[touch - 1] + x[touch - 2])
    v2 = v_mid ** 2 + 2 * push_n / m * (float(core.walls[0, W_X]) - x_mid)
    expected = push_n + math.sqrt(push_n ** 2 + k * m * v2)
    first_peak = f[touch:touch + int(2 * math.pi * math.sqrt(m / k) / dt) + 2].max()
    assert first_peak == pytest.approx(expected, rel=0.01)  # measured 0.3 %: the 1 kHz samples of the peak
