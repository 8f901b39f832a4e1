"""A member's episodes: the unit of work that every backend of ``fsmm_gym.evaluation.runner`` runs.

A member (an entry's training seed) runs its episodes as one batch on the batched core
(``fsmm_gym.evaluation.rollout``). The local worker processes (``runner``) and the Ray tasks
(``fsmm_gym.evaluation.ray_backend``) both run ``run_member``, after ``init_worker``; this
module sits below both, so that neither backend imports the other.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from fsmm_gym.evaluation.entries import Entry
from fsmm_gym.evaluation.metrics import episode_metrics
from fsmm_gym.evaluation.rollout import lockstep_rollouts
from fsmm_gym.evaluation.suites import EpisodeSpec
from fsmm_gym.evaluation.trace import EpisodeTrace


@dataclass(frozen=True)
class Task:
    """Episodes of one member (training seed) of an entry on a suite's env."""

    entry: Entry
    member: str
    env_id: str
    episodes: tuple[EpisodeSpec, ...]


def run_member(task: Task) -> list[tuple[dict[str, Any], EpisodeTrace]]:
    """Run a member's episodes in lockstep; return one result record and trace per episode.

    The env, the inner controller and the policy (model) are built once for all episodes. The
    envs are registered in a spawned worker too: importing this module imported ``fsmm_gym``.
    """
    entry = task.entry
    env = entry.make_env(task.env_id)
    try:
        policy = entry.make_policy(env, task.member)
    finally:
        env.close()
    results = lockstep_rollouts(task.env_id, entry.env_config(), task.episodes, policy)
    out = []
    for ep, (params, trace) in zip(task.episodes, results):
        record = {"entry": entry.name, "member": task.member, "suite": ep.suite, "env_id": task.env_id,
                  "part": ep.part, "index": ep.index, "seed": ep.seed, "key": ep.key, "params": params,
                  "metrics": episode_metrics(trace).to_dict(), "control_ticks": trace.n_samples}
        out.append((record, trace))
    return out


def init_worker() -> None:
    """Set up a process (or Ray worker) that runs members: one torch thread, if torch is installed."""
    try:
        import torch
    except ModuleNotFoundError:  # baseline entries need no torch (the train extra)
        return
    torch.set_num_threads(1)
