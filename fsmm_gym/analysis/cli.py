"""fsmm analyze: contact-stability analysis of report chapter 3 and the lab rig.

Prints, for each example, the wall-stiffness intervals (N/m) where contact is unstable
with and without the lag filter Q(s) = (0.01 s + 1)/(0.1 s + 1), and writes the report's
Figs 3.7, 3.8 and 3.11–3.16 (plus a stiffness-range chart) as PNGs.

Examples: fig3.8 (force-based, G_b = 1/(15s²+150s+37500)), fig3.15 (position-based,
α = 20, G_b = 1/(15s²+300s+37500)), lab-force and lab-position (1-D model of the
chapter-4 rig: m = 8.75 kg, base 21.70 kg at 7 Hz with damping ratio 0.02).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from fsmm_gym.io import output_folder


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register the ``analyze`` subcommand."""
    p = subparsers.add_parser(
        "analyze", help="unstable wall-stiffness ranges with/without Q, and the report's chapter-3 figures",
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", type=output_folder, default=Path("analysis_figures"), metavar="DIR",
                   help="folder for the PNG figures (default ./analysis_figures)")
    p.add_argument("--no-figures", action="store_true", help="only print the stiffness ranges")
    p.add_argument("--k-min", type=float, default=1e-2, metavar="N_PER_M", help="smallest wall stiffness analysed, N/m (default 1e-2)")
    p.add_argument("--k-max", type=float, default=1e9, metavar="N_PER_M", help="largest wall stiffness analysed, N/m (default 1e9)")
    p.add_argument("--design", action="store_true",
                   help="also design Q for the lab examples over base mass 18-26 kg, 5-9 Hz, damping ratio 0.01-0.05")
    p.set_defaults(func=run)


def _ranges(ranges: list[tuple[float, float]]) -> str:
    return ", ".join(f"[{lo:.6g}, {hi:.6g}]" for lo, hi in ranges) if ranges else "none (stable for all k)"


def run(args: argparse.Namespace) -> int:
    """Run the analysis; returns the exit code."""
    from fsmm_gym.analysis.examples import all_examples
    from fsmm_gym.analysis.stability import analyze_contact_stability
    from fsmm_gym.preflight import check_writable_dir

    if not args.no_figures:
        check_writable_dir(args.out)
    results = []
    print(f"unstable wall-stiffness ranges (N/m) for k in [{args.k_min:g}, {args.k_max:g}]")
    for example in all_examples():
        print(f"{example.name}: {example.description}")
        for tag, T in (("without Q", example.without_q), ("with Q   ", example.with_q)):
            res = analyze_contact_stability(T, args.k_min, args.k_max)
            results.append((f"{example.name} {tag.strip()}", res))
            print(f"  {tag}: {_ranges(res.unstable_ranges)}")
    if args.design:
        _design()
    if not args.no_figures:
        from fsmm_gym.analysis.figures import reproduce_report_figures
        from fsmm_gym.analysis.plots import plot_stiffness_ranges

        paths = reproduce_report_figures(args.out)
        paths.append(plot_stiffness_ranges(results, args.out / "stiffness_ranges.png",
                                           "Unstable wall-stiffness ranges (red), without and with Q"))
        print(f"wrote {len(paths)} figures to {args.out}/:")
        for path in paths:
            print(f"  {path.name}")
    return 0


def _design() -> None:
    from fsmm_gym.analysis import examples as ex
    from fsmm_gym.analysis.design import BaseParameterBox, design_lag_filter
    from fsmm_gym.analysis.transfer import impedance_gain, pd_servo
    from fsmm_gym.errors import LagFilterDesignError

    box = BaseParameterBox((18.0, 26.0), (5.0, 9.0), (0.01, 0.05))
    nominal = (ex.LAB_BASE_MASS, ex.LAB_BASE_FREQUENCY_HZ, ex.LAB_BASE_DAMPING_RATIO)
    cases = (("lab-force", 50.0, impedance_gain(439.8, 1974.0), None),
             ("lab-position", 25.0, impedance_gain(439.82, 3947.8), pd_servo(560.3, 25148.0)))
    print(f"Q design over {box} (3x3x3 grid, compliance margin >= 1.5):")
    for name, m_d, K, G_s in cases:
        try:
            d = design_lag_filter(ex.LAB_M, m_d, K, box, G_s=G_s, nominal_base=nominal)
        except LagFilterDesignError as exc:
            print(f"  {name}: {exc}")
            continue
        print(f"  {name}: tau1={d.tau1:.4g} s, tau2={d.tau2:.4g} s, margin {d.margin:.3g} ({d.margin_db:.1f} dB), "
              f"H2 error {d.performance_error:.3g} (without Q {d.performance_error_without_q:.3g})")
