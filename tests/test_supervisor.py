"""The residual supervisor (``fsmm_gym.control.supervisor``, issue 19 round eleven) against independent
calculations: its high-pass is SciPy's Butterworth design, a sinusoid's running RMS is the filter's gain
times A/√2, it trips only when armed and above the threshold, and in an env it leaves an untripped
episode's bits alone and, tripped, hands the contact to the law alone; bad settings get named errors."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy import signal

import fsmm_gym  # noqa: F401
from fsmm_gym.control.supervisor import (G_MEAN_SQUARE, N_SUPERVISOR_STATE, U_A1, U_A2, U_B0, U_B1, U_B2,
                                         ResidualSupervisor, reset_supervisor, supervisor_tick)
from fsmm_gym.errors import InvalidParameterError, UnknownParameterError

DT = 1e-3  # s, the control period


@pytest.mark.parametrize("corner_hz", [20.0, 50.0, 120.0])
def test_the_high_pass_is_scipys_second_order_butterworth(corner_hz):
    c = ResidualSupervisor(threshold_n=1.0, highpass_hz=corner_hz).constants(DT)
    b, a = signal.butter(2, corner_hz, "highpass", fs=1.0 / DT)
    np.testing.assert_allclose([c[U_B0], c[U_B1], c[U_B2]], b, rtol=1e-12)
    np.testing.assert_allclose([c[U_A1], c[U_A2]], a[1:], rtol=1e-12)


def _run(sup: ResidualSupervisor, force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The running RMS and the gate after each reading of ``force`` (N, one per control tick)."""
    c, state = sup.constants(DT), np.zeros(N_SUPERVISOR_STATE)
    reset_supervisor(state, float(force[0]))
    rms, gate = np.zeros(force.size), np.zeros(force.size)
    for k in range(1, force.size):
        gate[k] = supervisor_tick(c, state, float(force[k]), k)
        rms[k] = math.sqrt(state[G_MEAN_SQUARE])
    return rms, gate


@pytest.mark.parametrize("freq_hz", [8.0, 100.0, 200.0])
def test_a_sinusoids_running_rms_is_the_filter_gain_times_its_rms(freq_hz):
    """Past the transients, √m of ``A sin(2π f t)`` on a preload settles (within its ripple at 2f) at
    ``|H(e^{jωT})| A/√2``, the digital filter's gain from ``scipy.signal.freqz``."""
    sup = ResidualSupervisor(threshold_n=1e9, window_s=0.05)
    t = np.arange(4000) * DT
    amplitude = 2.0
    rms, gate = _run(sup, 20.0 + amplitude * np.sin(2 * np.pi * freq_hz * t))
    b, a = signal.butter(2, sup.highpass_hz, "highpass", fs=1.0 / DT)
    gain = abs(signal.freqz(b, a, worN=[freq_hz], fs=1.0 / DT)[1][0])
    assert np.mean(rms[2000:]) == pytest.approx(gain * amplitude / math.sqrt(2), rel=0.03)
    assert gate[1:].min() == 1.0


def test_it_trips_once_armed_above_the_threshold_and_stays_tripped():
    sup = ResidualSupervisor(threshold_n=0.5, arm_s=1.0)
    t = np.arange(3000) * DT
    ring = np.where((t > 0.2) & (t < 0.6) | (t > 1.5) & (t < 1.6), 2.0 * np.sin(2 * np.pi * 150.0 * t), 0.0)
    rms, gate = _run(sup, 15.0 + ring)
    assert rms[500] > 0.5 and gate[1:1000].min() == 1.0  # rang above it before arm_s: no trip
    trip = int(np.argmin(gate[1:])) + 1
    assert 1500 < trip < 1530 and gate[trip:].max() == 0.0  # tripped within 30 ms of the ring, for good
    assert rms[-1] < 0.01  # the ring ended; the gate stays shut


