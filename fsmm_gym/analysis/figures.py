"""Report Figs 3.7, 3.8 and 3.11–3.16: the data of each (computed here) and its plot.

Each ``fig_*`` function computes its data with the analysis API, then hands it to a
function of :mod:`~fsmm_gym.analysis.plots`; ``reproduce_report_figures`` writes them all.
Parameters are the figure captions' (see :mod:`~fsmm_gym.analysis.examples`). The report does not list the α values of
Figs 3.11–3.12; α ∈ {0.5, 1, 5, 20, 50} is used (α = 1 reproduces |K|).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from fsmm_gym.analysis import examples as ex
from fsmm_gym.analysis import plots
from fsmm_gym.analysis.bounds import uncertainty_bound
from fsmm_gym.analysis.responses import frequency_response, step_response
from fsmm_gym.analysis.stability import analyze_contact_stability
from fsmm_gym.analysis.transfer import desired_admittance, impedance_ratio, servo_uncertainty_gain

ALPHAS = (0.5, 1.0, 5.0, 20.0, 50.0)
_COMMON = "m=10, m_d=1, K(s)=1.4s+1"
_Q = "Q=(0.01s+1)/(0.1s+1)"
_GB150 = "G_b=1/(15s²+150s+37500)"
_GB300 = "G_b=1/(15s²+300s+37500)"


def fig_3_7(out: Path) -> Path:
    """A(jω) with and without Q (force-based, eqs 3.28 and 3.36), ω from 1 rad/s."""
    w = np.geomspace(1.0, 1e4, 3000)
    K, Q = ex.report_gain(), ex.report_filter()
    curves = [frequency_response(impedance_ratio(ex.REPORT_M, ex.REPORT_M_D, K), w, "A(jω), without Q (eq 3.28)"),
              frequency_response(impedance_ratio(ex.REPORT_M, ex.REPORT_M_D, K, Q), w, "A(jω), with Q (eq 3.36)")]
    return plots.plot_complex_plane(curves, out / "fig3_07_A.png",
                                    f"Fig 3.7: A(jω), ω ∈ [1, ∞) rad/s ({_COMMON}, {_Q})", "Re A(jω)", "Im A(jω)")


def _nyquist(example: ex.Example, out: Path, name: str, title: str, zoom: float) -> Path:
    w = np.geomspace(1e-2, 1e4, 6000)
    resp = [frequency_response(example.without_q, w, "without Q(s)"),
            frequency_response(example.with_q, w, "with Q(s)")]
    res = [analyze_contact_stability(example.without_q), analyze_contact_stability(example.with_q)]
    return plots.plot_nyquist(resp, out / name, title, results=res, zoom_omega=zoom)


def fig_3_8(out: Path) -> Path:
    """Nyquist plot of T_fb without (top) and with (bottom) Q, G_b damping 150 N·s/m."""
    return _nyquist(ex.report_force_based_example(), out, "fig3_08_nyquist_Tfb.png",
                    f"Fig 3.8: Nyquist plot of T_fb(s): top without Q, bottom with Q ({_COMMON}, {_Q}, {_GB150})", 30.0)


def fig_3_11(out: Path) -> Path:
    """|B(jω)A(jω)| for several α against |K(jω)|."""
    w = np.geomspace(0.1, 1e3, 2000)
    K = ex.report_gain()
    curves = [frequency_response(K, w, "|K(jω)|")]
    curves += [frequency_response(servo_uncertainty_gain(ex.REPORT_M, ex.REPORT_M_D, K, ex.report_servo(a)), w,
                                  f"|BA(jω)|, α={a:g}") for a in ALPHAS]
    return plots.plot_magnitudes(curves, out / "fig3_11_BA.png",
                                 f"Fig 3.11: |B(jω)A(jω)| ({_COMMON}, G_s=α(m/m_d)K)", "magnitude (N/m)",
                                 styles=["k--"] + ["-"] * len(ALPHAS))


def fig_3_12(out: Path) -> Path:
    """|B(jω)A(jω)G_b(jω)| for several α, G_b damping 300 N·s/m."""
    w = np.geomspace(0.1, 1e3, 2000)
    K, G_b = ex.report_gain(), ex.report_base(300.0)
    curves = [frequency_response(servo_uncertainty_gain(ex.REPORT_M, ex.REPORT_M_D, K, ex.report_servo(a)) * G_b, w,
                                 f"|BAG_b(jω)|, α={a:g}") for a in ALPHAS]
    return plots.plot_magnitudes(curves, out / "fig3_12_BAGb.png",
                                 f"Fig 3.12: |B(jω)A(jω)G_b(jω)| ({_COMMON}, G_s=α(m/m_d)K, {_GB300})", "magnitude")


def fig_3_13(out: Path) -> Path:
    """Uncertainty bound g(ω) with and without Q at α = 20 (position-based), with |BA(Q)G_b|."""
    w = np.geomspace(1.0, 1e3, 3000)
    K, Q, G_b = ex.report_gain(), ex.report_filter(), ex.report_base(300.0)
    m, m_d = ex.REPORT_M, ex.REPORT_M_D
    BA = servo_uncertainty_gain(m, m_d, K, ex.report_servo())
    bounds = [uncertainty_bound(impedance_ratio(m, m_d, K, scheme="position-based"), w, "without Q (Â = A)"),
              uncertainty_bound(impedance_ratio(m, m_d, K, Q, scheme="position-based"), w, "with Q (Â = AQ)")]
    unc = [frequency_response(BA * G_b, w, "|BAG_b(jω)|, without Q"),
           frequency_response(BA * Q * G_b, w, "|BAQG_b(jω)|, with Q")]
    return plots.plot_uncertainty_bounds(bounds, out / "fig3_13_bound.png",
                                         f"Fig 3.13: uncertainty bound with and without Q ({_COMMON}, "
                                         f"G_s=20(m/m_d)K, {_GB300}, τ1=0.01, τ2=0.1)", unc)


def fig_3_14(out: Path) -> Path:
    """A(jω) and A(jω)Q(jω) for ω in [1, 120] rad/s."""
    w = np.geomspace(1.0, 120.0, 2000)
    K, Q = ex.report_gain(), ex.report_filter()
    m, m_d = ex.REPORT_M, ex.REPORT_M_D
    curves = [frequency_response(impedance_ratio(m, m_d, K, scheme="position-based"), w, "A(jω)"),
              frequency_response(impedance_ratio(m, m_d, K, Q, scheme="position-based"), w, "A(jω)Q(jω)")]
    return plots.plot_complex_plane(curves, out / "fig3_14_A_AQ.png",
                                    f"Fig 3.14: A(jω) and AQ(jω), ω ∈ [1, 120] rad/s ({_COMMON}, τ1=0.01, τ2=0.1)",
                                    "Re", "Im")


def fig_3_15(out: Path) -> Path:
    """Nyquist plot of T_pb in the high-frequency range without (a) and with (b) Q, α = 20."""
    return _nyquist(ex.report_position_based_example(), out, "fig3_15_nyquist_Tpb.png",
                    f"Fig 3.15: Nyquist plots of T_pb in the high-frequency range: (a) without Q, (b) with Q "
                    f"({_COMMON}, G_s=20(m/m_d)K, {_GB300}, τ1=0.01, τ2=0.1)", 10.0)


def fig_3_16(out: Path) -> Path:
    """Step responses of the desired admittance G_d (solid) and T_pb with Q (dash-dot)."""
    G_d = desired_admittance(ex.REPORT_M_D, ex.report_gain())
    steps = [step_response(G_d, 15.0, label="desired admittance G_d"),
             step_response(ex.report_position_based_example().with_q, 15.0, label="T_pb with Q")]
    return plots.plot_step_responses(steps, out / "fig3_16_step.png",
                                     f"Fig 3.16: step responses of G_d (solid) and T_pb with Q (dash-dot) "
                                     f"({_COMMON}, G_s=20(m/m_d)K, {_GB300}, τ1=0.01, τ2=0.1)", styles=["-", "-."])


def report_figures() -> list[Callable[[Path], Path]]:
    """The figure functions in report order; each takes the output folder."""
    return [fig_3_7, fig_3_8, fig_3_11, fig_3_12, fig_3_13, fig_3_14, fig_3_15, fig_3_16]


def reproduce_report_figures(out_dir: str | Path) -> list[Path]:
    """Write report Figs 3.7, 3.8 and 3.11–3.16 as PNGs into ``out_dir``.

    Returns:
        The paths written, in figure order.
    """
    out = Path(out_dir)
    return [draw(out) for draw in report_figures()]
