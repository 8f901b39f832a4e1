"""Is the force-tracking SAC's gain a feedforward? A fixed law with one, tuned with the rivals' budget (issue 19).

What the variable-impedance SAC learned on ``FSMMForceTracking-v0`` (docs/rivals.md, "Why, by
frequency") is a stiffness that swings with the target: through the set-point spring, a feedforward
of the profile. This script tests the one-line analytical answer to it: the task's tuned law
(``robust_force_tuned``, its per-task base) plus a residual force computed from the observation
every controller gets,

    ΔF = c_static · F*  +  τ_lead · dF*/dt,   dF*/dt ≈ (F*(t + 50 ms) - F*(t)) / 50 ms,

from the observed target and its 50 ms preview (``target_preview``): a static gain correction of the
set-point spring's shortfall and a derivative lead. ``ΔF`` is the env's residual (``residual_scale``
N at full action), which the law amplifies (a steady 1 N raises the contact force by ~18 N with the
tuned law's ``k_d = 100 N/m``), so the grid's gains are small. Its 20 settings (``C_STATIC`` × ``TAU_LEAD_S``)
are ranked by the leaderboard's rule on the gate's 40 training episodes (seeds 300000+, the budget
of every analytical rival), and the choice is run on the task's ``standard`` suite and its 1,000
``stress_screen`` episodes, against the tuned law's committed stress episodes
(``results/rivals/stress/force_tracking/episodes.csv``) for the extra failures.

Usage: ``python scripts/feedforward_rival.py [--out results/rivals/feedforward]`` (a policy file:
``policy: scripts/feedforward_rival.py:make``).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym.errors import InvalidParameterError

ENV_ID = "FSMMForceTracking-v0"
TARGET_INDEX, PREVIEW_INDEX = 8, 9  # the observation's target force and its preview, both / FORCE_SCALE_N
PREVIEW_S = 0.05  # s, fsmm_gym.tasks.force_tracking.PREVIEW_S
RESIDUAL_SCALE_N = 50.0  # N, the residual's full scale: room for the largest feedforward of the grid
# the residual is not a force at the tip: through the tuned law (k_d = 100 N/m) a steady 1 N residual raises the
# contact force by ~18 N on the training episodes' walls, so the grid is in residual newtons
C_STATIC = (-0.001, 0.0, 0.001, 0.002)
TAU_LEAD_S = (0.0, 0.0005, 0.001, 0.0015, 0.002)
ROOT = Path(__file__).resolve().parents[1]


class Feedforward:
    """``ΔF = c_static F* + τ_lead dF*/dt`` as a residual action (module docstring), SB3's batched ``predict``."""

    def __init__(self, env: Any, c_static: float = 0.0, tau_lead_s: float = 0.0) -> None:
        from fsmm_gym.control.observation import FORCE_SCALE_N

        for name, value in (("c_static", c_static), ("tau_lead_s", tau_lead_s)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidParameterError(name, value, "must be a finite number")
        residual = float(env.unwrapped.residual_scale)
        if abs(residual - RESIDUAL_SCALE_N) > 1e-9:
            raise InvalidParameterError("residual_scale", residual, f"the feedforward's scale is {RESIDUAL_SCALE_N} N")
        self.c_static, self.tau_lead_s, self.force_scale = float(c_static), float(tau_lead_s), float(FORCE_SCALE_N)
        self.action_dim = int(env.action_space.shape[0])

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float64)
        batch = obs.reshape(1, -1) if obs.ndim == 1 else obs
        target = batch[:, TARGET_INDEX] * self.force_scale
        rate = (batch[:, PREVIEW_INDEX] * self.force_scale - target) / PREVIEW_S
        action = np.zeros((batch.shape[0], self.action_dim), np.float32)
        action[:, 0] = np.clip((self.c_static * target + self.tau_lead_s * rate) / RESIDUAL_SCALE_N, -1.0, 1.0)
        return (action[0] if obs.ndim == 1 else action), state


def make(env: Any, **kwargs: Any) -> Feedforward:
    """The policy factory of an entry (``policy: scripts/feedforward_rival.py:make``)."""
    return Feedforward(env, **kwargs)


