"""Rule 2 of ``stable`` on time-varying targets and disturbances (fsmm_gym.evaluation.metrics.oscillation_residual)."""

from __future__ import annotations

import numpy as np
import pytest

from fsmm_gym.evaluation import metrics as M
from fsmm_gym.evaluation.metrics import episode_metrics, oscillation_residual
from fsmm_gym.evaluation.trace import EpisodeTrace

DT = 1e-3
T = np.arange(1, 6001) * DT  # 1 kHz, 6 s (FSMMForceTracking-v0), profile from 1 s
TAU = np.clip(T - 1.0, 0.0, None)
PRE, MEAN, AMP = 10.0, 20.0, 10.0


def make(force: np.ndarray, target: np.ndarray) -> EpisodeTrace:
    n = len(T)
    return EpisodeTrace(time_s=T, contact_force=force, target_force=target, base_acceleration=np.zeros((n, 1)),
                        actuator_saturated=np.zeros(n, bool), diverged=False, control_dt_s=DT, step_time_s=1.0,
                        episode_duration_s=6.0)


def sine_target(freq_hz: float) -> np.ndarray:
    return np.where(T < 1.0, PRE, MEAN + AMP * np.sin(2 * np.pi * freq_hz * TAU))


def follower(freq_hz: float, gain: float = 0.7, lag_rad: float = 0.6) -> np.ndarray:
    """A stable loop's steady response to ``sine_target``: 30% amplitude error and a phase lag."""
    return np.where(T < 1.0, PRE, MEAN + gain * AMP * np.sin(2 * np.pi * freq_hz * TAU - lag_rad))


def growing_7hz() -> np.ndarray:
    """A 7 Hz oscillation whose amplitude grows from 0.3 N at 5 s to 1.2 N at 6 s (a loop going unstable)."""
    return np.where(T < 1.0, 0.0, 0.3 * 4.0 ** np.clip(T - 5.0, 0.0, None) * np.sin(2 * np.pi * 7.0 * TAU))


def old_cubic_residual(force: np.ndarray) -> np.ndarray:
    x = np.linspace(-1.0, 1.0, force.size)
    return force - np.polynomial.polynomial.polyval(x, np.polynomial.polynomial.polyfit(x, force, 3))


@pytest.mark.parametrize("freq_hz", [0.5, 2.0, 5.0])
def test_sine_followed_with_gain_and_phase_error_is_stable(freq_hz):
    m = episode_metrics(make(follower(freq_hz), sine_target(freq_hz)))
    assert m.stable, m.instability_reasons
    assert m.oscillation_rms_n < 1e-3  # the same frequency is explained (to np.gradient's error)
    assert m.force_error_rel > 0.1  # ... but it is a poor tracker, which the force error says


@pytest.mark.parametrize("freq_hz", [2.0, 5.0])
def test_the_cubic_detrend_alone_would_call_the_follower_oscillating(freq_hz):
    late_half = follower(freq_hz)[5000:6000]
    r_b = float(np.sqrt(np.mean(old_cubic_residual(late_half)[500:] ** 2)))
    assert r_b > M.OSC_LARGE_REL * MEAN  # the reason for the time-varying rule


@pytest.mark.parametrize("freq_hz", [0.5, 2.0, 5.0])
def test_sine_followed_plus_a_growing_7hz_oscillation_is_unstable(freq_hz):
    m = episode_metrics(make(follower(freq_hz) + growing_7hz(), sine_target(freq_hz)))
    assert not m.stable and m.instability_reasons == ("force_oscillation",)
    assert m.oscillation_ratio > M.OSC_GROWTH_FACTOR


def test_chirp_followed_with_a_delay_is_stable_and_with_a_growing_oscillation_is_not():
    rate = (8.0 - 0.2) / 5.0  # FSMMForceTracking-v0's chirp: 0.2 -> 8 Hz over the profile

    def chirp(delay_s: float) -> np.ndarray:
        tau = np.clip(TAU - delay_s, 0.0, None)
        return np.where(T < 1.0, PRE, MEAN + AMP * np.sin(2 * np.pi * (0.2 * tau + 0.5 * rate * tau ** 2)))

    target, followed = chirp(0.0), MEAN + 0.7 * (chirp(0.015) - MEAN)
    assert episode_metrics(make(followed, target)).stable
    assert not episode_metrics(make(followed + growing_7hz(), target)).stable


