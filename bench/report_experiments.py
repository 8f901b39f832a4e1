"""The report's rig experiments (Figs 4.5-4.9) in ``FSMMContact-v0``, as plots and a summary.

Nominal rig (``randomize=False``), sensor noise on (Appendix A), one seed, and the wall pinned
to a pure spring (``wall_damping=0``, the theory's wall F_e = −k_w X_e; with the env's nominal
2 % wall damping ratio the position-based vibration of Fig 4.8 at 40 kN/m decays by itself at
about 0.36 1/s, see the summary). Figs 4.5-4.7 use the env's own start (1 mm gap, set-point stepped at t = 0):
the approach excites the contact, so an unstable mode shows within the first second, as in
the report's Figs 4.5-4.6. Figs 4.8-4.9 follow the report's procedure (section 4.1.3: the tip
"initially touching the wall" at about 17 N before the step): the tip starts on the wall
(``initial_gap_m=0``) and the target force is ramped from 0 to the preload over 0.8 s
(``fsmm_gym.validation.RampedKickTask``, no kick). Each figure plots the base
acceleration (X) and the contact force against time:

* Fig 4.5: ``force_fig4_5`` (no Q) on a wall inside its simulated unstable range, target
  held at the preload: the contact vibrates.
* Fig 4.6: ``robust_force_fig4_6``, the same law with Q switched in at t = 1 s: the
  vibration dies out.
* Fig 4.7: ``robust_force_fig4_7`` (Q from the start), target step 10 → 25 N at t = 1 s.
* Fig 4.8: ``robust_position_fig4_8`` (position-based, Q switched in at t = 6.2 s), 8 s
  episode, preload 17 N (the report's "about 17 N"), target step to 30 N at t = 1 s.
* Fig 4.9: ``robust_position_fig4_9`` (Q from the start), the same episode.

The wall stiffness of each experiment is chosen inside the simulated unstable range of the
non-robust law, which this script also determines: (1) with sensor noise on, by a sweep of
3-s episodes (both starts, step 10 → 25 N at 1 s) scored with ``fsmm_gym.evaluation.metrics``
(the benchmark's ``stable``), and
(2) noise off, by the growth rate of a kick about the contact equilibrium
(``fsmm_gym.validation.simulated_growth_rate``) with bisection of the edges.

Usage: ``python bench/report_experiments.py [--out results/experiments/] [--workers 2]``
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

ENV = "FSMMContact-v0"
SWEEP_K = np.geomspace(1e3, 1e7, 25)  # 6 per decade
PAIRS = [("force_fig4_5", "robust_force_fig4_7"), ("position_fig4_8", "robust_position_fig4_9")]


def make(name: str, steady: bool = False):
    from fsmm_gym.baselines import load_baseline

    c = load_baseline(name)
    if steady and getattr(c, "q_enable_time_s", None):
        c.q_enable_time_s = 0.0
    return c


def episode(name: str, k_w: float, duration_s: float = 3.0, step_time_s: float = 1.0, preload: float | None = None,
            target: float | None = None, seed: int = 0, noise: bool = True, settled_start: bool = True,
            wall_damping: float | None = 0.0) -> dict:
    """One episode of the rig with a baseline; returns the trace arrays and the metrics.

    ``settled_start`` (the report's procedure, section 4.1.3: the tip starts touching the wall
    and is pressed in by a reference slightly inside it): the tip starts on the wall
    (``initial_gap_m=0``) and the target force is ramped in over 0.8 s
    (``RampedKickTask``, no kick), so the contact sits at the preload before the events of
    the figure. ``False``: the env's default start (1 mm gap, set-point stepped at t = 0).
    ``wall_damping`` pins the wall's damping (N·s/m; default 0, the theory's elastic wall);
    ``None`` keeps the env's nominal 2 % ratio.
    """
    import gymnasium as gym

    import fsmm_gym  # noqa: F401
    from fsmm_gym.evaluation.metrics import episode_metrics
    from fsmm_gym.evaluation.trace import EpisodeTrace
    from fsmm_gym.validation import RampedKickTask

    task = partial(RampedKickTask, ramp_s=0.8, kick_n=0.0) if settled_start else None
    env = gym.make(ENV, controller=make(name), task=task, sensor_noise=noise, randomize=False, record_trace=True,
                   initial_gap_m=0.0 if settled_start else 1e-3,
                   force_step_time_s=step_time_s, max_episode_steps=int(round(100 * duration_s)))
    opts = {"wall_stiffness": float(k_w)}
    if wall_damping is not None:
        opts["wall_damping"] = float(wall_damping)
    if preload is not None:
        opts["preload_force"] = preload
    if target is not None:
        opts["target_force"] = target
    env.reset(seed=seed, options=opts)
    infos = []
    while True:
        _, _, term, trunc, info = env.step(np.zeros(2))
        infos.append(info)
        if term or trunc:
            break
    dt = env.unwrapped.control_dt
    env.close()
    tr = EpisodeTrace.from_step_infos(infos, dt, step_time_s, duration_s)
    return {"name": name, "k_w": k_w, "t": tr.time_s, "F": tr.contact_force, "A": tr.base_acceleration,
            "target": tr.target_force, "metrics": episode_metrics(tr) if duration_s >= 2.0 else None,
            "step_time_s": step_time_s}


def sweep_job(args: tuple[str, float, bool]) -> tuple[str, float, bool, bool, tuple[str, ...]]:
    name, k, settled = args
    r = episode(name, k, settled_start=settled)
    m = r["metrics"]
    return name, k, settled, m.stable, m.instability_reasons


def growth_job(args: tuple[str, float]) -> tuple[str, float, float]:
    name, k = args
    from fsmm_gym import validation as S

    g = S.simulated_growth_rate(make(name, steady=True), k, env_id=ENV)
    return name, k, (math.inf if g.diverged else g.sigma)


def noise_free_edges(pool, name: str, rtol: float = 0.02) -> list[tuple[float, float]]:
    """Unstable ranges of ``name`` from the growth rate, grid 4/decade in [1e3, 1e7] + bisection."""
    from fsmm_gym.validation import edges_to_ranges

    ks = np.geomspace(1e3, 1e7, 17).tolist()
    sig = {k: s for _, k, s in pool.map(growth_job, [(name, k) for k in ks])}
    br = [(a, b) for a, b in zip(ks[:-1], ks[1:]) if (sig[a] > 0) != (sig[b] > 0)]
    while any(math.log(b / a) > rtol for a, b in br):
        mids = [math.sqrt(a * b) for a, b in br]
        for _, k, s in pool.map(growth_job, [(name, k) for k in mids]):
            sig[k] = s
        br = [((a, m) if (sig[a] > 0) != (sig[m] > 0) else (m, b)) if math.log(b / a) > rtol else (a, b)
              for (a, b), m in zip(br, mids)]
    return edges_to_ranges([math.sqrt(a * b) for a, b in br], sig[ks[0]] > 0, 1e3, 1e7)


def fmt_ranges(rr) -> str:
    f = lambda k: f"{k / 1e3:.3g} kN/m" if k < 1e6 else f"{k / 1e6:.3g} MN/m"  # noqa: E731
    return ", ".join(f"{f(a)} – {f(b)}" + (" (end of span)" if b >= 0.999e7 else "") for a, b in rr) or "none"


def grid_ranges(flags: dict[float, bool]) -> list[tuple[float, float]]:
    """Maximal runs of unstable grid points, as (first, last) stiffness."""
    ks = sorted(flags)
    out, start, prev = [], None, None
    for k in ks:
        if not flags[k] and start is None:
            start = k
        if flags[k] and start is not None:
            out.append((start, prev))
            start = None
        prev = k
    if start is not None:
        out.append((start, ks[-1]))
    return out


def amp(r: dict, t0: float, t1: float) -> float:
    """Half the peak-to-peak contact force (detrended) in [t0, t1], N."""
    from scipy.signal import detrend

    w = (r["t"] > t0) & (r["t"] <= t1)
    x = detrend(r["F"][w])
    return 0.5 * float(x.max() - x.min())


def plot_experiment(r: dict, path: Path, title: str, marks: dict[str, float]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fsmm_gym.io import atomic_path

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 5.2), sharex=True)
    a1.plot(r["t"], r["A"][:, 0], lw=0.6)
    a1.set_ylabel("base acceleration X (m/s²)")
    a2.plot(r["t"], r["F"], lw=0.7, label="contact force")
    a2.plot(r["t"], r["target"], "--", lw=0.8, color="gray", label="target force")
    a2.set_ylabel("contact force (N)")
    a2.set_xlabel("time (s)")
    for ax in (a1, a2):
        for label, x in marks.items():
            ax.axvline(x, color="tab:red", lw=0.8, ls=":")
            if ax is a1:
                ax.text(x, ax.get_ylim()[1], " " + label, color="tab:red", fontsize=8, va="top")
        ax.grid(alpha=0.3)
    a2.legend(fontsize=8, loc="lower right")
    fig.suptitle(title, fontsize=10)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png")
    plt.close(fig)


def plot_sweep(flags: dict[str, dict[float, bool]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from fsmm_gym.io import atomic_path

    fig, ax = plt.subplots(figsize=(9, 2.6))
    for i, (name, f) in enumerate(flags.items()):
        ks = sorted(f)
        ax.scatter(ks, [i] * len(ks), c=["tab:green" if f[k] else "tab:red" for k in ks], s=25)
    ax.set_xscale("log")
    ax.set_yticks(range(len(flags)), list(flags), fontsize=8)
    ax.set_xlabel("wall stiffness (N/m)")
    ax.set_title("Rig, sensor noise on, 3-s episodes: stable (green) / unstable (red) by the benchmark metric",
                 fontsize=9)
    ax.grid(alpha=0.3, which="both", axis="x")
    ax.set_ylim(-0.5, len(flags) - 0.5)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png")
    plt.close(fig)


NOTES = """Notes:
  * The noise-off ranges are those of bench/theory_vs_sim.py (the linear theory sampled at 1 kHz
    predicts them to ~1 %); the noise-on ranges use the benchmark's `stable` on 3-s episodes.
  * position_fig4_8 (and robust_position_fig4_9 above ~1.5 MN/m) is flagged unstable with noise
    on up to 1e7 N/m although noise-free it is stable above ~2 MN/m: on such walls one encoder
    count (~4 µm at the tip) is worth ~10-40 N, and the position servo chatters between counts
    (the same ±8.7 N at 4.6 MN/m with sensor_noise_scale = 0, i.e. quantization alone): a
    quantization limit cycle, not a linear instability.
  * The report's Fig 4.5 shows ±2.5 N; here the force-based law on a 30 kN/m wall grows from the
    approach transient (±4 N in the first second) towards a limit cycle bounded by loss of
    contact. Q switched in at 1 s (Fig 4.6) settles it within ~1 s, as in the report."""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="results/experiments/", help="output folder (default results/experiments/)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--k-force", type=float, default=3e4, help="wall stiffness of Figs 4.5-4.7 (N/m)")
    ap.add_argument("--k-position", type=float, default=4e4, help="wall stiffness of Figs 4.8-4.9 (N/m)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    names = [n for pair in PAIRS for n in pair]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        res = list(pool.map(sweep_job, [(n, float(k), st) for st in (False, True) for n in names for k in SWEEP_K]))
        flags: dict[str, dict[float, bool]] = {}
        for n, k, settled, st, _ in res:
            flags.setdefault(n + (" (settled start)" if settled else " (env start)"), {})[k] = st
        clean = {n: noise_free_edges(pool, n) for n in ("force_fig4_5", "position_fig4_8")}
        jobs = {
            "fig4_5": ("force_fig4_5", args.k_force, dict(duration_s=3.0, preload=10.0, target=10.0,
                                                          settled_start=False)),
            "fig4_6": ("robust_force_fig4_6", args.k_force, dict(duration_s=3.0, preload=10.0, target=10.0,
                                                                 settled_start=False)),
            "fig4_7": ("robust_force_fig4_7", args.k_force, dict(duration_s=3.0, step_time_s=1.0, settled_start=False)),
            "fig4_8": ("robust_position_fig4_8", args.k_position,
                       dict(duration_s=8.0, step_time_s=1.0, preload=17.0, target=30.0)),
            "fig4_9": ("robust_position_fig4_9", args.k_position,
                       dict(duration_s=8.0, step_time_s=1.0, preload=17.0, target=30.0)),
        }
        futs = {key: pool.submit(episode, n, k, **kw) for key, (n, k, kw) in jobs.items()}
        runs = {key: f.result() for key, f in futs.items()}
    plot_sweep(flags, out / "stability_sweep.png")
    lines = ["Wall stiffness ranges on the nominal rig (unstable):"]
    for n, f in flags.items():
        lines.append(f"  {n:40s} noise on, benchmark `stable`, grid 6/decade: {fmt_ranges(grid_ranges(f))}")
    for n, rr in clean.items():
        lines.append(f"  {n:40s} noise off, growth of a kick, edges to 2 %:   {fmt_ranges(rr)}")
    kf, kp = args.k_force, args.k_position
    r45, r46, r47, r48, r49 = (runs[k] for k in ("fig4_5", "fig4_6", "fig4_7", "fig4_8", "fig4_9"))
    plot_experiment(r45, out / "fig4_5_force_no_q.png",
                    f"Fig 4.5: force-based, no Q (m_d 50, b_d 439.8, k_d 1974), wall {kf:g} N/m, noise on", {})
    plot_experiment(r46, out / "fig4_6_force_q_at_1s.png",
                    f"Fig 4.6: the same law, Q = (0.01s+1)/(0.1s+1) switched in at 1 s, wall {kf:g} N/m", {"Q on": 1.0})
    plot_experiment(r47, out / "fig4_7_robust_force_step.png",
                    f"Fig 4.7: robust force-based (Q from the start), step 10 → 25 N at 1 s, wall {kf:g} N/m",
                    {"step": 1.0})
    plot_experiment(r48, out / "fig4_8_position_q_at_6_2s.png",
                    f"Fig 4.8: position-based (m_d 25, G_s 560.3s+25148), step 17 → 30 N at 1 s, Q in at 6.2 s, "
                    f"wall {kp:g} N/m", {"step": 1.0, "Q on": 6.2})
    plot_experiment(r49, out / "fig4_9_robust_position_step.png",
                    f"Fig 4.9: robust position-based (Q from the start), step 17 → 30 N at 1 s, wall {kp:g} N/m",
                    {"step": 1.0})
    rows = [
        ("Fig 4.5", r45, f"force ±{amp(r45, 0.5, 1.0):.2f} N in [0.5, 1] s, ±{amp(r45, 2.5, 3.0):.2f} N in [2.5, 3] s"),
        ("Fig 4.6", r46, f"±{amp(r46, 0.5, 1.0):.2f} N before Q (0.5-1 s), ±{amp(r46, 2.5, 3.0):.2f} N in [2.5, 3] s"),
        ("Fig 4.7", r47, f"±{amp(r47, 2.5, 3.0):.2f} N in [2.5, 3] s; final force {np.mean(r47['F'][-200:]):.1f} N"),
        ("Fig 4.8", r48, f"±{amp(r48, 0.5, 1.0):.2f} N before the step, ±{amp(r48, 3.0, 6.2):.2f} N in [3, 6.2] s, "
                         f"±{amp(r48, 7.0, 8.0):.2f} N in [7, 8] s (Q in at 6.2 s)"),
        ("Fig 4.9", r49, f"±{amp(r49, 3.0, 6.2):.2f} N in [3, 6.2] s, ±{amp(r49, 7.0, 8.0):.2f} N in [7, 8] s"),
    ]
    lines.append("Experiments (nominal rig, sensor noise on, seed 0):")
    for label, r, txt in rows:
        m = r["metrics"]
        lines.append(f"  {label}: {r['name']} at {r['k_w']:g} N/m: {txt}; base accel. RMS {m.base_acc_rms_m_s2:.3f} m/s², "
                     f"contact losses {m.contact_losses}, stable (benchmark metric on the last 1 s) = {m.stable}"
                     + (f" {list(m.instability_reasons)}" if m.instability_reasons else ""))
    damped = episode("position_fig4_8", kp, duration_s=8.0, step_time_s=1.0, preload=17.0, target=30.0,
                     wall_damping=None)
    from fsmm_gym.validation import envelope_growth

    sig_d = envelope_growth(damped["t"], damped["F"], 2.5, 7.5)[0]
    sig_0 = envelope_growth(r48["t"], r48["F"], 2.5, 6.0)[0]
    lines.append(f"Wall damping matters: position_fig4_8 (no Q) at {kp:g} N/m after the step, the force envelope changes "
                 f"at {sig_0:+.2f} 1/s in [2.5, 6] s with wall_damping = 0 (a limit cycle bounded by loss of contact, "
                 f"until Q at 6.2 s) but at {sig_d:+.2f} 1/s (it dies out without Q) with the env's nominal 2 % wall "
                 f"damping ratio ({2 * 0.02 * math.sqrt(kp * 3.85):.1f} N·s/m).")
    lines.append(NOTES)
    lines.append(f"PNGs in {out}/ ({time.perf_counter() - t0:.0f} s)")
    text = "\n".join(lines)
    from fsmm_gym.io import atomic_write_text

    atomic_write_text(out / "summary.txt", text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
