"""Check the variable-impedance box on the nominal rigs (issue 12): which bounds keep every wall stable.

For each robust force-based baseline (and, as a counter-example the check must catch, the
force-based law without Q) it evaluates ``fsmm_gym.evaluation.impedance_bounds`` on the action
mode's default box and writes ``<out>/bounds.json``, ``<out>/bounds.md`` and one PNG per law.

Usage::

    python scripts/impedance_bounds.py --out results/variable_impedance [--n-grid 9]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.baselines import load_baseline
from fsmm_gym.evaluation.impedance_bounds import analyze_impedance_bounds, plot_impedance_bounds
from fsmm_gym.control.impedance import ImpedanceBounds
from fsmm_gym.io import atomic_write_json, atomic_write_text

CASES = (("robust_force_fig4_7", "FSMMContact-v0"), ("robust_force_1d", "FSMMContact1D-v0"),
         ("force_fig4_5", "FSMMContact-v0"))


def _ranges(ranges: list) -> str:
    return ", ".join(f"{lo:.3g}–{hi:.3g}" for lo, hi in ranges) or "none"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/variable_impedance"), help="output folder")
    parser.add_argument("--n-grid", type=int, default=9, help="grid points per axis (corners included)")
    args = parser.parse_args(argv)
    bounds = ImpedanceBounds()
    start = time.perf_counter()
    results, lines = [], []
    for name, env_id in CASES:
        a = analyze_impedance_bounds(load_baseline(name), bounds, env_id, n_grid=args.n_grid)
        plot_impedance_bounds(a, args.out / f"bounds_{name}.png", f"{name} on {env_id}: frozen (b_d, k_d)")
        results.append({"baseline": name, **a.to_dict()})
        low = a.lowest_unstable_wall().min()
        bad = a.unstable_points()
        lines.append(f"| {name} | {env_id} | {'yes' if a.stable else 'no'} | {len(bad)} / {args.n_grid ** 2} | "
                     f"{low:.3g} | {'; '.join(f'b_d={b:.0f}, k_d={k:.0f}: {_ranges(r)}' for b, k, r in bad[:3]) or '-'} |")
        print(f"{name:22s} {env_id:18s} stable on 1e3-1e6: {a.stable} ({len(bad)} unstable grid points)", flush=True)
    elapsed = time.perf_counter() - start
    atomic_write_json(args.out / "bounds.json", {"bounds": bounds.to_dict(), "n_grid": args.n_grid,
                                                  "wall_time_s": round(elapsed, 1), "cases": results})
    (b_lo, b_hi), (k_lo, k_hi) = bounds.damping_n_s_per_m, bounds.stiffness_n_per_m
    text = "\n".join([
        "# Variable-impedance box: frozen-impedance stability on the nominal rigs",
        "",
        f"Box: b_d in [{b_lo:g}, {b_hi:g}] N·s/m, k_d in [{k_lo:g}, {k_hi:g}] N/m (log grid, {args.n_grid} x "
        f"{args.n_grid}, corners included), m_d and the other blocks as the law's. Each grid point is closed with "
        "the sampled linear model of the env's nominal rig (fsmm_gym.evaluation.impedance_bounds); a box passes when "
        "no point is unstable at any wall in 1e3–1e6 N/m. Rate bounds of the action mode: "
        f"|db_d/dt| <= {bounds.max_damping_rate:g} N·s/m/s, dk_d/dt + α db_d/dt <= 2 α (k_d + "
        f"{bounds.min_wall_stiffness_n_per_m:g} N/m), α = {bounds.alpha_fraction:g} b_d,min / m_d "
        "(Kronander & Billard 2016).",
        "",
        "| law | env | every wall 1e3–1e6 stable | unstable grid points | lowest unstable wall N/m (1e2–1e7) | "
        "first unstable points |",
        "|---|---|---|---|---|---|",
        *lines,
        "",
        f"Wall time: {elapsed:.0f} s (`python scripts/impedance_bounds.py --out {args.out} --n-grid {args.n_grid}`).",
        ""])
    atomic_write_text(args.out / "bounds.md", text)
    print(f"wrote {args.out}/bounds.json/.md in {elapsed:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