def test_constant_target_keeps_the_cubic_detrend_bit_for_bit():
    rng = np.random.default_rng(0)
    force = 25.0 + 0.5 * np.sin(2 * np.pi * 6.0 * T[:1000]) + rng.normal(0, 0.1, 1000) + 0.3 * T[:1000] ** 2
    np.testing.assert_array_equal(oscillation_residual(T[:1000], force, np.full(1000, 25.0)),
                                  old_cubic_residual(force))


def test_a_ramp_in_the_window_followed_with_a_lag_is_stable():
    target = np.where(T < 1.0, PRE, 10.0 + 5.0 * TAU)  # 5 N/s ramp: linear in the window (rank-deficient basis)
    force = np.where(T < 1.0, PRE, 10.0 + 5.0 * np.clip(TAU - 0.05, 0.0, None))
    m = episode_metrics(make(force, target))
    assert m.stable and m.oscillation_rms_n < 1e-6


def shaken(force: np.ndarray, disturbance: np.ndarray) -> EpisodeTrace:
    trace = make(force, np.where(T < 1.0, PRE, 25.0))
    return EpisodeTrace(**{**trace.__dict__, "disturbance_force_n": disturbance})


def forced_response(omega: np.ndarray, phase: np.ndarray, f_n_hz: float = 7.0, zeta: float = 0.05) -> np.ndarray:
    """The steady response of a base mode (``f_n_hz``, ``zeta``) to a unit sine of instantaneous
    frequency ``omega`` rad/s and phase ``phase``: |G| sin(phase + arg G), G = w_n^2 / (w_n^2 - w^2 + 2j zeta w_n w)."""
    w_n = 2 * np.pi * f_n_hz
    g = w_n ** 2 / (w_n ** 2 - omega ** 2 + 2j * zeta * w_n * omega)
    return np.abs(g) * np.sin(phase + np.angle(g))


def test_a_shakers_forced_ripple_is_not_an_oscillation_but_a_growing_one_at_another_frequency_is():
    # a sine at 1.2 x a 7 Hz base mode, 10 N on the base, 8 N of ripple in the force
    omega = np.full(T.size, 2 * np.pi * 8.4)
    phase = omega * TAU
    disturbance = np.where(T < 1.5, 0.0, 10.0 * np.sin(phase))
    ripple = np.where(T < 1.5, 0.0, -8.0 / 3.3 * forced_response(omega, phase))
    force = np.where(T < 1.0, PRE, 25.0) + ripple
    assert float(np.std(ripple[-1000:])) > M.OSC_LARGE_REL * 25.0  # the plain cubic detrend would call it unstable
    m = episode_metrics(shaken(force, disturbance))
    assert m.stable and m.oscillation_rms_n < 0.05, (m.instability_reasons, m.oscillation_rms_n)
    grow = np.where(T < 1.0, 0.0, 0.3 * 4.0 ** np.clip(T - 5.0, 0.0, None) * np.sin(2 * np.pi * 6.0 * TAU))
    m = episode_metrics(shaken(force + grow, disturbance))
    assert not m.stable and m.instability_reasons == ("force_oscillation",)


def test_a_chirp_through_the_base_resonance_leaves_little_residual():
    # FSMMBaseShaker-v0's chirp: 0.5 -> 1.5 x the base mode from 1.5 s to 6 s; in the final window
    # (1.28-1.5 x) the gain and phase of the base mode still change along the window
    f_n, rate = 7.0, (1.5 - 0.5) * 7.0 / 4.5
    tau = np.clip(T - 1.5, 0.0, None)
    phase = 2 * np.pi * (0.5 * f_n * tau + 0.5 * rate * tau ** 2)
    omega = 2 * np.pi * (0.5 * f_n + rate * tau)
    disturbance = np.where(T < 1.5, 0.0, 10.0 * np.sin(phase))
    force = np.where(T < 1.0, PRE, 25.0) + np.where(T < 1.5, 0.0, -2.0 * forced_response(omega, phase, f_n))
    m = episode_metrics(shaken(force, disturbance))
    assert m.stable and m.oscillation_rms_n < 0.3, (m.instability_reasons, m.oscillation_rms_n)
