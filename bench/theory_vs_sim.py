"""Theory vs simulator: tables (CSV + Markdown) and plots (PNG) of where they agree and why not.

(a) 1-D step responses: the simulated contact force of ``FSMMContact1D-v0`` (noise off, not
    randomized, wall damping 0, start on the wall with zero force, target 10 N then 25 N at
    1 s) against ``forced_response`` of the continuous linear closed loop
    (``fsmm_gym.validation``), at 1, 2 and 10 kHz control rates, and against the
    same loop sampled as the env runs it.
(b) 1-D unstable wall-stiffness ranges in [1e2, 1e7] N/m: continuous theory
    (``unstable_stiffness_ranges(controller.admittance(m, G_b))``), the sampled linear loop
    (1 kHz; exact integration between samples, and the env's semi-implicit Euler at 0.5 ms),
    and the simulator (sweep + bisection on the sign of the growth rate of a kick about the
    contact equilibrium, ``simulated_growth_rate``).
(c) The 2-DOF rig ``FSMMContact-v0``: for each 2-DOF config the critical stiffness of the 1-D
    approximation (``nominal_one_dof_model``: m = M~_xx = 8.75 kg, G_b from 21.70 kg at 7 Hz,
    ζ = 0.02), 1-D variants, the rig linearized about its contact pose (4 DOF: base X, Y and
    both joints; continuous, base locked in Y, sampled), and the simulator (sweep in
    [1e3, 1e7] N/m + bisection). Switched configs are analysed in their steady law (Q in).

Usage: ``python bench/theory_vs_sim.py [--out results/theory/] [--workers 2]``
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

warnings.filterwarnings("ignore", message=".*Unused output.*")

M, M_B, B_B, K_B = 10.0, 15.0, 150.0, 37500.0
SPAN_1D, SPAN_2DOF = (1e2, 1e7), (1e3, 1e7)
PRELOAD, TARGET, STEP_S = 10.0, 25.0, 1.0
CONTROLLERS_1D = ["force_1d", "robust_force_1d", "accel_feedback_1d", "position_1d", "robust_position_1d",
                  "force_md20_1d", "force_fig3_8_1d"]
STEP_CASES = [("force_1d", 2e4), ("robust_force_1d", 2e4), ("accel_feedback_1d", 2e4), ("position_1d", 5e3),
              ("robust_position_1d", 2e4), ("position_1d", 2e4)]
CONFIGS_2DOF = ["force_fig4_5", "robust_force_fig4_6", "robust_force_fig4_7", "accel_feedback_fig4_5",
                "position_fig4_8", "robust_position_fig4_8", "robust_position_fig4_9"]
ENV_1D, ENV_2DOF = "FSMMContact1D-v0", "FSMMContact-v0"
WALL_SEEN_KG = 3.85  # 1/(M~^-1)_xx at the contact pose


# -- controllers and simulation jobs (top level: they run in worker processes) ---------------
def make_controller(name: str, steady: bool = True):
    """A baseline by name; ``steady``: a switched-in Q from t = 0 (the law after the switch)."""
    from fsmm_gym import validation as S
    from fsmm_gym.baselines import load_baseline

    c = S.example_controller(name) if name in S.FINITE_RANGE_EXAMPLES else load_baseline(name)
    if steady and getattr(c, "q_enable_time_s", None):
        c.q_enable_time_s = 0.0
    return c


def sim_job(args: tuple[str, str, float]) -> dict:
    env_id, name, k = args
    from fsmm_gym import validation as S

    g = S.simulated_growth_rate(make_controller(name), k, env_id=env_id)
    sigma = math.inf if g.diverged else g.sigma
    return {"k": k, "sigma": sigma, "omega": g.omega, "lost": g.contact_lost_s, "sat": g.saturation_fraction,
            "diverged": g.diverged}


def step_job(args: tuple[str, float, float, float]) -> dict:
    name, k_w, hz, pdt = args
    import gymnasium as gym

    import fsmm_gym  # noqa: F401
    from fsmm_gym import validation as S

    env = gym.make(ENV_1D, controller=make_controller(name, steady=False), sensor_noise=False, randomize=False,
                   record_trace=True, initial_gap_m=0.0, control_frequency_hz=hz, physics_timestep_s=pdt,
                   agent_frequency_hz=10.0, max_episode_steps=30)
    env.reset(options=dict(wall_stiffness=k_w, wall_damping=0.0, wall_position_offset=0.0, preload_force=PRELOAD,
                           target_force=TARGET))
    F, _ = S.zero_action_force_trace(env)
    env.close()
    t = np.arange(1, len(F) + 1) / hz
    p = S.OneDofContact(m=M, m_b=M_B, b_b=B_B, k_b=K_B, k_w=k_w)
    lin = S.step_response(make_controller(name, steady=False), p, t, PRELOAD, TARGET, STEP_S)["F_c"]
    out = {"name": name, "k_w": k_w, "hz": hz, "t": t, "F": F, "lin": lin}
    if hz == 1000.0:
        import control

        for integ in ("exact", "euler"):
            sys_, x0 = S.sampled_closed_loop(make_controller(name, steady=False), p, 1e-3, pdt, integrator=integ)
            tk = 1e-3 * np.arange(len(F) + 1)
            u = S.target_profile(tk + 1e-9, PRELOAD, TARGET, STEP_S)
            out[integ] = np.asarray(control.forced_response(sys_, T=tk, U=u, X0=x0 * u[0]).outputs)[0][1:]
    return out


# -- helpers -------------------------------------------------------------------------------
def rms(x) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


def fmt_k(k: float) -> str:
    if not math.isfinite(k):
        return "inf"
    return f"{k / 1e3:.3g}k" if k < 1e6 else f"{k / 1e6:.3g}M"


def fmt_ranges(ranges, k_max: float) -> str:
    if not ranges:
        return "none"
    return ", ".join(f"{fmt_k(a)}–{'(' + fmt_k(b) + ')' if b >= k_max * 0.999 else fmt_k(b)}" for a, b in ranges)


def ranges_edges(ranges, k_min: float, k_max: float) -> list[float]:
    return [e for r in ranges for e in r if k_min * 1.001 < e < k_max * 0.999]


def compare_edges(ref: list[float], got: list[float]) -> list[tuple[float, float | None, float | None]]:
    out = []
    for e in ref:
        if got:
            g = min(got, key=lambda x: abs(math.log(x / e)))
            if abs(math.log(g / e)) < math.log(2.0):
                out.append((e, g, g / e - 1.0))
                continue
        out.append((e, None, None))
    return out


def md_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def write_table(out: Path, stem: str, header: list[str], rows: list[list[str]]) -> str:
    import csv

    from fsmm_gym.io import atomic_path

    with atomic_path(out / f"{stem}.csv") as tmp:
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            w.writerows(rows)
    text = md_table(header, rows)
    with atomic_path(out / f"{stem}.md") as tmp:
        tmp.write_text(text)
    return text


def save_fig(fig, path: Path) -> None:
    from fsmm_gym.io import atomic_path

    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png")
    import matplotlib.pyplot as plt

    plt.close(fig)


class SimSweep:
    """Simulated unstable ranges: a grid (4 per decade + points near predicted edges), then
    bisection (in parallel over the brackets) to ``rtol`` on the sign of the growth rate."""

    def __init__(self, pool: ProcessPoolExecutor, rtol: float = 0.01) -> None:
        self.pool, self.rtol = pool, rtol

    def run(self, env_id: str, name: str, span: tuple[float, float], hints: list[float]) -> dict:
        k_min, k_max = span
        grid = set(np.geomspace(k_min, k_max, int(round(4 * math.log10(k_max / k_min))) + 1).tolist())
        for h in hints:
            for f in (0.85, 1.15):
                if k_min < h * f < k_max:
                    grid.add(h * f)
        ks = sorted(grid)
        pts = {r["k"]: r for r in self.pool.map(sim_job, [(env_id, name, k) for k in ks])}
        unstable = lambda r: r["sigma"] > 0.0  # noqa: E731
        brackets = [(ks[i], ks[i + 1]) for i in range(len(ks) - 1) if unstable(pts[ks[i]]) != unstable(pts[ks[i + 1]])]
        while True:
            open_ = [(a, b) for a, b in brackets if math.log(b / a) > self.rtol]
            if not open_:
                break
            mids = [math.sqrt(a * b) for a, b in open_]
            for r in self.pool.map(sim_job, [(env_id, name, k) for k in mids]):
                pts[r["k"]] = r
            new = []
            for a, b in brackets:
                if math.log(b / a) <= self.rtol:
                    new.append((a, b))
                    continue
                m = math.sqrt(a * b)
                new.append((a, m) if unstable(pts[a]) != unstable(pts[m]) else (m, b))
            brackets = new
        edges = [math.sqrt(a * b) for a, b in brackets]
        first = pts[ks[0]]
        from fsmm_gym.validation import edges_to_ranges

        return {"edges": edges, "ranges": edges_to_ranges(edges, unstable(first), k_min, k_max), "points": pts}


# -- (a) step responses ----------------------------------------------------------------------
def step_section(pool, out: Path) -> tuple[str, list[dict]]:
    jobs = [(n, k, hz, pdt) for n, k in STEP_CASES for hz, pdt in ((1000.0, 5e-4), (2000.0, 5e-4), (10000.0, 1e-4))]
    res = list(pool.map(step_job, jobs))
    by = {(r["name"], r["k_w"], r["hz"]): r for r in res}
    rows, plot = [], []
    for n, k in STEP_CASES:
        r1 = by[(n, k, 1000.0)]
        F, lin, t = r1["F"], r1["lin"], r1["t"]
        lost = np.flatnonzero((F <= 0.0) & (t > 0.005))
        t_ok = t[-1] if not lost.size else t[lost[0] - 1]
        win = t <= t_ok

        def rel(r):
            w = r["t"] <= t_ok
            return rms(r["F"][w] - r["lin"][w]) / rms(r["lin"][w])

        post = (t >= STEP_S) & win
        rows.append([n, f"{k:g}", f"{t_ok:.3f}" + (" (contact lost)" if lost.size else ""),
                     f"{rms(F[win] - lin[win]):.4f}", f"{100 * rel(r1):.3f}",
                     f"{rms(F[post] - lin[post]):.4f}" if post.any() else "-",
                     f"{100 * rel(by[(n, k, 2000.0)]):.3f}", f"{100 * rel(by[(n, k, 10000.0)]):.3f}",
                     f"{100 * rms(F[win] - r1['exact'][win]) / rms(r1['exact'][win]):.3f}",
                     f"{100 * rms(F[win] - r1['euler'][win]) / rms(r1['euler'][win]):.4f}",
                     f"{F[t > 0.005].min():.2f}"])
        plot.append(r1)
    header = ["controller", "k_w (N/m)", "compared until (s)", "RMS error (N)", "rel. RMS 1 kHz (%)",
              "RMS after step (N)", "rel. RMS 2 kHz (%)", "rel. RMS 10 kHz (%)", "vs sampled loop, exact (%)",
              "vs sampled loop, Euler (%)", "min force (N)"]
    text = write_table(out, "step_responses", header, rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(plot), 1, figsize=(9, 2.3 * len(plot)), sharex=True)
    for ax, r in zip(axes, plot):
        ax.plot(r["t"], r["F"], lw=1.2, label="simulator (1 kHz)")
        ax.plot(r["t"], r["lin"], "--", lw=1.0, label="linear closed loop (continuous)")
        ax2 = ax.twinx()
        ax2.plot(r["t"], r["F"] - r["lin"], color="tab:red", lw=0.7, alpha=0.7)
        ax2.set_ylabel("error (N)", color="tab:red", fontsize=8)
        ax.set_ylabel("contact force (N)", fontsize=8)
        lost = np.flatnonzero((r["F"] <= 0.0) & (r["t"] > 0.005))
        note = f" (contact lost at {r['t'][lost[0]]:.3f} s: linear only before)" if lost.size else ""
        ax.set_title(f"{r['name']}, k_w = {r['k_w']:g} N/m{note}", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower right")
    axes[-1].set_xlabel("time (s)")
    save_fig(fig, out / "step_responses.png")
    return text, plot


# -- (b) 1-D ranges ---------------------------------------------------------------------------
def theory_1d(name: str) -> dict:
    from fsmm_gym import analysis
    from fsmm_gym import validation as S

    c = make_controller(name)
    G_b = analysis.base_transfer_function(M_B, B_B, K_B)
    plant = lambda k: S.OneDofContact(m=M, m_b=M_B, b_b=B_B, k_b=K_B, k_w=k)  # noqa: E731
    cont = analysis.unstable_stiffness_ranges(c.admittance(M, G_b), *SPAN_1D)
    out = {"continuous": cont}
    for integ in ("exact", "euler"):
        f = lambda k, i=integ: S.growth_rate(c, plant(k), 1e-3, 5e-4, integrator=i)[0] > 0  # noqa: E731
        out[integ] = S.edges_to_ranges(S.stiffness_edges(f, *SPAN_1D), f(SPAN_1D[0]), *SPAN_1D)
    ks = np.geomspace(*SPAN_1D, 151)
    out["curve_k"] = ks
    out["curve_cont"] = np.array([S.growth_rate(c, plant(k), omega_min=5.0)[0] for k in ks])
    out["curve_euler"] = np.array([S.growth_rate(c, plant(k), 1e-3, 5e-4, integrator="euler", omega_min=5.0)[0]
                                   for k in ks])
    out["T"] = c.admittance(M, G_b)
    return out


def ranges_section(pool, sweep: SimSweep, out: Path) -> tuple[str, dict]:
    rows, data = [], {}
    for name in CONTROLLERS_1D:
        th = theory_1d(name)
        hints = sorted(set(ranges_edges(th["continuous"], *SPAN_1D) + ranges_edges(th["euler"], *SPAN_1D)
                           + ranges_edges(th["exact"], *SPAN_1D)))
        sim = sweep.run(ENV_1D, name, SPAN_1D, hints)
        th["sim"] = sim
        data[name] = th
        cont_vs_sim = compare_edges(ranges_edges(th["continuous"], *SPAN_1D), sim["edges"])
        eul_vs_sim = compare_edges(ranges_edges(th["euler"], *SPAN_1D), sim["edges"])
        fmt_cmp = lambda cmp: "; ".join(  # noqa: E731
            f"{fmt_k(e)}→{fmt_k(g)} ({100 * d:+.1f}%)" if g else f"{fmt_k(e)}→none" for e, g, d in cmp) or "-"
        unmatched = [g for g in sim["edges"] if all(x[1] != g for x in cont_vs_sim)]
        rows.append([name, fmt_ranges(th["continuous"], SPAN_1D[1]), fmt_ranges(th["exact"], SPAN_1D[1]),
                     fmt_ranges(th["euler"], SPAN_1D[1]), fmt_ranges(sim["ranges"], SPAN_1D[1]),
                     fmt_cmp(cont_vs_sim), ", ".join(fmt_k(g) for g in unmatched) or "-", fmt_cmp(eul_vs_sim)])
        print(f"  1-D {name}: theory {fmt_ranges(th['continuous'], SPAN_1D[1])}; sim {fmt_ranges(sim['ranges'], SPAN_1D[1])}",
              flush=True)
    header = ["controller", "continuous theory (N/m)", "sampled 1 kHz, exact (N/m)", "sampled 1 kHz, Euler 0.5 ms (N/m)",
              "simulator (N/m)", "continuous edge → sim edge", "sim edges without a continuous edge",
              "sampled (Euler) edge → sim edge"]
    text = write_table(out, "ranges_1d", header, rows)
    plot_growth(data, out / "growth_1d.png", "1-D env: growth rate of the least stable oscillatory mode",
                {"curve_cont": "continuous theory", "curve_euler": "sampled loop (1 kHz, Euler)"})
    plot_ranges(data, out / "stiffness_ranges_1d.png", SPAN_1D, ["continuous", "exact", "euler"],
                "1-D env: unstable wall stiffness")
    plot_nyquist_1d(data, out / "nyquist_1d.png")
    return text, data


# -- (c) the 2-DOF rig ------------------------------------------------------------------------
def theory_2dof(name: str) -> dict:
    from fsmm_gym import analysis
    from fsmm_gym import validation as S
    from fsmm_gym.evaluation.prediction import nominal_one_dof_model

    c = make_controller(name)
    m, G_b = nominal_one_dof_model(ENV_2DOF)
    den = np.asarray(G_b.den[0][0], dtype=float) / float(G_b.num[0][0][-1])  # m_c s² + b s + k
    m_c, b_b, k_b = (float(x) for x in den)
    out = {"m": m, "m_c": m_c, "k_b": k_b, "b_b": b_b}
    out["1d_shipped"] = analysis.unstable_stiffness_ranges(c.admittance(m, G_b), *SPAN_2DOF)
    variants = {"1d_m3.85": (WALL_SEEN_KG, m, m_c), "1d_m3.85_both": (WALL_SEEN_KG, WALL_SEEN_KG, m_c),
                "1d_mb_minus_m": (m, m, m_c - m)}
    for key, (mp, mc, mb) in variants.items():
        f = lambda k, mp=mp, mc=mc, mb=mb: S.growth_rate(c, S.OneDofContact(m=mp, m_b=mb, b_b=b_b, k_b=k_b, k_w=k),  # noqa: E731
                                                         m_nominal=mc)[0] > 0
        out[key] = S.edges_to_ranges(S.stiffness_edges(f, *SPAN_2DOF, n_grid=41), f(SPAN_2DOF[0]), *SPAN_2DOF)
    out["rig"] = analysis.unstable_stiffness_ranges(S.rig_admittance(c, S.RigContact()), *SPAN_2DOF)
    out["rig_y_locked"] = analysis.unstable_stiffness_ranges(
        S.rig_admittance(c, S.RigContact(base_stiffness_y=1e12)), *SPAN_2DOF)
    for integ in ("exact", "euler"):
        f = lambda k, i=integ: S.rig_growth_rate(c, S.RigContact(k_w=k), 1e-3, 5e-4, integrator=i)[0] > 0  # noqa: E731
        out["rig_" + integ] = S.edges_to_ranges(S.stiffness_edges(f, *SPAN_2DOF, n_grid=41), f(SPAN_2DOF[0]), *SPAN_2DOF)
    ks = np.geomspace(*SPAN_2DOF, 121)
    out["curve_k"] = ks
    T1 = c.admittance(m, G_b)
    out["T1"], out["Trig"] = T1, S.rig_admittance(c, S.RigContact())
    out["curve_1d"] = np.array([max(z.real for z in analysis.contact_poles(T1, k) if abs(z.imag) >= 5.0) for k in ks])
    out["curve_rig"] = np.array([S.rig_growth_rate(c, S.RigContact(k_w=k), omega_min=5.0)[0] for k in ks])
    out["curve_rig_euler"] = np.array([S.rig_growth_rate(c, S.RigContact(k_w=k), 1e-3, 5e-4, omega_min=5.0,
                                                         integrator="euler")[0] for k in ks])
    return out


def same_law(a: str, b: str) -> bool:
    ca, cb = make_controller(a), make_controller(b)
    return type(ca) is type(cb) and ca.parameters() == cb.parameters()


def rig_section(pool, sweep: SimSweep, out: Path) -> tuple[str, dict]:
    rows, data, done = [], {}, {}
    for name in CONFIGS_2DOF:
        twin = next((d for d in done if same_law(d, name)), None)
        if twin:
            data[name] = dict(data[twin], twin=twin)
        else:
            th = theory_2dof(name)
            hints = sorted(set(sum((ranges_edges(th[k], *SPAN_2DOF) for k in
                                    ("1d_shipped", "rig", "rig_exact", "rig_euler")), [])))
            th["sim"] = sweep.run(ENV_2DOF, name, SPAN_2DOF, hints)
            data[name] = th
            done[name] = True
        th = data[name]
        crit = lambda r: r[0][0] if r else math.nan  # noqa: E731
        sim_c, pred_c = crit(th["sim"]["ranges"]), crit(th["1d_shipped"])
        d = (pred_c / sim_c - 1.0) if (math.isfinite(sim_c) and math.isfinite(pred_c)
                                      and 0.5 < pred_c / sim_c < 2.0) else math.nan
        rows.append([name + (f" (steady law = that of {th['twin']})" if th.get("twin") else ""),
                     fmt_ranges(th["1d_shipped"], SPAN_2DOF[1]), fmt_ranges(th["1d_m3.85"], SPAN_2DOF[1]),
                     fmt_ranges(th["1d_m3.85_both"], SPAN_2DOF[1]), fmt_ranges(th["1d_mb_minus_m"], SPAN_2DOF[1]),
                     fmt_ranges(th["rig"], SPAN_2DOF[1]), fmt_ranges(th["rig_y_locked"], SPAN_2DOF[1]),
                     fmt_ranges(th["rig_exact"], SPAN_2DOF[1]), fmt_ranges(th["rig_euler"], SPAN_2DOF[1]),
                     fmt_ranges(th["sim"]["ranges"], SPAN_2DOF[1]),
                     f"{fmt_k(pred_c)} vs {fmt_k(sim_c)}" + (f" ({100 * d:+.0f}%)" if math.isfinite(d) else ""),
                     f"{max(p['sat'] for p in th['sim']['points'].values()):.3f}"])
        print(f"  2-DOF {name}: 1-D {fmt_ranges(th['1d_shipped'], SPAN_2DOF[1])}; rig {fmt_ranges(th['rig'], SPAN_2DOF[1])};"
              f" rig Euler {fmt_ranges(th['rig_euler'], SPAN_2DOF[1])}; sim {fmt_ranges(th['sim']['ranges'], SPAN_2DOF[1])}",
              flush=True)
    header = ["config", "1-D approx. (m = 8.75, G_b 21.70 kg)", "1-D, plant m = 3.85 (law 8.75)", "1-D, m = 3.85 both",
              "1-D, m_b = 21.70 − 8.75", "rig linear, continuous", "rig linear, base locked in Y",
              "rig linear, sampled 1 kHz exact", "rig linear, sampled 1 kHz + Euler", "simulator",
              "critical k: 1-D vs sim", "max. actuator saturation fraction in sweep"]
    text = write_table(out, "rig_2dof", header, rows)
    uniq = {n: d for n, d in data.items() if not d.get("twin")}
    plot_growth(uniq, out / "growth_2dof.png", "2-DOF rig: growth rate of the least stable oscillatory mode",
                {"curve_1d": "1-D approximation", "curve_rig": "rig linear, continuous",
                 "curve_rig_euler": "rig linear, sampled (1 kHz, Euler)"})
    plot_ranges(uniq, out / "stiffness_ranges_2dof.png", SPAN_2DOF, ["1d_shipped", "rig", "rig_euler"],
                "2-DOF rig: unstable wall stiffness")
    plot_nyquist_2dof(uniq, out / "nyquist_2dof.png")
    return text, data


def lead_observation(out: Path) -> tuple[str, dict]:
    """force_fig4_5 on the rig with sensor noise on (the lead's ±0.5 N at 1e5), and noise off."""
    import gymnasium as gym

    import fsmm_gym  # noqa: F401
    from fsmm_gym import validation as S

    res, rows = {}, []
    for k in (1e4, 3e4, 1e5, 1e6):
        env = gym.make(ENV_2DOF, controller=make_controller("force_fig4_5"), sensor_noise=True, randomize=False,
                       record_trace=True, max_episode_steps=800)
        env.reset(seed=0, options=dict(wall_stiffness=k))
        F, A = [], []
        while True:
            _, _, term, trunc, info = env.step(np.zeros(2))
            F += info["trace"]["contact_force"]
            A += [a[0] for a in info["trace"]["base_acceleration"]]
            if term or trunc:
                break
        F, A = np.asarray(F), np.asarray(A)
        t = 1e-3 * np.arange(1, len(F) + 1)
        from scipy.signal import detrend

        osc = detrend(F[(t > 2.0) & (t <= 3.0)])
        late = detrend(F[t > 7.0])
        g = S.simulated_growth_rate(make_controller("force_fig4_5"), k, env_id=ENV_2DOF)
        sig_lin = S.rig_growth_rate(make_controller("force_fig4_5"), S.RigContact(k_w=k), 1e-3, 5e-4, omega_min=5.0,
                                    integrator="euler")
        res[k] = {"t": t, "F": F, "A": A, "growth": g}
        sig_cont = S.rig_growth_rate(make_controller("force_fig4_5"), S.RigContact(k_w=k), omega_min=5.0)[0]
        losses = np.flatnonzero(np.diff((F > 0).astype(int)) < 0) + 1
        rows.append([f"{k:g}", f"±{0.5 * (osc.max() - osc.min()):.2f}", f"±{0.5 * (late.max() - late.min()):.2f}",
                     f"{rms(late):.3f}", f"{g.sigma:+.3f}", f"{g.omega:.0f}", f"{sig_lin[0]:+.3f}", f"{sig_cont:+.3f}",
                     str(int(np.sum(t[losses] > 1.0)))])
    header = ["k_w (N/m)", "noise on: force half peak-to-peak in [2, 3] s (N)", "noise on: in [7, 8] s (N)",
              "noise on: RMS in [7, 8] s (N)", "noise off: simulated σ (1/s)", "ω (rad/s)", "rig sampled+Euler σ (1/s)",
              "rig continuous σ (1/s)", "contact losses after 1 s (noise on)"]
    text = write_table(out, "force_fig4_5_rig", header, rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(res), 2, figsize=(11, 2.2 * len(res)), sharex=True)
    for row, (k, r) in zip(axes, res.items()):
        g = r["growth"]
        row[0].plot(r["t"], r["F"], lw=0.7, label="noise on (8 s episode, 1 mm gap, step at 1 s)")
        row[0].plot(g.time, g.contact_force, lw=0.7, label="noise off (ramp, kick at 1 s)")
        row[0].set_ylabel("contact force (N)", fontsize=8)
        row[0].set_title(f"force_fig4_5, k_w = {k:g} N/m: σ_sim = {g.sigma:+.2f} 1/s", fontsize=9)
        row[1].plot(r["t"], r["A"], lw=0.6)
        row[1].plot(g.time, g.base_acceleration[:, 0], lw=0.6)
        row[1].set_ylabel("base accel. X (m/s²)", fontsize=8)
        for ax in row:
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    axes[-1][0].set_xlabel("time (s)")
    axes[-1][1].set_xlabel("time (s)")
    save_fig(fig, out / "envelopes_force_fig4_5_rig.png")
    return text, res


# -- plots ------------------------------------------------------------------------------------
def plot_growth(data: dict, path: Path, title: str, curves: dict[str, str]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(data)
    cols = 2
    fig, axes = plt.subplots((n + 1) // cols, cols, figsize=(12, 2.8 * ((n + 1) // cols)), squeeze=False)
    for ax, (name, d) in zip(axes.flat, data.items()):
        for key, label in curves.items():
            ax.semilogx(d["curve_k"], np.clip(d[key], -15, 15), lw=1.2, label=label)
        pts = sorted(d["sim"]["points"].values(), key=lambda r: r["k"])
        kk = np.array([p["k"] for p in pts])
        ss = np.array([p["sigma"] for p in pts])
        ax.semilogx(kk, np.clip(np.where(np.isfinite(ss), ss, 15), -15, 15), "k.", ms=4, label="simulator")
        ax.axhline(0, color="gray", lw=0.8)
        ax.set_ylim(-12, 12)
        ax.set_title(name, fontsize=9)
        ax.set_ylabel("σ (1/s)", fontsize=8)
        ax.grid(alpha=0.3, which="both")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(title + "\n(clipped at ±12; contact lost right after the kick plotted at the top; far from 0 the fit "
                 "sees the slowest mode in the base acceleration, which may be one the curves omit (ω < 5 rad/s))",
                 fontsize=9)
    fig.subplots_adjust(hspace=0.4)
    for ax in axes[-1]:
        ax.set_xlabel("wall stiffness (N/m)")
    save_fig(fig, path)


def plot_ranges(data: dict, path: Path, span, keys: list[str], title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = {"continuous": "continuous theory", "exact": "sampled, exact", "euler": "sampled + Euler",
              "1d_shipped": "1-D approximation", "rig": "rig linear", "rig_euler": "rig sampled + Euler"}
    fig, ax = plt.subplots(figsize=(10, 0.9 * len(data) + 1))
    colors = ["tab:blue", "tab:orange", "tab:green", "k"]
    y = 0
    ticks = []
    for name, d in data.items():
        series = [(labels[k], d[k]) for k in keys] + [("simulator", d["sim"]["ranges"])]
        for i, (lab, rr) in enumerate(series):
            for a, b in rr:
                ax.plot([a, b], [y + 0.18 * i] * 2, color=colors[i], lw=5, solid_capstyle="butt",
                        label=lab if y == 0 else None)
        ticks.append((y + 0.27, name))
        y += 1
    ax.set_xscale("log")
    ax.set_xlim(*span)
    ax.set_yticks([t for t, _ in ticks], [n for _, n in ticks], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("wall stiffness (N/m)")
    ax.grid(alpha=0.3, which="both", axis="x")
    ax.legend(fontsize=8, loc="lower right")
    ax.set_title(title)
    save_fig(fig, path)


def _nyq(ax, T, label, style="-") -> None:
    from fsmm_gym.analysis import frequency_response

    w = np.geomspace(5, 2000, 4000)
    r = frequency_response(T, w).values
    ax.plot(r.real, r.imag, style, lw=1.0, label=label)


def plot_nyquist_1d(data: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(data)
    fig, axes = plt.subplots((n + 1) // 2, 2, figsize=(12, 3.4 * ((n + 1) // 2)), squeeze=False)
    for ax, (name, d) in zip(axes.flat, data.items()):
        _nyq(ax, d["T"], "T(jω), ω ≥ 5 rad/s")
        edges = ranges_edges(d["continuous"], *SPAN_1D) + [e for e in d["sim"]["edges"]]
        for e in ranges_edges(d["continuous"], *SPAN_1D):
            ax.plot([-1 / e], [0], "o", mfc="none", mec="tab:blue", ms=8)
        for e in d["sim"]["edges"]:
            ax.plot([-1 / e], [0], "kx", ms=7)
        lim = 1.3 / min(edges) if edges else 5e-4
        ax.set_xlim(-lim, lim * 0.3)
        ax.set_ylim(-lim * 0.3, lim * 0.3)
        ax.axhline(0, color="gray", lw=0.6)
        ax.set_title(name, fontsize=9)
        ax.ticklabel_format(style="sci", scilimits=(0, 0))
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle("1-D env: Nyquist plots of T(jω) near the negative real axis (m/N); "
                 "o: −1/k at the theory's edges, x: −1/k at the simulated edges", fontsize=10)
    fig.subplots_adjust(hspace=0.45, wspace=0.25)
    save_fig(fig, path)


def plot_nyquist_2dof(data: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(data)
    fig, axes = plt.subplots((n + 1) // 2, 2, figsize=(12, 3.4 * ((n + 1) // 2)), squeeze=False)
    for ax, (name, d) in zip(axes.flat, data.items()):
        _nyq(ax, d["T1"], "1-D approximation")
        _nyq(ax, d["Trig"], "rig linearized (X_tip/F_w)", "--")
        for e in d["sim"]["edges"]:
            ax.plot([-1 / e], [0], "kx", ms=7)
        lim = 1.3 / min(d["sim"]["edges"] + ranges_edges(d["rig"], *SPAN_2DOF) + ranges_edges(d["1d_shipped"], *SPAN_2DOF)
                        + [1e5])
        ax.set_xlim(-lim, lim * 0.3)
        ax.set_ylim(-lim * 0.3, lim * 0.3)
        ax.axhline(0, color="gray", lw=0.6)
        ax.set_title(name, fontsize=9)
        ax.ticklabel_format(style="sci", scilimits=(0, 0))
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle("2-DOF rig: admittance of the 1-D approximation vs the linearized rig (m/N); "
                 "x: −1/k at the simulated edges", fontsize=10)
    fig.subplots_adjust(hspace=0.45, wspace=0.25)
    save_fig(fig, path)


# -- main ---------------------------------------------------------------------------------------
FINDINGS = """
## How to read this

* "continuous theory": `unstable_stiffness_ranges(controller.admittance(m, G_b))`, report ch. 3.
* "sampled 1 kHz, exact": the same linear loop with the env's sampling (command held over
  1 ms, Tustin filters, backward-difference encoder velocity, accelerometer read 0.5 ms
  late), the plant integrated exactly between samples: the sampled-data theory.
* "sampled 1 kHz, Euler 0.5 ms": as above with the plant integrated as the env does (two
  semi-implicit Euler substeps per tick). This model reproduces the simulator's step
  responses to < 0.1 % RMS and its growth rates to ~0.02 1/s, so what is left between it and
  the simulator (nonlinear kinematics, the quasi-static M~(q), contact loss) is negligible at
  the edges.
* Ranges written "a–(b)" run to the end of the analysed span. Simulated edges are bisected to
  1 %; the simulator counts as unstable at k when a 0.5 N × 5 ms kick about the contact
  equilibrium (target ramped in first, noise off, wall damping 0) grows in the envelope of the
  base acceleration, or when contact is lost right after it.
* In the growth plots, far from σ = 0 the fit sees the slowest mode present in the base
  acceleration, which can be one the curves leave out (ω < 5 rad/s); only the sign near the
  edges matters.

## Where theory and simulator part ways

1. Step responses (1-D) agree to 0.12–0.68 % RMS at 1 kHz; the residual falls to
   0.01–0.07 % at 10 kHz and to < 0.1 % against the sampled + Euler loop, i.e. it is all
   discretization. The one case over 2 % is the position-based law on a 20 kN/m wall, whose
   64 N set-point kick (k_s F*/k_d) makes a millisecond-scale transient (4.8 % until contact
   is lost at 0.12 s, as the linear theory also predicts; 0.5 % at 10 kHz).
2. The lower (critical) edges — oscillations at 40–60 rad/s, where the ~0.25 ms effective
   delay costs under a degree — agree within 2 % (force_1d −0.7 %, position_1d +1.1 %,
   force_md20_1d +0.4 %).
3. Sampling *adds* damping to the stiff-wall contact mode when the force feedback gain
   m/m_d − 1 is < 0 (a delayed negative force feedback acts as a damper whose effect grows
   with the contact frequency √k): it closes the theory's semi-infinite ranges (force_1d at
   0.91 MN/m, position_1d at 2.7 MN/m) and cuts force_md20_1d's upper edge from 129 kN/m to
   100 kN/m (−22 %). The sampled + Euler loop predicts these edges to 1.5 %; the edge moves
   up roughly like 1/T as the period T shrinks.
4. Sampling *removes* damping when that gain is > 0: the report's Fig 3.8 gains
   (m/m_d = 10) get a second unstable range from 11 kN/m up, and the robust laws (Q⁻¹ → τ2/τ1
   = 10 at high frequency makes the gain (m/m_d)·10 − 1 > 0) are unstable above 6.4 MN/m
   (force) and 1.6 MN/m (position), where the continuous theory calls them stable for all k.
   For Fig 3.8 the lower edge also moves (1.73 → 1.50 kN/m, −13 %).
5. accel_feedback_1d's theoretical range (117–141 kN/m) is unstable by at most 0.15 1/s; a
   quarter of a millisecond of delay removes it (the loop sampled at 1 µs still has it): the
   simulator is stable throughout.
6. The semi-implicit Euler integration (0.5 ms) advances the response to a held force by
   about half a substep, cancelling about half of the hold's delay (T/2): the simulator sits
   between the exact-sampled loop and the continuous theory.
"""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default="results/theory/", help="output folder (default results/theory/)")
    ap.add_argument("--workers", type=int, default=2, help="simulation processes (default 2)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        sweep = SimSweep(pool)
        print("(a) step responses", flush=True)
        step_md, _ = step_section(pool, out)
        print(step_md)
        print("(b) 1-D unstable ranges", flush=True)
        ranges_md, _ = ranges_section(pool, sweep, out)
        print(ranges_md)
        print("(c) 2-DOF rig", flush=True)
        rig_md, rig = rig_section(pool, sweep, out)
        print(rig_md)
    lead_md, _ = lead_observation(out)
    print(lead_md)
    from fsmm_gym.io import atomic_write_text

    summary = ["# Theory vs simulator\n", f"Generated by `bench/theory_vs_sim.py` in {time.perf_counter() - t0:.0f} s.\n",
               FINDINGS, "\n## (a) 1-D step responses vs the linear closed loop\n", step_md,
               "\n## (b) 1-D unstable wall-stiffness ranges\n", ranges_md,
               "\n## (c) 2-DOF rig: critical stiffness\n", rig_md, RIG_NOTES,
               "\n### force_fig4_5 on the rig (the lead's observation)\n", lead_md, LEAD_NOTES]
    atomic_write_text(out / "summary.md", "\n".join(summary))
    print(f"wrote {out}/ in {time.perf_counter() - t0:.0f} s")
    return 0


RIG_NOTES = """
Reading the rig table from left to right splits the 1-D prediction's error into its causes
(numbers for force_fig4_5 / position_fig4_8, critical stiffness):

* 1-D approximation (23.6 / 22.1 kN/m) → rig linearized with its base locked in Y
  (23.6 / 29.2 kN/m): the arm's own X dynamics — the inertial coupling between arm and base
  (the links move partly with the base; the 1-D model puts m = M~_xx = 8.75 kg on top of a
  21.70 kg base, counting 8.75 kg twice), and the tip free along the frictionless wall (the
  wall sees 1/(M~⁻¹)_xx = 3.85 kg). No single 1-D mass fits every law: with m = 3.85 kg in the
  plant (law on 8.75 kg) force_fig4_5 becomes 11.1–253 kN/m and position_fig4_8 stable; with
  3.85 kg in both 14.7 and 22.5 kN/m; with the base mass reduced to 21.70 − 8.75 kg 39.4 and
  32.4 kN/m. The 1-D model also predicts unstable ranges the rig does not have
  (accel_feedback_fig4_5 65–155 kN/m, robust_position_fig4_8/9 5.0–12.6 kN/m).
* base locked in Y → full rig (16.7 / 27.4 kN/m): the base's Y mode (7 Hz, ζ = 0.02), coupled
  through M~_xy and the arm–base inertia, lowers the critical stiffness.
* rig linear → sampled → simulator: as in 1-D, the 1 kHz sampling closes the semi-infinite
  ranges (force_fig4_5 at 84 kN/m, position_fig4_8 at 2.0 MN/m), shifts the lower edges by a
  few %, and destabilizes the robust position-based law above 2.8 MN/m. The sampled + Euler
  rig model matches every simulated edge to 1 %.
* Nonlinear kinematics, the quasi-static M~(q) refresh, loss of contact and actuator
  saturation play no part at the edges (the kick is 0.5 N about a 10 N preload and the
  linear model predicts the growth rates); the actuators saturate only deep inside
  position_fig4_8's range (last column). Loss of contact bounds the oscillation inside the
  unstable ranges (a chattering limit cycle instead of divergence).
"""

LEAD_NOTES = """
The noise-on episodes use the env's defaults (1 mm approach gap, 2 % wall damping ratio,
target step at 1 s, 8 s long); the σ columns are noise-free, undamped wall. At 1e5 N/m the rig
decays, but only at 0.43 1/s (ζ ≈ 0.006 at 69 rad/s): the approach and the step leave it
ringing for seconds (±4.2 N in [2, 3] s), and sensor noise keeps it at ±0.4 N afterwards —
the lead's ±0.5 N, not an instability. At 1e6 N/m the contact mode is damped by the sampling
(σ = −1.7 1/s, the least damped mode left is the base's); the same ±0.4 N noise floor. The
continuous theory — 1-D or the linearized rig — calls both unstable (σ = +1.5 and +1.1 1/s)
because it has no sampling delay: the simulated unstable range of force_fig4_5 is
17.9–84 kN/m, the 1-D theory's 23.6 kN/m–∞.
"""


if __name__ == "__main__":
    raise SystemExit(main())
