"""Run entries on a suite, one episode at a time, with a resumable on-disk cache.

Each finished episode is written atomically to
``<out>/episodes/<suite>/<entry>-<fingerprint>/<member>/<episode key>.json``; a later run
with the same suite and entries reads those files instead of recomputing them, so an
interrupted run resumes and a finished one can be extended. The fingerprint covers every
input of the entry's episodes and each file is checked before it is used
(``fsmm_gym.evaluation.cache``). Episodes are independent
(each resets the env with its own seed; policies act deterministically), so the numbers
do not depend on the number of worker processes.
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from fsmm_gym.evaluation.cache import entry_fingerprint, read_record, write_record
from fsmm_gym.evaluation.entries import Entry
from fsmm_gym.evaluation.metrics import episode_metrics
from fsmm_gym.evaluation.suites import EpisodeSpec, Suite
from fsmm_gym.evaluation.trace import EpisodeTrace


@dataclass(frozen=True)
class Task:
    entry: Entry
    member: str
    env_id: str
    episode: EpisodeSpec


def rollout(env, policy, episode: EpisodeSpec) -> tuple[dict[str, float], EpisodeTrace]:
    """Run ``policy.predict`` (deterministic) on ``env`` for one episode; return params and trace.

    The env must have been made with ``record_trace=True``.
    """
    obs, info = env.reset(seed=episode.seed, options=episode.options)
    infos, state, episode_start, done = [], None, np.ones((1,), dtype=bool), False
    while not done:
        action, state = policy.predict(obs, state=state, episode_start=episode_start, deterministic=True)
        obs, _, terminated, truncated, step_info = env.step(action)
        infos.append(step_info)
        episode_start = np.zeros((1,), dtype=bool)
        done = terminated or truncated
    unwrapped = env.unwrapped
    return info["params"], EpisodeTrace.from_step_infos(infos, unwrapped.control_dt, unwrapped.force_step_time_s)


def run_episode(task: Task) -> tuple[dict[str, Any], EpisodeTrace]:
    """Run one episode of an entry; return its result record and its trace."""
    import fsmm_gym  # noqa: F401  (registers the envs in spawned workers)

    ep = task.episode
    env = task.entry.make_env(task.env_id, ep.env_kwargs, record_trace=True)
    params, trace = rollout(env, task.entry.make_policy(env, task.member), ep)
    env.close()
    record = {"entry": task.entry.name, "member": task.member, "suite": ep.suite, "part": ep.part,
              "index": ep.index, "seed": ep.seed, "key": ep.key, "params": params,
              "metrics": episode_metrics(trace).to_dict()}
    return record, trace


def _run_and_store(task: Task, path: str, fingerprint: str) -> dict[str, Any]:
    record, _ = run_episode(task)
    return write_record(path, record, fingerprint)


def _init_worker() -> None:
    import torch

    torch.set_num_threads(1)


def evaluate(entries: list[Entry], suite: Suite, out_dir: str | Path, workers: int = 1,
             progress: bool = True) -> list[dict[str, Any]]:
    """All episode records of ``entries`` on ``suite``, computing only the missing ones."""
    out = Path(out_dir) / "episodes" / suite.name
    tasks: list[tuple[Task, Path]] = []
    fingerprints = {entry.name: entry_fingerprint(entry) for entry in entries}
    for entry in entries:
        folder = out / f"{entry.name}-{fingerprints[entry.name]}"
        for member in entry.members:
            for ep in suite.episodes:
                tasks.append((Task(entry, member, suite.env_id, ep), folder / member / f"{ep.key}.json"))
    records: dict[Path, dict[str, Any]] = {}
    todo = []
    for task, path in tasks:
        expected = {"fingerprint": fingerprints[task.entry.name], "entry": task.entry.name, "member": task.member,
                    "suite": task.episode.suite, "key": task.episode.key}
        cached = read_record(path, expected)
        if cached is not None:
            records[path] = cached
        else:
            todo.append((task, path))
    bar = tqdm(total=len(tasks), initial=len(records), desc=f"{suite.name} episodes", disable=not progress,
               unit="ep", dynamic_ncols=True)
    if workers <= 1 or len(todo) <= 1:
        _init_worker()
        for task, path in todo:
            records[path] = _run_and_store(task, str(path), fingerprints[task.entry.name])
            bar.update()
    else:
        with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"),
                                 initializer=_init_worker) as pool:
            futures = {pool.submit(_run_and_store, task, str(path), fingerprints[task.entry.name]): path
                       for task, path in todo}
            for fut in as_completed(futures):
                records[futures[fut]] = fut.result()
                bar.update()
    bar.close()
    return [records[path] for _, path in tasks]


def default_workers() -> int:
    return max(1, min(os.cpu_count() or 1, 8))