def test_a_static_preload_and_a_slow_swing_do_not_trip_it():
    t = np.arange(3000) * DT
    _, gate = _run(ResidualSupervisor(threshold_n=0.3, arm_s=0.0), 25.0 + 10.0 * np.sin(2 * np.pi * 5.0 * t))
    assert gate[1:].min() == 1.0  # 10 N at 5 Hz: 7.1 N RMS, times |H(5 Hz)| = 0.01


def _episode(actions, **kwargs):
    env = gym.make("FSMMBaseShaker-v0", controller="robust_force_tuned_base_shaker", residual_scale=16.0, **kwargs)
    obs, _ = env.reset(seed=3, options={"wall_stiffness": 2e6})
    out = [obs]
    infos = []
    for a in actions:
        obs, _, terminated, truncated, info = env.step(a)
        out.append(obs)
        infos.append(info)
    return np.array(out), infos


def test_in_an_env_an_untripped_supervisor_changes_no_bit_and_a_tripped_one_hands_over_to_the_law():
    quiet = [np.full(2, 0.1, np.float32)] * 150
    plain, _ = _episode(quiet)
    watched, infos = _episode(quiet, residual_supervisor={"threshold_n": 50.0})
    np.testing.assert_array_equal(plain, watched)
    assert {i["residual_supervisor_gate"] for i in infos} == {1.0}
    # a residual that flips sign every agent step rings the stiff contact at the hold's images
    chatter = [np.full(2, 1.0 if k % 2 else -1.0, np.float32) for k in range(300)]
    _, infos = _episode(chatter, residual_supervisor={"threshold_n": 0.5})
    gates = np.array([i["residual_supervisor_gate"] for i in infos])
    trip = int(np.argmin(gates))
    assert gates.min() == 0.0 and 149 <= trip < 200 and gates[trip:].max() == 0.0  # armed at 1.5 s (step 150)
    # once tripped the action does nothing: two different actions from the same state, the same next state
    env = gym.make("FSMMBaseShaker-v0", controller="robust_force_tuned_base_shaker", residual_scale=16.0,
                   residual_supervisor={"threshold_n": 0.5})
    env.reset(seed=3, options={"wall_stiffness": 2e6})
    for a in chatter[:trip + 2]:
        env.step(a)
    import copy
    twin = copy.deepcopy(env.unwrapped)
    after = env.step(np.ones(2, np.float32))[0]
    np.testing.assert_array_equal(after, twin.step(-np.ones(2, np.float32))[0])
    commanded = env.step(np.ones(2, np.float32))[4]["commanded_force"]
    law_only = twin.step(np.zeros(2, np.float32))[4]["commanded_force"]
    np.testing.assert_array_equal(commanded, law_only)


@pytest.mark.parametrize("values, error", [
    ({"threshold_n": 0.0}, InvalidParameterError), ({"threshold_n": float("nan")}, InvalidParameterError),
    ({"threshold_n": 1.0, "highpass_hz": -5.0}, InvalidParameterError),
    ({"threshold_n": 1.0, "highpass_hz": 600.0}, InvalidParameterError),  # above the 500 Hz Nyquist frequency
    ({"threshold_n": 1.0, "window_s": float("inf")}, InvalidParameterError),
    ({"threshold_n": 1.0, "arm_s": -1.0}, InvalidParameterError),
    ({"highpass_hz": 50.0}, InvalidParameterError), ({"threshold_n": 1.0, "gain": 2.0}, UnknownParameterError),
    (0.5, InvalidParameterError)])
def test_bad_settings_get_named_errors(values, error):
    with pytest.raises(error):
        gym.make("FSMMBaseShaker-v0", controller="robust_force_tuned_base_shaker", residual_supervisor=values).reset(seed=0)


@pytest.mark.parametrize("kwargs", [{}, {"controller": "robust_force_tuned_base_shaker", "action_mode": "variable_impedance"}])
def test_it_needs_residual_actions_on_a_law(kwargs):
    with pytest.raises(InvalidParameterError, match="residual_supervisor"):
        gym.make("FSMMBaseShaker-v0", residual_supervisor={"threshold_n": 1.0}, **kwargs)
