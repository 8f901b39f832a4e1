"""Episode metrics (fsmm_gym.evaluation.metrics) and leaderboard aggregates (.aggregate)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fsmm_gym.errors import InvalidParameterError, TraceError
from fsmm_gym.evaluation import metrics as M
from fsmm_gym.evaluation.aggregate import (
    EntrySummary, GroupSummary, iqm, rank_entries, stiffness_decade, stratified_bootstrap_ci,
    summarize_entry, wilson_interval,
)
from fsmm_gym.evaluation.metrics import EpisodeMetrics, episode_metrics
from fsmm_gym.evaluation.trace import EpisodeTrace

DT = 1e-3
T = np.arange(1, 3001) * DT  # 1 kHz, 3 s, step at 1 s
PRE, TGT = 10.0, 25.0
S = np.clip(T - 1.0, 0.0, None)  # time since the step, s
TARGET = np.where(T < 1.0, PRE, TGT)


def make(force, acc=None, saturated=None, diverged=False, time=T, target=None) -> EpisodeTrace:
    n = len(time)
    return EpisodeTrace(time_s=time, contact_force=np.asarray(force, dtype=float),
                        target_force=TARGET[:n] if target is None else target,
                        base_acceleration=np.zeros((n, 1)) if acc is None else acc,
                        actuator_saturated=np.zeros(n, bool) if saturated is None else saturated,
                        diverged=diverged, control_dt_s=DT, step_time_s=1.0)


def first_order(tau: float) -> np.ndarray:
    return np.where(T < 1.0, PRE, TGT - (TGT - PRE) * np.exp(-S / tau))


def osc(amplitude: np.ndarray, freq_hz: float) -> np.ndarray:
    return np.where(T < 1.0, PRE, TGT + amplitude * np.sin(2 * np.pi * freq_hz * S))


# -- stable --------------------------------------------------------------------------------
def test_slow_s_shaped_drift_is_stable():
    """A smooth 2.5 N re-adjustment of the force late in the episode (what a residual policy
    does on a soft wall) is settling, not oscillation."""
    drift = 2.3 / (1.0 + np.exp(-(T - 2.35) / 0.12))  # a linear detrend leaves r_B/r_A = 1.5 here
    m = episode_metrics(make(np.where(T < 1.0, PRE, 22.0 + drift)))
    assert m.stable, m.instability_reasons


def test_small_random_ripple_with_changing_amplitude_is_stable():
    """Force ripple at the F/T-noise level (0.1-0.2 N RMS) whose amplitude differs by more than
    1.5x between the halves of the final window is not a growing oscillation."""
    rng = np.random.default_rng(3)
    ripple = np.convolve(rng.standard_normal(T.size), np.ones(40) / 40, mode="same")
    ripple *= np.where(T < 2.5, 0.1, 0.2) / ripple[T > 2.0].std()
    m = episode_metrics(make(np.where(T < 1.0, PRE, TGT + ripple)))
    assert m.oscillation_ratio > M.OSC_GROWTH_FACTOR
    assert m.stable, m.instability_reasons


def test_clean_first_order_settle_is_stable_and_settles_on_time():
    m = episode_metrics(make(first_order(0.1)))
    assert m.stable and m.instability_reasons == ()
    assert m.settled
    # band = max(5% of 25 N, 0.5 N) = 1.25 N; 15 exp(-s/0.1) = 1.25  ->  s = 0.1 ln 12
    assert m.settling_time_s == pytest.approx(0.1 * math.log(12.0), abs=1.5 * DT)
    assert m.overshoot_pct == 0.0 and m.contact_losses == 0


def test_slow_settle_is_stable_though_not_settled():
    m = episode_metrics(make(first_order(1.0)))  # still 2 N below the target at 3 s
    assert m.stable and not m.settled
    assert m.settling_time_s == pytest.approx(2.0)


@pytest.mark.parametrize("tau", [0.05, 0.3, 0.45, 0.75, 1.2, 3.0, 20.0])
@pytest.mark.parametrize("critical", [False, True])
def test_slow_settles_of_the_largest_step_are_stable(tau, critical):
    target = np.where(T < 1.0, 5.0, 40.0)  # the suites' largest step: 5 N -> 40 N
    shape = (1 + S / tau) * np.exp(-S / tau) if critical else np.exp(-S / tau)
    m = episode_metrics(make(np.where(T < 1.0, 5.0, 40.0 - 35.0 * shape), target=target))
    assert m.stable, (m.instability_reasons, m.oscillation_rms_n, m.oscillation_ratio)


def test_decaying_oscillation_is_stable():
    m = episode_metrics(make(osc(18.7 * np.exp(-S / 0.8), 8.0)))
    assert m.oscillation_rms_n > M.OSC_RMS_REL * TGT  # above the threshold: the decay decides
    assert m.oscillation_ratio < M.OSC_DECAY_RATIO
    assert m.stable, m.instability_reasons


def test_sustained_limit_cycle_is_unstable():
    m = episode_metrics(make(osc(np.full_like(T, 3.0), 8.0)))
    assert not m.stable and m.instability_reasons == ("force_oscillation",)
    assert m.oscillation_ratio == pytest.approx(1.0, abs=0.05)


def test_sustained_oscillation_below_threshold_is_stable():
    m = episode_metrics(make(osc(np.full_like(T, 0.5), 8.0)))  # 0.35 N RMS < 0.75 N
    assert m.stable


@pytest.mark.parametrize("amplitude_at_3s", [2.7, 1.0])  # above / below the sustained threshold
def test_growing_oscillation_is_unstable(amplitude_at_3s):
    m = episode_metrics(make(osc(amplitude_at_3s * np.exp((S - 2.0) / 0.5), 6.0)))
    assert not m.stable and "force_oscillation" in m.instability_reasons
    assert m.oscillation_ratio > M.OSC_GROWTH_FACTOR


def test_bouncing_with_contact_losses_is_unstable():
    force = np.clip(osc(np.full_like(T, 40.0), 4.0), 0.0, None)
    m = episode_metrics(make(force))
    assert not m.stable
    assert {"repeated_contact_loss", "contact_lost_in_final_window"} <= set(m.instability_reasons)
    assert m.contact_losses == 8  # one zero-force run per 4 Hz period over [1, 3] s


def test_single_contact_loss_after_step_is_tolerated_but_two_are_not():
    force = first_order(0.1)
    force[1200:1220] = 0.0
    assert episode_metrics(make(force)).stable
    force[1400:1420] = 0.0
    m = episode_metrics(make(force))
    assert m.instability_reasons == ("repeated_contact_loss",) and m.contact_losses == 2


def test_never_touching_the_wall_is_unstable():
    m = episode_metrics(make(np.zeros_like(T)))
    assert not m.stable and "contact_lost_in_final_window" in m.instability_reasons
    assert m.force_error_rel == M.FORCE_ERROR_REL_WORST


def test_growing_base_vibration_is_unstable_and_decaying_is_not():
    grow = (0.05 * np.exp(S / 0.5) * np.sin(2 * np.pi * 7.0 * T))[:, None]
    m = episode_metrics(make(first_order(0.1), acc=grow))
    assert not m.stable and m.instability_reasons == ("base_vibration_growth",)
    decay = (3.0 * np.exp(-S / 0.5) * np.sin(2 * np.pi * 7.0 * T))[:, None]
    assert episode_metrics(make(first_order(0.1), acc=decay)).stable


@pytest.mark.parametrize("n", [1500, 0])
def test_diverged_run_is_unstable_with_worst_values_and_no_nan(n):
    m = episode_metrics(make(first_order(0.1)[:n], diverged=True, time=T[:n]))
    assert not m.stable and m.diverged and m.instability_reasons == ("diverged",)
    assert m.force_error_rel == M.FORCE_ERROR_REL_WORST and not m.settled
    assert m.settling_time_s == pytest.approx(2.0)
    values = [v for v in m.to_dict().values() if isinstance(v, float)]
    assert all(math.isfinite(v) for v in values)
    json.dumps(m.to_dict(), allow_nan=False)


def test_metrics_dict_round_trip():
    m = episode_metrics(make(np.clip(osc(np.full_like(T, 40.0), 4.0), 0.0, None)))
    assert EpisodeMetrics.from_dict(json.loads(json.dumps(m.to_dict()))) == m


def test_non_finite_samples_count_as_divergence():
    force = first_order(0.1)
    force[2000] = np.nan
    m = episode_metrics(make(force))
    assert m.diverged and not m.stable and math.isfinite(m.peak_force_n)


def test_short_trace_that_did_not_diverge_is_rejected():
    with pytest.raises(TraceError):
        episode_metrics(make(first_order(0.1)[:1800], time=T[:1800]))


# -- the other metrics, against hand computations ------------------------------------------
def test_constant_offset_error():
    force = TARGET + 2.0
    force[(T >= 1.0) & (T < 1.5)] = 100.0  # before the error window: must not count
    m = episode_metrics(make(force))
    assert m.force_error_rms_n == pytest.approx(2.0, rel=1e-12)
    assert m.force_error_rel == pytest.approx(2.0 / 25.0, rel=1e-12)
    assert m.peak_force_n == 100.0
    assert m.overshoot_pct == pytest.approx(300.0)  # (100 - 25) / 25


def test_offset_outside_band_never_settles_and_inside_settles_at_once():
    m = episode_metrics(make(TARGET + 2.0))  # 2 N > 1.25 N band
    assert not m.settled and m.settling_time_s == pytest.approx(2.0)
    m = episode_metrics(make(TARGET + 1.0))
    assert m.settled and m.settling_time_s == pytest.approx(0.0, abs=DT)


def test_overshoot_of_second_order_step():
    zeta, wn = 0.5, 2 * np.pi * 5.0
    wd = wn * math.sqrt(1 - zeta**2)
    unit = 1 - np.exp(-zeta * wn * S) * (np.cos(wd * S) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * S))
    m = episode_metrics(make(np.where(T < 1.0, PRE, PRE + (TGT - PRE) * unit)))
    peak = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))  # 16.3% of the 15 N step
    assert m.overshoot_pct == pytest.approx(100 * 15.0 * peak / 25.0, abs=5e-3)  # 1 ms sampling


def test_contact_losses_count_only_long_gaps_after_first_contact():
    force = first_order(0.1)
    force[:100] = 0.0  # approach: not a loss
    force[300:303] = 0.0  # 3 ms: too short
    force[400:405] = 0.0  # 5 ms: counts
    force[600:620] = 0.0  # counts
    assert episode_metrics(make(force)).contact_losses == 2


def test_base_acceleration_rms_saturation_and_peak():
    acc = np.zeros((T.size, 2))
    acc[T >= 1.0] = (3.0, 4.0)  # norm 5 m/s² after the step
    acc[T < 1.0] = (50.0, 0.0)  # before the step: ignored
    sat = np.zeros(T.size, bool)
    sat[:750] = True
    m = episode_metrics(make(first_order(0.1), acc=acc, saturated=sat))
    assert m.base_acc_rms_m_s2 == pytest.approx(5.0)
    assert m.saturation_fraction == pytest.approx(0.25)
    assert m.peak_force_n == pytest.approx(TGT, abs=1e-6)


def test_trace_from_step_infos():
    infos = [{"trace": {"contact_force": [1.0] * 10, "base_acceleration": [(0.1, 0.2)] * 10,
                        "target_force": [5.0] * 10, "actuator_saturated": [False] * 10},
              "diverged": False} for _ in range(3)]
    infos[-1]["diverged"] = True
    infos[-1]["trace"] = {k: v[:4] for k, v in infos[-1]["trace"].items()}
    tr = EpisodeTrace.from_step_infos(infos, DT, 1.0)
    assert tr.n_samples == 24 and tr.diverged and tr.base_acceleration.shape == (24, 2)
    np.testing.assert_allclose(tr.time_s, np.arange(1, 25) * DT)
    with pytest.raises(TraceError):
        EpisodeTrace.from_step_infos([{"diverged": False}], DT, 1.0)


# -- aggregates ------------------------------------------------------------------------------
def test_iqm_hand_computation():
    assert float(iqm(np.array([8.0, 1, 7, 2, 6, 3, 5, 4]))) == pytest.approx(4.5)  # mean(3, 4, 5, 6)
    assert float(iqm(np.array([100.0, 1, 2, 3, 0]))) == pytest.approx(2.0)  # drops 0 and 100


def test_wilson_interval_known_value():
    low, high = wilson_interval(8, 10)
    assert low == pytest.approx(0.4901625, abs=1e-6) and high == pytest.approx(0.9433178, abs=1e-6)
    assert wilson_interval(0, 5)[0] == 0.0 and wilson_interval(5, 5)[1] == 1.0
    with pytest.raises(InvalidParameterError):
        wilson_interval(1, 0)


def _metrics(err: float, stable: bool = True) -> EpisodeMetrics:
    return EpisodeMetrics(stable=stable, diverged=False, force_error_rms_n=err * 25, force_error_rel=err,
                          settled=True, settling_time_s=0.1, overshoot_pct=0.0, contact_losses=0,
                          base_acc_rms_m_s2=0.0, peak_force_n=25.0, saturation_fraction=0.0, constraint_violation_s=0.0,
                          oscillation_rms_n=0.0, oscillation_ratio=1.0, base_acc_growth_ratio=1.0,
                          instability_reasons=() if stable else ("force_oscillation",))


def test_bootstrap_ci_contains_iqm_and_is_reproducible():
    rng = np.random.default_rng(3)
    strata = [rng.lognormal(-3, 0.5, 12), rng.lognormal(-2, 0.5, 9)]
    ci = stratified_bootstrap_ci(strata)
    point = float(iqm(np.concatenate(strata)))
    assert ci[0] < point < ci[1]
    assert stratified_bootstrap_ci(strata) == ci  # same seed: same digits
    assert stratified_bootstrap_ci(strata, seed=1) != ci


def test_bootstrap_is_stratified():
    # Strata of all zeros (3) and all ones (5): a stratified resample always has 3 zeros and
    # 5 ones, so its mean is 5/8; an unstratified bootstrap would vary.
    strata = [np.zeros(3), np.ones(5)]
    mean = lambda x, axis=-1: np.mean(x, axis=axis)  # noqa: E731
    assert stratified_bootstrap_ci(strata, mean) == pytest.approx((0.625, 0.625), abs=1e-12)


def test_bootstrap_degenerate_cases():
    assert stratified_bootstrap_ci([np.array([0.2])]) == (0.2, 0.2)
    assert stratified_bootstrap_ci([np.full(6, 0.3)]) == pytest.approx((0.3, 0.3))
    lo, hi = stratified_bootstrap_ci([np.array([0.9]), np.linspace(0.1, 0.5, 10)])  # size-1 stratum kept
    assert lo < hi


def test_summarize_entry_and_decades():
    ks = [2e3, 5e3, 2e4, 3e4, 4e4, 2e5, 1e6, 9.99e5]
    ms = [_metrics(e, s) for e, s in zip([0.1, 0.2, 0.05, 0.06, 0.07, 0.01, 1.0, 0.02],
                                         [True, False, True, True, True, True, False, True])]
    s = summarize_entry("pi", ms, ks, n_resamples=2000)
    assert s.stability_rate == 0.75 and s.overall.stability_ci == wilson_interval(6, 8)
    assert s.overall.strata_sizes == {"1e3-1e4": 2, "1e4-1e5": 3, "1e5-1e6": 3}
    assert s.by_decade["1e4-1e5"].iqm_force_error_rel == pytest.approx(0.06)
    lo, hi = s.overall.iqm_force_error_rel_ci
    assert lo <= s.iqm_force_error_rel <= hi
    d = json.loads(json.dumps(s.to_dict(), allow_nan=False))
    assert set(d["by_decade"]) == {"1e3-1e4", "1e4-1e5", "1e5-1e6"} and d["name"] == "pi"
    assert stiffness_decade(1e4) == "1e4-1e5" and stiffness_decade(999.9999999999998) == "1e3-1e4"
    with pytest.raises(InvalidParameterError):
        summarize_entry("pi", ms, ks[:-1])
    with pytest.raises(InvalidParameterError):
        stiffness_decade(2e6)


def _entry(name: str, rate: float, err: float) -> EntrySummary:
    g = GroupSummary(10, int(rate * 10), rate, (0.0, 1.0), err, (err, err))
    return EntrySummary(name, g, {})


def test_ranking_stability_first_then_error_then_name():
    entries = [_entry("c", 0.9, 0.05), _entry("a", 1.0, 0.20), _entry("d", 0.9, 0.01), _entry("b", 0.9, 0.01)]
    assert [e.name for e in rank_entries(entries)] == ["a", "b", "d", "c"]


def test_constraint_violation_time_is_the_envs_cost_summed():
    """The leaderboard's episode cost equals the sum of the env's per-step info["cost"] times the agent step."""
    import gymnasium as gym

    import fsmm_gym  # noqa: F401
    from fsmm_gym.baselines import load_baseline
    from fsmm_gym.evaluation.metrics import constraint_violation_s

    env = gym.make("FSMMContact-v0", controller=load_baseline("position_fig4_8"), record_trace=True, randomize=False)
    env.reset(seed=3, options={"wall_stiffness": 3e5})
    infos, done = [], False
    while not done:
        _, _, terminated, truncated, info = env.step(np.zeros(2, np.float32))
        infos.append(info)
        done = terminated or truncated
    trace = EpisodeTrace.from_step_infos(infos, env.unwrapped.control_dt, env.unwrapped.force_step_time_s)
    summed = sum(i["cost"] for i in infos) * env.unwrapped.dt
    assert summed > 0.1 and constraint_violation_s(trace) == pytest.approx(summed, rel=1e-9)
