"""The gate's oracle on any episodes: each episode run with the candidate tuning best on its twin.

The twin of an episode resets with every parameter of the episode pinned (``reset(options=...)``)
and another seed (other sensor noise): the oracle knows the true wall and base of the episode, not
its noise. Every candidate of a gap config (``configs/gap/grid.yaml``) runs on the twins; per
episode the best by the leaderboard's rule (stable first, then the relative force error:
``gap_stats.select_oracle``) is picked and run on the episode itself. The adaptation-gap gate does
this on its own held-out episodes (``fsmm_gym.evaluation.gap.compute_gap``); ``oracle_records``
does it on a leaderboard's, so that a privileged upper bound sits beside the entries on the same
episodes (``scripts/oracle_rows.py``). Jobs are cached like the gate's (``gap_run.run_jobs``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from fsmm_gym.evaluation.gap_config import GapConfig
from fsmm_gym.evaluation.gap_run import Arm, Job, episode_parameters, pinning_options, run_jobs
from fsmm_gym.evaluation.gap_stats import select_oracle
from fsmm_gym.evaluation.suites import EpisodeSpec

TWIN_SEED = 900_000_000  # twin i of a leaderboard's episodes resets with this seed + i (no suite uses these)


def episode_twins(env_id: str, episodes: Sequence[EpisodeSpec], seed: int = TWIN_SEED) -> tuple[EpisodeSpec, ...]:
    """Episode ``i``'s twin: its parameters pinned (as it draws them with its own env kwargs), seed ``seed + i``."""
    pins = pinning_options(env_id, episode_parameters(env_id, episodes))
    return tuple(EpisodeSpec(ep.suite, "twin", i, seed + i, pin, dict(ep.env_kwargs))
                 for i, (ep, pin) in enumerate(zip(episodes, pins)))


def oracle_records(config: GapConfig, env_id: str, episodes: Sequence[EpisodeSpec], out_dir: str | Path,
                   workers: int = 1, progress: bool = True) -> tuple[list[str], list[dict[str, Any]]]:
    """Per episode, the candidate the oracle picks on its twin and that candidate's record on the episode."""
    arms = {c.name: Arm(c.name, law=dict(c.parameters)) for c in config.candidates}
    twins = episode_twins(env_id, episodes)
    on_twins = run_jobs([Job(env_id, arm, twins) for arm in arms.values()], out_dir, workers, progress,
                        "oracle: candidates on the twins")
    picks = select_oracle(dict(zip(arms, on_twins)))
    jobs = [Job(env_id, arms[name], tuple(ep for ep, p in zip(episodes, picks) if p == name))
            for name in sorted(set(picks))]
    done = run_jobs(jobs, out_dir, workers, progress, "oracle: the picks on the episodes")
    by_episode = {(job.arm.name, ep.key): rec for job, recs in zip(jobs, done) for ep, rec in zip(job.episodes, recs)}
    return picks, [by_episode[p, ep.key] for ep, p in zip(episodes, picks)]
