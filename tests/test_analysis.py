"""Tests of fsmm_gym.analysis against the report's chapter-3 formulas and claims."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from fsmm_gym.analysis import examples as ex
from fsmm_gym.analysis.bounds import bound_from_values, forbidden_ray_distance, uncertainty_bound
from fsmm_gym.analysis.design import BaseParameterBox, design_lag_filter
from fsmm_gym.analysis.responses import frequency_response
from fsmm_gym.analysis.stability import analyze_contact_stability, contact_poles, unstable_stiffness_ranges
from fsmm_gym.analysis.transfer import (
    accel_feedback_admittance,
    acceleration_feedback_filter,
    base_transfer_function,
    desired_admittance,
    force_based_admittance,
    impedance_gain,
    impedance_ratio,
    lag_filter,
    modal_base_transfer_function,
    pd_servo,
    position_based_admittance,
    servo_gain,
    servo_uncertainty_gain,
)
from fsmm_gym.errors import FreeSpaceUnstableError, InvalidParameterError, LagFilterDesignError

W = np.array([0.3, 1.0, 7.0, 41.0, 50.0, 333.0])  # rad/s, test points s = jω
M, MD = ex.REPORT_M, ex.REPORT_M_D
K = ex.report_gain()
Q = ex.report_filter()
GB150, GB300 = ex.report_base(150.0), ex.report_base(300.0)


def ev(G: control.TransferFunction, w: np.ndarray = W) -> np.ndarray:
    return np.array([complex(G(1j * x)) for x in w])


def raw_fb(w: np.ndarray, K_, G_b, Q_=None, m=M, m_d=MD) -> np.ndarray:
    s, k, g = 1j * w, ev(K_, w), ev(G_b, w)
    q = ev(Q_, w) if Q_ is not None else 1.0
    A = k / (m * s**2) + m_d / m * q  # eq 3.36 (q = 1: eq 3.28)
    return 1 / (m * s**2) * (1 + k * g) / (A + k * g)  # eq 3.27


def raw_pb(w: np.ndarray, K_, G_s, G_b, Q_=None, m=M, m_d=MD) -> np.ndarray:
    s, k, gs, g = 1j * w, ev(K_, w), ev(G_s, w), ev(G_b, w)
    q = ev(Q_, w) if Q_ is not None else 1.0
    G_d = 1 / (m_d * s**2 + k)
    A = 1 / (m * s**2 * G_d)  # eq 3.49
    B = 1 / (1 / gs + 1 / (m * s**2))  # eq 3.50
    return 1 / (m * s**2) * (1 + B * A * q * g) / (A * q + B * A * q * g)  # eq 3.59


# ---------------------------------------------------------------- transfer functions


@pytest.mark.parametrize("q", [None, Q])
@pytest.mark.parametrize("g_b", [GB150, ex.lab_base()])
def test_force_based_matches_eq_3_27(q, g_b) -> None:
    T = force_based_admittance(M, MD, K, g_b, q)
    np.testing.assert_allclose(ev(T), raw_fb(W, K, g_b, q), rtol=1e-9)


@pytest.mark.parametrize("q", [None, Q])
@pytest.mark.parametrize("servo", [ex.report_servo(20.0), pd_servo(560.3, 25148.0)])
def test_position_based_matches_eq_3_59(q, servo) -> None:
    T = position_based_admittance(M, MD, K, servo, GB300, q)
    np.testing.assert_allclose(ev(T), raw_pb(W, K, servo, GB300, q), rtol=1e-9)


def test_s_squared_cancelled_and_static_compliance_is_series_springs() -> None:
    # T(0) = 1/k_d + 1/k_b: the desired spring in series with the base spring; no pole at s = 0
    k_d, k_b = 3.0, 37500.0
    for T in (force_based_admittance(M, MD, impedance_gain(1.4, k_d), GB150, Q),
              position_based_admittance(M, MD, impedance_gain(1.4, k_d), pd_servo(50.0, 900.0), GB150, Q)):
        den = np.asarray(control.tfdata(T)[1][0][0])
        assert den[-1] != 0.0
        assert complex(T(0)).real == pytest.approx(1 / k_d + 1 / k_b, rel=1e-12)
    # without base motion both reduce to the desired admittance (Q = 1)
    tiny = base_transfer_function(1.0, 0.0, 1e12)
    G_d = desired_admittance(MD, K)
    np.testing.assert_allclose(ev(force_based_admittance(M, MD, K, tiny)), ev(G_d), rtol=1e-6)


def test_impedance_ratio_and_servo_gain_match_eqs_3_28_3_36_3_52() -> None:
    s, k, q = 1j * W, ev(K), ev(Q)
    np.testing.assert_allclose(ev(impedance_ratio(M, MD, K)), MD / M + k / (M * s**2), rtol=1e-12)
    np.testing.assert_allclose(ev(impedance_ratio(M, MD, K, Q)), k / (M * s**2) + MD / M * q, rtol=1e-12)
    np.testing.assert_allclose(ev(impedance_ratio(M, MD, K, Q, "position-based")),
                               (MD / M + k / (M * s**2)) * q, rtol=1e-12)
    alpha = 20.0
    ba = ev(servo_uncertainty_gain(M, MD, K, servo_gain(alpha, M, MD, K)))
    np.testing.assert_allclose(ba, k * alpha * (MD * s**2 + k) / (MD * s**2 + alpha * k), rtol=1e-12)


def test_alpha_one_position_based_equals_force_based() -> None:
    # §3.6: with G_s = (m/m_d) K, B A = K and T_pb = T_fb (eq 3.53)
    ba = servo_uncertainty_gain(M, MD, K, servo_gain(1.0, M, MD, K))
    np.testing.assert_allclose(ev(ba), ev(K), rtol=1e-12)
    T_pb = position_based_admittance(M, MD, K, servo_gain(1.0, M, MD, K), GB150)
    T_fb = force_based_admittance(M, MD, K, GB150)
    w = np.geomspace(0.01, 1e4, 300)
    np.testing.assert_allclose(ev(T_pb, w), ev(T_fb, w), rtol=1e-8)
    a, b = unstable_stiffness_ranges(T_pb), unstable_stiffness_ranges(T_fb)
    assert len(a) == len(b) == 1
    np.testing.assert_allclose(a, b, rtol=1e-6)
    # with α = 20 they differ
    T20 = position_based_admittance(M, MD, K, servo_gain(20.0, M, MD, K), GB150)
    assert np.max(np.abs(ev(T20, w) / ev(T_fb, w) - 1)) > 1e-2


def test_acceleration_feedback_matches_text_and_approaches_ideal() -> None:
    s, k, g = 1j * W, ev(K), ev(GB150)
    D = acceleration_feedback_filter(M, MD, K, 0.5)
    np.testing.assert_allclose(ev(D), -(M / MD) * k / (s + 0.5) ** 2, rtol=1e-12)  # eq 3.26
    h = k + MD / M * ev(D) * s**2
    raw = 1 / (M * s**2) * (1 + h * g) / (MD / M + k / (M * s**2) + h * g)
    T = accel_feedback_admittance(M, MD, K, GB150, D)
    np.testing.assert_allclose(ev(T), raw, rtol=1e-9)
    # a → 0 approaches eq 3.25, whose admittance is the desired one
    w = np.array([1.0, 10.0, 50.0])
    T0 = accel_feedback_admittance(M, MD, K, GB150, acceleration_feedback_filter(M, MD, K, 1e-4))
    G_d = desired_admittance(MD, K)
    np.testing.assert_allclose(ev(T0, w), ev(G_d, w), rtol=1e-3)
    assert np.max(np.abs(ev(force_based_admittance(M, MD, K, GB150), w) / ev(G_d, w) - 1)) > 1e-2


def test_modal_base_parameters() -> None:
    G = modal_base_transfer_function(21.70, 7.0, 0.02)
    den = np.asarray(control.tfdata(G)[1][0][0]) * 21.70
    k_b = 21.70 * (2 * math.pi * 7.0) ** 2
    np.testing.assert_allclose(den, [21.70, 2 * 0.02 * math.sqrt(k_b * 21.70), k_b], rtol=1e-12)


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: lag_filter(0.1, 0.01), "tau1"),
        (lambda: lag_filter(0.1, 0.1), "tau1"),
        (lambda: lag_filter(0.0, 0.1), "tau1"),
        (lambda: lag_filter(0.01, math.inf), "tau2"),
        (lambda: force_based_admittance(M, 0.0, K, GB150), "m_d"),
        (lambda: force_based_admittance(M, -1.0, K, GB150), "m_d"),
        (lambda: position_based_admittance(-2.0, MD, K, pd_servo(1, 1), GB150), "m"),
        (lambda: impedance_gain(-1.4, 1.0), "b_d"),
        (lambda: impedance_gain(1.4, -1.0), "k_d"),
        (lambda: impedance_gain(float("nan"), 1.0), "b_d"),
        (lambda: pd_servo(-1.0, 10.0), "b_s"),
        (lambda: pd_servo(0.0, 0.0), "k_s"),
        (lambda: servo_gain(0.0, M, MD, K), "alpha"),
        (lambda: base_transfer_function(15.0, -1.0, 37500.0), "b_b"),
        (lambda: acceleration_feedback_filter(M, MD, K, 0.0), "a"),
        (lambda: force_based_admittance(M, MD, "1.4s+1", GB150), "K"),
        (lambda: impedance_ratio(M, MD, K, scheme="hybrid"), "scheme"),
    ],
)
def test_bad_inputs_raise_named_errors(call, name) -> None:
    with pytest.raises(InvalidParameterError) as info:
        call()
    assert info.value.name == name
    assert name in str(info.value)


# ---------------------------------------------------------------- contact stability


def _max_re(T, k: float) -> float:
    return float(np.max(contact_poles(T, k).real))


def test_fig_3_8_force_based_claim() -> None:
    e = ex.report_force_based_example()
    res = analyze_contact_stability(e.without_q)
    assert len(res.unstable_ranges) == 1
    lo, hi = res.unstable_ranges[0]
    assert 1500 < lo < hi < 3000  # crossings near the base mode (ω ≈ 41 and 48 rad/s)
    assert res.critical_stiffness == lo
    assert [round(c.omega) for c in res.crossings] == [41, 48]
    assert unstable_stiffness_ranges(e.with_q) == []
    assert analyze_contact_stability(e.with_q).critical_stiffness is None


def test_fig_3_15_position_based_claim() -> None:
    e = ex.report_position_based_example(20.0)
    ranges = unstable_stiffness_ranges(e.without_q)
    assert len(ranges) == 1 and 300 < ranges[0][0] < ranges[0][1] < 6000
    assert unstable_stiffness_ranges(e.with_q) == []


@pytest.mark.parametrize("example", ex.all_examples(), ids=lambda e: e.name)
def test_ranges_agree_with_closed_loop_poles(example) -> None:
    for T in (example.without_q, example.with_q):
        res = analyze_contact_stability(T)
        for lo, hi in res.unstable_ranges:
            assert _max_re(T, math.sqrt(lo * hi)) > 0  # inside: unstable
            for edge in (lo, hi):  # the ends are marginal: a pole on the imaginary axis
                if res.k_min < edge < res.k_max:
                    assert abs(_max_re(T, edge)) < 1e-6 * max(1.0, np.max(np.abs(contact_poles(T, edge))))
                    outside = edge * (0.98 if edge == lo else 1.02)
                    assert _max_re(T, outside) < 0
        # an independent sweep of k agrees with the reported intervals away from their ends
        for k in np.geomspace(res.k_min, res.k_max, 120):
            near = any(abs(math.log(k / c.stiffness)) < 0.01 for c in res.crossings)
            if not near:
                inside = any(lo <= k <= hi for lo, hi in res.unstable_ranges)
                assert (_max_re(T, k) > 0) == inside, (example.name, k)


def test_narrow_unstable_range_between_close_crossings_is_found() -> None:
    # At b_b ≈ 194.807 N·s/m the Nyquist loop of the Fig 3.8 system barely dips across the
    # negative real axis: two crossings 1e-4 apart in ω, closer than the ω grid spacing.
    T = force_based_admittance(M, MD, K, base_transfer_function(15.0, 194.807, 37500.0))
    res = analyze_contact_stability(T)
    assert len(res.crossings) == 2 and res.crossings[1].omega / res.crossings[0].omega < 1.001
    (lo, hi), = res.unstable_ranges
    assert 1.0 < hi / lo < 1.01
    assert _max_re(T, math.sqrt(lo * hi)) > 0 and _max_re(T, 0.99 * lo) < 0 and _max_re(T, 1.01 * hi) < 0
    # a slightly better damped base never crosses
    better = base_transfer_function(15.0, 195.0, 37500.0)
    assert unstable_stiffness_ranges(force_based_admittance(M, MD, K, better)) == []


def test_polynomial_sums_cancel_exactly() -> None:
    from fsmm_gym.analysis._poly import padd

    assert 0.3 - 3 * 0.1 != 0.0  # round-off that must not survive as a spurious leading term
    np.testing.assert_array_equal(padd([0.3, 1.0], [-3 * 0.1, 2.0]), [3.0])


def test_zero_and_infinite_frequency_edges() -> None:
    # T(0) < 0: a real root crosses s = 0 at k = 1 (no crossing at any ω > 0)
    r = analyze_contact_stability(control.tf([-1.0], [1.0, 1.0]))
    assert r.crossings == () and r.unstable_ranges == [(pytest.approx(1.0), 1e9)]
    # biproper T: a root passes through infinity where the leading coefficient vanishes (k = 1)
    r = analyze_contact_stability(control.tf([-1.0, 1.0], [1.0, 3.0]))
    assert r.crossings == () and r.unstable_ranges == [(pytest.approx(1.0), 1e9)]


def test_unstable_to_the_upper_end() -> None:
    # the lab force-based case without Q loses stability at one crossing and never regains it
    ranges = unstable_stiffness_ranges(ex.lab_force_based_example().without_q, k_max=1e7)
    assert len(ranges) == 1 and ranges[0][1] == 1e7
    assert _max_re(ex.lab_force_based_example().without_q, 1e7) > 0


def test_free_space_unstable_raises() -> None:
    with pytest.raises(FreeSpaceUnstableError):
        analyze_contact_stability(control.tf([1.0], [1.0, -0.5, 4.0]))
    # a destabilising filter (right half-plane zero of Q becomes a pole of T_pb)
    bad_q = control.tf([-0.05, 1.0], [0.1, 1.0])
    T = position_based_admittance(M, MD, K, ex.report_servo(), GB300, bad_q)
    with pytest.raises(FreeSpaceUnstableError):
        unstable_stiffness_ranges(T)


def test_stiffness_range_validation() -> None:
    T = ex.report_force_based_example().with_q
    with pytest.raises(InvalidParameterError):
        analyze_contact_stability(T, k_min=10.0, k_max=1.0)
    with pytest.raises(InvalidParameterError):
        analyze_contact_stability(T, k_min=0.0)


# ---------------------------------------------------------------- uncertainty bound


def test_bound_cases_equal_exact_distance_to_forbidden_rays() -> None:
    rng = np.random.default_rng(0)
    a = rng.uniform(-2, 3, 400) + 1j * rng.uniform(-2, 2, 400)
    theta, case, g = bound_from_values(a)
    assert set(np.unique(case)) == {1, 2, 3}
    exact = np.array([forbidden_ray_distance(x) for x in a])
    np.testing.assert_allclose(g, exact, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("a", [0.3 - 0.2j, 0.05 - 0.4j, 1.6 - 0.3j, -0.2 - 0.1j, 0.1 - 1e-3j])
def test_bound_is_the_largest_safe_radius(a) -> None:
    # condition 3.31 by brute force: U on a circle of radius r; a crossing is a φ where
    # (A + U)/(1 + U) is real and positive
    _, _, g = bound_from_values(np.array([a]))
    phi = np.linspace(0, 2 * np.pi, 20001)

    def violates(r: float) -> bool:
        u = r * np.exp(1j * phi)
        z = (a + u) / (1 + u)
        flips = np.flatnonzero(np.sign(z.imag[:-1]) != np.sign(z.imag[1:]))
        return bool(np.any(z.real[flips] > 0))

    assert not violates(0.98 * g[0])
    assert violates(1.02 * g[0])


def test_theta_goes_to_180_deg_and_bound_vanishes_at_high_frequency() -> None:
    b = uncertainty_bound(impedance_ratio(M, MD, K), np.array([1e3, 1e4]))
    assert np.all(b.theta_deg > 179.0) and np.all(b.case == 2) and np.all(b.g < 1e-3)


def test_fig_3_13_q_shrinks_the_uncertainty_against_the_bound() -> None:
    # Without Q, |B A G_b| exceeds g(ω) by a factor > 20 over a band holding both crossings
    # of Fig 3.15 (ω ≈ 20 and 54 rad/s); with Q the excess all but vanishes (the bound is
    # only sufficient, and the exact test finds no crossing).
    w = np.geomspace(1.0, 1e3, 2000)
    BA = servo_uncertainty_gain(M, MD, K, ex.report_servo(20.0))
    g0 = uncertainty_bound(impedance_ratio(M, MD, K, scheme="position-based"), w).g
    gq = uncertainty_bound(impedance_ratio(M, MD, K, Q, scheme="position-based"), w).g
    r0 = frequency_response(BA * GB300, w).magnitude / g0
    rq = frequency_response(BA * Q * GB300, w).magnitude / gq
    assert r0.max() > 20 and rq.max() < 1.05
    over = w[r0 > 1]
    crossings = [c.omega for c in analyze_contact_stability(ex.report_position_based_example().without_q).crossings]
    assert over.min() < min(crossings) and max(crossings) < over.max()


# ---------------------------------------------------------------- Q design

BOX = BaseParameterBox((13.0, 17.0), (7.0, 9.0), (0.08, 0.12))


def _robust(T_of, box: BaseParameterBox, n: int, scale: float = 1.0) -> bool:
    return all(not unstable_stiffness_ranges(T_of(scale * modal_base_transfer_function(*p))) for p in box.grid(n))


def test_design_is_robust_over_the_box_and_beats_a_worse_filter() -> None:
    d = design_lag_filter(M, MD, K, BOX, n_base=2, tau2_values=np.geomspace(0.003, 0.3, 6),
                          ratio_values=np.geomspace(0.01, 0.8, 6), min_margin=1.5)
    assert 0 < d.tau1 < d.tau2
    assert not d.robust_without_q
    assert d.margin >= 1.5
    assert d.performance_error > d.performance_error_without_q
    assert _robust(lambda g: force_based_admittance(M, MD, K, g, d.filter), BOX, 2, scale=1.5)
    assert not _robust(lambda g: force_based_admittance(M, MD, K, g, d.filter), BOX, 2, scale=1.1 * d.margin)
    # the report's filter is robust here too, but costs more performance
    ref = design_lag_filter(M, MD, K, BOX, n_base=2, tau2_values=[0.1], ratio_values=[0.1], refine=False)
    assert (ref.tau1, ref.tau2) == pytest.approx((0.01, 0.1))
    assert d.performance_error < ref.performance_error


def test_design_position_based_and_infeasible() -> None:
    servo = ex.report_servo(20.0)
    d = design_lag_filter(M, MD, K, BOX, G_s=servo, n_base=2, tau2_values=[0.03, 0.1, 0.3],
                          ratio_values=[0.03, 0.1, 0.5], refine=False, min_margin=1.0)
    assert _robust(lambda g: position_based_admittance(M, MD, K, servo, g, d.filter), BOX, 2)
    with pytest.raises(LagFilterDesignError):
        design_lag_filter(M, MD, K, BOX, G_s=servo, n_base=2, tau2_values=[1e-4], ratio_values=[0.9])
    with pytest.raises(InvalidParameterError):
        BaseParameterBox((17.0, 13.0), (7.0, 9.0), (0.1, 0.1))
    with pytest.raises(InvalidParameterError):
        design_lag_filter(M, MD, K, BOX, ratio_values=[1.2])


# ---------------------------------------------------------------- plots and CLI


def test_reproduce_report_figures(tmp_path) -> None:
    from fsmm_gym.analysis.figures import reproduce_report_figures

    paths = reproduce_report_figures(tmp_path / "figs")
    names = [p.name for p in paths]
    for fig in ("3_07", "3_08", "3_11", "3_12", "3_13", "3_14", "3_15", "3_16"):
        assert any(fig in n for n in names)
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000


def test_cli_analyze_prints_ranges(capsys) -> None:
    from fsmm_gym.cli import main

    assert main(["analyze", "--no-figures"]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    i = next(n for n, line in enumerate(lines) if line.startswith("fig3.8"))
    assert "[1733" in lines[i + 1] and "none" in lines[i + 2]
    i = next(n for n, line in enumerate(lines) if line.startswith("fig3.15"))
    assert "[367" in lines[i + 1] and "none" in lines[i + 2]
    with pytest.raises(SystemExit):
        main(["analyze", "--help"])
    assert "--out" in capsys.readouterr().out