def entry(c_static: float, tau_lead_s: float):
    from fsmm_gym.evaluation.entries import load_entry

    base = load_entry("robust_force_tuned").for_task(ENV_ID)
    return dataclasses.replace(base, name=f"feedforward_c{c_static:g}_tau{tau_lead_s:g}", kind="policy",
                               policy=f"{Path(__file__).resolve()}:make",
                               policy_kwargs={"c_static": c_static, "tau_lead_s": tau_lead_s},
                               env_kwargs={**base.env_kwargs, "residual_scale": RESIDUAL_SCALE_N})


def run(e, episodes) -> list[dict[str, Any]]:
    """Per-episode ``stable``, ``force_error_rel`` and the episode's identity."""
    from fsmm_gym.evaluation.metrics import episode_metrics
    from fsmm_gym.evaluation.rollout import lockstep_rollouts

    env = e.make_env(ENV_ID)
    policy = e.make_policy(env, "single")
    env.close()
    rows = []
    for ep, (_, trace) in zip(episodes, lockstep_rollouts(ENV_ID, e.env_config(), episodes, policy)):
        m = episode_metrics(trace)
        rows.append({"part": ep.part, "index": ep.index, "stable": bool(m.stable), "force_error_rel": m.force_error_rel})
    return rows


def scores(rows: list[dict[str, Any]]) -> dict[str, float]:
    from fsmm_gym.evaluation.aggregate import iqm

    return {"stability_rate": float(np.mean([r["stable"] for r in rows])),
            "iqm_force_error_rel": float(iqm(np.array([r["force_error_rel"] for r in rows])))}


def main(argv: list[str] | None = None) -> int:
    from fsmm_gym.evaluation.aggregate import stratified_bootstrap_ci, iqm, wilson_interval
    from fsmm_gym.evaluation.gap_run import episode_specs
    from fsmm_gym.evaluation.suites import load_suite
    from fsmm_gym.io import atomic_write_json

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "rivals" / "feedforward")
    args = parser.parse_args(argv)
    t0 = time.process_time()
    train = episode_specs("train", 300000, 40)
    trials = []
    for c in C_STATIC:
        for tau in TAU_LEAD_S:
            row = {"c_static": c, "tau_lead_s": tau, **scores(run(entry(c, tau), train))}
            trials.append(row)
            print(f"c_static {c:g} tau_lead {tau:g} s: stability {row['stability_rate']:.3f}, "
                  f"IQM {row['iqm_force_error_rel']:.4f}", file=sys.stderr, flush=True)
    trials.sort(key=lambda r: (-r["stability_rate"], r["iqm_force_error_rel"], r["c_static"], r["tau_lead_s"]))
    best = trials[0]
    chosen = entry(best["c_static"], best["tau_lead_s"])
    out: dict[str, Any] = {"env_id": ENV_ID, "base": "robust_force_tuned (its FSMMForceTracking-v0 law)",
                           "residual_scale_n": RESIDUAL_SCALE_N, "search_episodes": "gap train, seeds 300000-300039",
                           "trials": trials, "chosen": {"c_static": best["c_static"], "tau_lead_s": best["tau_lead_s"]}}
    standard = run(chosen, load_suite("standard", task=ENV_ID).episodes)
    errors = np.array([r["force_error_rel"] for r in standard])
    n_stable = sum(r["stable"] for r in standard)
    out["standard"] = {"episodes": len(standard), "stability_rate": n_stable / len(standard),
                       "stability_ci": wilson_interval(n_stable, len(standard)), "iqm_force_error_rel": float(iqm(errors)),
                       "iqm_ci_unstratified": stratified_bootstrap_ci([errors], iqm)}
    stress = run(chosen, load_suite("stress_screen", task=ENV_ID).episodes)
    with open(ROOT / "results" / "rivals" / "stress" / "force_tracking" / "episodes.csv", newline="") as f:
        tuned = {(r["part"], int(r["index"])): r["stable"] == "True" for r in csv.DictReader(f)
                 if r["entry"] == "robust_force_tuned"}
    failures = [r for r in stress if not r["stable"]]
    out["stress_screen"] = {"episodes": len(stress), "failures": len(failures),
                            "extra_where_the_tuned_law_holds": sum(tuned[(r["part"], r["index"])] for r in failures)}
    out["cpu_minutes"] = (time.process_time() - t0) / 60.0
    atomic_write_json(args.out / "feedforward.json", out)
    print(f"chosen {out['chosen']}: standard {out['standard']}, stress {out['stress_screen']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
