"""The episodes of the adaptation-gap gate: jobs on the lockstep path, worker processes, a job cache.

A job is one arm (a candidate law with a zero residual, or a reference entry) on one env and a
list of episodes, run by ``lockstep_rollouts`` and scored by ``episode_metrics``; it returns one
small record per episode (seed, parameters, ``stable``, ``force_error_rel``, the instability
reasons). Each finished job is written atomically to ``<out>/episodes/<env id>/<arm>-<key>.json``,
keyed on everything that determines it (the arm, the episodes, ``METRICS_VERSION`` and every
source of the package but the gate's analysis-only modules, ``episode_sources_hash``), so an
interrupted ``fsmm gap`` resumes and a rerun with more tasks computes only what is new (any edit of
the simulation, by anyone, recomputes everything). Episodes are independent, so ``workers``
never changes a number.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from concurrent.futures import as_completed
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import gymnasium as gym
from gymnasium.utils import seeding
from tqdm import tqdm

from fsmm_gym.evaluation.suites import EpisodeSpec, stable_hash
from fsmm_gym.io import atomic_write_json, remove_orphaned_temporaries

CACHE_VERSION = 1  # bump when a job's record changes


@dataclass(frozen=True)
class Arm:
    """What acts in a job: a candidate (``law``: the keyword arguments of a ``controller`` — a
    ``configs/baselines`` controller name — with a zero residual) or a reference entry (``entry``: a
    configs/entries name or YAML path)."""

    name: str
    law: Mapping[str, Any] | None = None
    entry: str | None = None
    controller: str = "robust_force_based"


@dataclass(frozen=True)
class Job:
    env_id: str
    arm: Arm
    episodes: tuple[EpisodeSpec, ...]

    def inputs(self) -> dict[str, Any]:
        from fsmm_gym.evaluation.cache import entry_inputs
        from fsmm_gym.evaluation.entries import load_entry
        from fsmm_gym.evaluation.metrics import METRICS_VERSION

        arm = {"law": dict(self.arm.law), "controller": self.arm.controller} if self.arm.law is not None else \
            {"entry": {k: v for k, v in entry_inputs(load_entry(str(self.arm.entry)).for_task(self.env_id)).items()
                       if k != "simulation"}}
        return {"version": CACHE_VERSION, "metrics": METRICS_VERSION, "simulation": episode_sources_hash(),
                "env_id": self.env_id, "arm": arm,
                "episodes": [[e.seed, e.options, e.env_kwargs] for e in self.episodes]}

    def key(self) -> str:
        return stable_hash(self.inputs())

    @property
    def cost(self) -> int:
        """Agent steps at most (for ordering the work, longest first)."""
        return len(self.episodes) * int(gym.spec(self.env_id).max_episode_steps or 1)


# the gate's own modules that only select, count and draw (they never change an episode's record)
ANALYSIS_ONLY = {f"fsmm_gym/evaluation/{m}.py" for m in ("gap", "gap_cli", "gap_config", "gap_oracle", "gap_plot", "gap_stats")}


@lru_cache(maxsize=1)
def episode_sources_hash() -> str:
    """``fsmm_gym.evaluation.cache.simulation_hash`` without ``ANALYSIS_ONLY``: every source that
    can change an episode's record (this module's ``run_job`` among them)."""
    from fsmm_gym.evaluation.cache import simulation_sources

    digest = hashlib.sha256()
    for label, path in simulation_sources():
        if label not in ANALYSIS_ONLY:
            digest.update(label.encode() + b"\0" + hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


def episode_specs(part: str, seed: int, n: int,
                  options: Sequence[Mapping[str, float]] | None = None) -> tuple[EpisodeSpec, ...]:
    """``n`` episodes of a part: episode i resets with ``seed + i`` (and ``options[i]`` where given)."""
    return tuple(EpisodeSpec("gap", part, i, seed + i, dict(options[i]) if options else {}) for i in range(n))


def episode_parameters(env_id: str, episodes: Sequence[EpisodeSpec]) -> list[dict[str, float]]:
    """The parameters each episode draws at reset (``info["params"]``), as ``lockstep_rollouts`` resets it
    (with the episode's own env kwargs)."""
    from fsmm_gym.envs.base import env_class, make_env_core

    cores: dict[str, Any] = {}  # one core per distinct env kwargs
    out = []
    for ep in episodes:
        key = stable_hash(ep.env_kwargs)
        if key not in cores:
            cores[key] = make_env_core(env_class(env_id), 1, ep.env_kwargs)
        out.append(dict(cores[key].reset_slot(0, seeding.np_random(ep.seed)[0], ep.options)))
    return out


def pinning_options(env_id: str, params: Sequence[Mapping[str, float]]) -> list[dict[str, float]]:
    """``reset(options=...)`` that pin every parameter of each episode: its primary parameters
    (the derived ones follow from them; pinning both is refused)."""
    from fsmm_gym.envs.base import env_class, make_env_core

    names = list(make_env_core(env_class(env_id), 1, {}).task.space.ranges)
    return [{k: float(p[k]) for k in names} for p in params]


def run_job(job: Job) -> list[dict[str, Any]]:
    """One record per episode of a job (module docstring)."""
    from fsmm_gym.evaluation.metrics import episode_metrics
    from fsmm_gym.evaluation.policies import ZeroPolicy
    from fsmm_gym.evaluation.rollout import lockstep_rollouts

    if job.arm.law is not None:
        kwargs = {"controller": candidate_law(job.arm.law, job.arm.controller)}
        env = gym.make(job.env_id, **kwargs)
        policy = ZeroPolicy(env.action_space)
    else:
        from fsmm_gym.evaluation.entries import load_entry

        entry = load_entry(str(job.arm.entry)).for_task(job.env_id)
        kwargs = entry.env_config()
        env = entry.make_env(job.env_id)
        policy = entry.make_policy(env, "single")
    env.close()
    out = []
    for ep, (params, trace) in zip(job.episodes, lockstep_rollouts(job.env_id, kwargs, job.episodes, policy)):
        m = episode_metrics(trace)
        out.append({"seed": ep.seed, "params": params, "stable": bool(m.stable), "diverged": bool(m.diverged),
                    "force_error_rel": float(m.force_error_rel), "reasons": list(m.instability_reasons)})
    return out


def candidate_law(parameters: Mapping[str, Any], controller: str = "robust_force_based"):
    """The law of a candidate: ``controller`` (a ``configs/baselines`` controller name) with ``parameters``."""
    from fsmm_gym.baselines.config import CONTROLLER_TYPES

    return CONTROLLER_TYPES[controller](**parameters)


def _cache_path(out: Path, job: Job, key: str) -> Path:
    return out / "episodes" / job.env_id / f"{job.arm.name}-{key}.json"


def _cached(path: Path, key: str, n: int) -> list[dict[str, Any]] | None:
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    ok = isinstance(data, dict) and data.get("key") == key and isinstance(data.get("records"), list)
    return data["records"] if ok and len(data["records"]) == n else None


def _run_and_store(job: Job, path: str, key: str) -> list[dict[str, Any]]:
    records = run_job(job)
    atomic_write_json(path, {"key": key, "env_id": job.env_id, "arm": job.arm.name, "records": records})
    return json.loads(Path(path).read_text())["records"]


def run_jobs(jobs: Sequence[Job], out_dir: str | Path, workers: int = 1, progress: bool = True,
             desc: str = "gap episodes") -> list[list[dict[str, Any]]]:
    """The records of every job, in order; cached jobs are read back, identical jobs run once."""
    from fsmm_gym.batch.core import compile_kernels
    from fsmm_gym.evaluation.members import init_worker
    from fsmm_gym.evaluation.runner import worker_pool

    out = Path(out_dir)
    remove_orphaned_temporaries(out)  # a killed run's half-written files: this run rewrites them
    keys = [job.key() for job in jobs]
    done: dict[str, list[dict[str, Any]]] = {}
    todo: dict[str, tuple[Job, Path]] = {}
    for job, key in zip(jobs, keys):
        path = _cache_path(out, job, key)
        if key in done or key in todo:
            continue
        cached = _cached(path, key, len(job.episodes))
        if cached is not None:
            done[key] = cached
        else:
            todo[key] = (job, path)
    total = sum(len(j.episodes) for j, _ in todo.values())
    bar = tqdm(total=total, desc=desc, unit="ep", disable=not progress, dynamic_ncols=True)
    order = sorted(todo, key=lambda k: -todo[k][0].cost)  # longest first: the pool ends together
    if workers <= 1 or len(order) <= 1:
        init_worker()
        for key in order:
            job, path = todo[key]
            done[key] = _run_and_store(job, str(path), key)
            bar.update(len(job.episodes))
    else:
        compile_kernels()  # once here, so that the workers load the compiled code from the cache
        with worker_pool(workers) as pool:
            futures = {pool.submit(_run_and_store, todo[k][0], str(todo[k][1]), k): k for k in order}
            try:
                for fut in as_completed(futures):
                    key = futures[fut]
                    done[key] = fut.result()
                    bar.update(len(todo[key][0].episodes))
            except BaseException:  # an error or Ctrl-C: start no more jobs (the finished ones stay cached)
                for fut in futures:
                    fut.cancel()
                raise
    bar.close()
    return [done[key] for key in keys]
