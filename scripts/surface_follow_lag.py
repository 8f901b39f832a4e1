"""How far the robust force-based law lags the set-point's slide on FSMMSurfaceFollow-v0 (docs/gap.md).

For k_d in {10, 100, 1974} N/m at the report's and twice its bandwidth (tau1 = 0.01 s, tau2 = 0.1 s),
the law alone (zero residual) on the gate's first 20 evaluation seeds: stability rate, median
force_error_rel, and the RMS of the tangential error (the tip's move along the wall minus the
set-point's offset) over the force-error window, median and worst, mm. Usage:
``python scripts/surface_follow_lag.py [--episodes 20]``.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import fsmm_gym  # noqa: F401
from fsmm_gym.baselines import RobustForceBasedImpedance
from fsmm_gym.evaluation.metrics import FORCE_ERROR_DELAY_S, episode_metrics
from fsmm_gym.evaluation.policies import ZeroPolicy
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import EpisodeSpec

ENV_ID = "FSMMSurfaceFollow-v0"
EVAL_SEED = 400000  # configs/gap/grid.yaml's protocol.eval_seed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=20)
    args = parser.parse_args()
    episodes = [EpisodeSpec("lag", "eval", i, EVAL_SEED + i) for i in range(args.episodes)]
    env = gym.make(ENV_ID)
    policy = ZeroPolicy(env.action_space)
    env.close()
    print("| k_d N/m | m_d kg | b_d N·s/m | stable | median force_error_rel | tangential RMS mm: median | worst |")
    print("|---|---|---|---|---|---|---|")
    for k_d in (10.0, 100.0, 1974.0):
        for m_d, b_d in ((50.0, 439.8), (12.5, 219.9)):
            law = RobustForceBasedImpedance(m_d=m_d, b_d=b_d, k_d=k_d, tau1=0.01, tau2=0.1)
            stable, error, lag = [], [], []
            for _, trace in lockstep_rollouts(ENV_ID, {"controller": law}, episodes, policy):
                metrics = episode_metrics(trace)
                window = trace.since(trace.step_time_s + FORCE_ERROR_DELAY_S)
                stable.append(metrics.stable)
                error.append(metrics.force_error_rel)
                lag.append(float(np.sqrt(np.mean(trace.tangential_error_m[window] ** 2))))
            print(f"| {k_d:g} | {m_d:g} | {b_d:g} | {np.mean(stable):.2f} | {np.median(error):.4f} | "
                  f"{1e3 * np.median(lag):.1f} | {1e3 * np.max(lag):.1f} |")


if __name__ == "__main__":
    main()
