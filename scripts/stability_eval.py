"""Stability check of entries on large suites (issue 12), straight from the lockstep rollouts.

For every suite and entry it runs each member (training seed) on every episode with
``fsmm_gym.evaluation.rollout.lockstep_rollouts``, scores it with ``episode_metrics`` and
reports, over all member-episodes: the stability rate with its Wilson 95% interval, the IQM
of the relative force error with a bootstrap 95% interval (episodes stratified by suite
part), the mean ``constraint_violation_s`` and the number of member-episodes that are
unstable while the reference entry (the robust base) is stable on the same episode. It does
not go through ``fsmm_gym.evaluation.aggregate.summarize_entry``, so walls outside
1e3-1e6 N/m (the stress suite's wide-base part) are accepted.

Usage::

    python scripts/stability_eval.py --suites standard test stress \\
        --entries robust_force_fig4_7 residual_ppo_robust_force --out results/stability

Writes ``<out>/<tag>.json`` (per suite, entry and part) and ``<out>/<tag>.md`` (a table);
per-episode arrays go to ``<out>/cache/`` and are reused by later runs (the "eval s" column
is then the time to read them).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.evaluation.aggregate import iqm, stratified_bootstrap_ci, wilson_interval
from fsmm_gym.evaluation.cache import entry_fingerprint
from fsmm_gym.evaluation.entries import Entry, load_entry, model_path
from fsmm_gym.evaluation.metrics import episode_metrics
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import Suite, load_suite, stable_hash
from fsmm_gym.io import atomic_path, atomic_write_text

BOOTSTRAP_RESAMPLES = 2000  # fewer than the leaderboard's 10,000: thousands of episodes make the CI tight anyway


def cached_member(entry: Entry, member: str, suite: Suite, cache: Path) -> dict[str, np.ndarray]:
    """``run_member``, stored in ``cache`` under what decides its episodes: the leaderboard cache's
    fingerprint of the entry (config, baseline file, model bytes, metrics version, simulation
    sources; ``fsmm_gym.evaluation.cache``), the member and the suite (its env and episodes)."""
    key = stable_hash([entry_fingerprint(entry), member, suite.env_id, suite.to_dict()["hash"]])
    path = cache / f"{suite.name}-{member}-{key}.npz"
    if path.exists():
        with np.load(path) as data:
            return {k: data[k] for k in data.files}
    arrays = run_member(entry, member, suite)
    with atomic_path(path) as tmp, open(tmp, "wb") as fh:
        np.savez(fh, **arrays)
    return arrays


def training_minutes(entry: Entry) -> float | None:
    """Mean training wall time per member in minutes (``meta.json``; an upper bound of its CPU time,
    training runs on one thread), None for an entry without models."""
    walls = [json.loads((model_path(m).parent / "meta.json").read_text())["wall_time_s"] for m in entry.models]
    return float(np.mean(walls)) / 60.0 if walls else None


def run_member(entry: Entry, member: str, suite: Suite) -> dict[str, np.ndarray]:
    """Per-episode arrays (``stable``, ``force_error_rel``, ``cost_s``) of one member on one suite."""
    env = entry.make_env(suite.env_id)
    policy = entry.make_policy(env, member)
    metrics = [episode_metrics(trace) for _, trace in
               lockstep_rollouts(suite.env_id, entry.env_config(), suite.episodes, policy)]
    env.close()
    return {"stable": np.array([m.stable for m in metrics]),
            "force_error_rel": np.array([m.force_error_rel for m in metrics]),
            "cost_s": np.array([m.constraint_violation_s for m in metrics])}


def run_entry(entry: Entry, suite: Suite, cache: Path) -> dict[str, np.ndarray]:
    """Per member-episode arrays (members stacked on axis 0) of one entry on one suite."""
    members = [cached_member(entry, m, suite, cache) for m in entry.members]
    return {k: np.stack([m[k] for m in members]) for k in members[0]}


def summarize(arrays: dict[str, np.ndarray], parts: np.ndarray, reference_stable: np.ndarray | None) -> dict[str, Any]:
    """Stability, IQM, cost and extra instabilities over all member-episodes."""
    stable, err = arrays["stable"], arrays["force_error_rel"]
    n, k = stable.size, int(stable.sum())
    strata = [err[:, parts == p].ravel() for p in np.unique(parts)]
    out = {"n": n, "stable": k, "stability_rate": k / n, "stability_ci": list(wilson_interval(k, n)),
           "iqm_force_error_rel": float(iqm(err.ravel())),
           "iqm_force_error_rel_ci": list(stratified_bootstrap_ci(strata, n_resamples=BOOTSTRAP_RESAMPLES)),
           "mean_cost_s": float(arrays["cost_s"].mean())}
    if reference_stable is not None:
        out["extra_unstable"] = int((~stable & reference_stable[None, :]).sum())
    return out


def evaluate(suite_names: list[str], entry_names: list[str], reference: str, cache: Path) -> dict[str, Any]:
    """``{suite: {entry: {"overall": ..., "parts": {...}, "wall_s": ...}}}``; the reference runs first."""
    results: dict[str, Any] = {}
    names = [reference] + [e for e in entry_names if e != reference]
    for suite_name in suite_names:
        suite = load_suite(suite_name)
        parts = np.array([ep.part for ep in suite.episodes])
        ref_stable = None
        results[suite.name] = {}
        for name in names:
            started, cpu = time.perf_counter(), time.process_time()
            entry = load_entry(name)
            arrays = run_entry(entry, suite, cache)
            if name == reference:
                ref_stable = arrays["stable"].all(axis=0)
            row = {"overall": summarize(arrays, parts, ref_stable),
                   "parts": {p: summarize({k: v[:, parts == p] for k, v in arrays.items()}, parts[parts == p],
                                          ref_stable[parts == p]) for p in np.unique(parts)},
                   "members": list(entry.members), "training_wall_min": training_minutes(entry), "wall_s": time.perf_counter() - started,
                   "cpu_s": time.process_time() - cpu}
            results[suite.name][entry.name] = row
            o = row["overall"]
            print(f"{suite.name:10s} {entry.name:40s} stable {o['stability_rate']:.4f} IQM {o['iqm_force_error_rel']:.4f} "
                  f"extra {o['extra_unstable']} ({row['wall_s']:.0f} s wall, {row['cpu_s']:.0f} s CPU)", flush=True)
    return results


def markdown(results: dict[str, Any]) -> str:
    """One table row per suite and entry (and per stress part)."""
    lines = ["| suite | entry | episodes | stability [95% CI] | IQM rel. force error [95% CI] | mean cost (s) "
             "| extra unstable vs base | training min/seed | eval wall s (CPU s) |", "|---|---|---|---|---|---|---|---|---|"]
    for suite, entries in results.items():
        for name, row in entries.items():
            groups = [("", row["overall"])] + ([(f" / {p}", s) for p, s in row["parts"].items()]
                                               if len(row["parts"]) > 2 else [])
            for label, s in groups:
                lo, hi = s["stability_ci"]
                ilo, ihi = s["iqm_force_error_rel_ci"]
                wall = "" if label else f"{row['wall_s']:.0f} ({row['cpu_s']:.0f})"
                train = "" if label or row["training_wall_min"] is None else f"{row['training_wall_min']:.1f}"
                lines.append(f"| {suite}{label} | {name} | {s['n']} | {s['stability_rate']:.4f} [{lo:.4f}, {hi:.4f}] "
                             f"| {s['iqm_force_error_rel']:.4f} [{ilo:.4f}, {ihi:.4f}] | {s['mean_cost_s']:.4f} "
                             f"| {s['extra_unstable']} | {train} | {wall} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    """Command line: see the module docstring."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suites", nargs="+", default=["standard", "test", "stress"], help="suite names or YAML paths")
    p.add_argument("--entries", nargs="+", required=True, help="entry names or YAML paths")
    p.add_argument("--reference", default="robust_force_fig4_7", help="entry whose stable episodes count extra failures")
    p.add_argument("--out", default="results/stability", help="output folder")
    p.add_argument("--tag", default="stability", help="output file stem")
    args = p.parse_args(argv)
    started = time.perf_counter()
    out = Path(args.out)
    results = evaluate(args.suites, args.entries, args.reference, out / "cache")
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / f"{args.tag}.json", json.dumps(results, indent=1) + "\n")
    atomic_write_text(out / f"{args.tag}.md", markdown(results))
    print(f"wrote {out / args.tag}.json/.md in {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
