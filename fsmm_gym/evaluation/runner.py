"""Run entries on a suite, each member's episodes in lockstep, with a resumable on-disk cache.

A member (an entry's training seed) runs all its missing episodes as one batch on the batched
core (``fsmm_gym.evaluation.rollout``): env, controller and model are built once, and the
policy predicts once per agent step for the whole batch; worker processes take members.

Each finished episode is written atomically to
``<out>/episodes/<suite>/<env id>/<entry>-<fingerprint>/<member>/<episode key>.json`` (a
suite of the same name on another env keeps its own records); a later run
with the same suite and entries reads those files instead of recomputing them, so an
interrupted run resumes and a finished one can be extended. The fingerprint covers every
input of the entry's episodes and each file is checked before it is used
(``fsmm_gym.evaluation.cache``). Episodes are independent
(each resets the env with its own seed; policies act deterministically), so the numbers
do not depend on the number of worker processes.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from contextlib import ExitStack
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from tqdm import tqdm

from fsmm_gym.batch.core import compile_kernels
from fsmm_gym.errors import UnknownParameterError
from fsmm_gym.evaluation.cache import entry_fingerprint, read_record, write_record
from fsmm_gym.evaluation.entries import Entry
from fsmm_gym.evaluation.members import Task, init_worker, run_member
from fsmm_gym.evaluation.suites import EpisodeSpec, Suite
from fsmm_gym.evaluation.trace import EpisodeTrace
from fsmm_gym.evaluation.work import RunWork


def run_episode(entry: Entry, member: str, env_id: str, episode: EpisodeSpec) -> tuple[dict[str, Any], EpisodeTrace]:
    """One episode of a member (its record and trace), through the same lockstep path."""
    return run_member(Task(entry, member, env_id, (episode,)))[0]


def _run_and_store(task: Task, paths: list[str], fingerprint: str) -> list[dict[str, Any]]:
    return [write_record(path, record, fingerprint) for path, (record, _) in zip(paths, run_member(task))]


PARENT_POLL_S = 1.0  # how often a worker process checks that the process that started it lives
_PR_SET_PDEATHSIG = 1  # prctl option (linux/prctl.h)


def _exit_with_parent(parent_pid: int) -> None:
    """End this worker process when ``parent_pid``, the process that started it, dies.

    A worker of a killed (``kill -9``) leaderboard would otherwise wait on its task pipe
    forever. On Linux the kernel kills the worker at once (``PR_SET_PDEATHSIG``); on every
    platform a daemon thread also checks every ``PARENT_POLL_S`` seconds whether the worker has
    been handed to another parent, and exits if so (the kernel's signal is tied to the thread
    that started the worker, and is missing where there is no ``prctl``).
    """
    if sys.platform.startswith("linux"):
        try:
            ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):  # no libc to call: the thread below does it alone
            pass

    def watch() -> None:  # also catches a parent that died before the signal was asked for
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)
        os._exit(1)

    threading.Thread(target=watch, name="fsmm-parent-watch", daemon=True).start()


def _init_pool_worker(parent_pid: int) -> None:
    """Initializer of a worker process of ``worker_pool``."""
    _exit_with_parent(parent_pid)
    init_worker()


def worker_pool(workers: int) -> ProcessPoolExecutor:
    """Spawned worker processes for members, each ending by itself if this process dies."""
    return ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"), initializer=_init_pool_worker,
                               initargs=(os.getpid(),))


POOL_PIECE_EPISODES = 128  # episodes of one member per pool task at most


def even_pieces(items: list, most: int) -> list[list]:
    """``items`` cut, in order, into the fewest pieces of at most ``most``, whose sizes differ by one at most."""
    k = max(1, -(-len(items) // most))
    bounds = [len(items) * j // k for j in range(k + 1)]
    return [items[a:b] for a, b in zip(bounds, bounds[1:])]


BACKENDS = ("process", "ray")  # how evaluate runs the members: local worker processes, or Ray tasks


def evaluate(entries: list[Entry], suite: Suite, out_dir: str | Path, workers: int = 1,
             progress: bool = True, backend: str = "process", address: str | None = None,
             work: RunWork | None = None, after_jobs: Callable[[Executor], None] | None = None) -> list[dict[str, Any]]:
    """All episode records of ``entries`` on ``suite``, computing only the missing ones (counted into
    ``work``, with the evaluation's wall time, where given). ``after_jobs`` is called with the pool of
    worker processes, where one ran the episodes, once they are all done and before it shuts down
    (not counted in the evaluation's wall time).

    ``backend="ray"`` runs the members as Ray tasks (``fsmm_gym.evaluation.ray_backend``) on
    the cluster at ``address``, or on a local Ray with ``workers`` CPUs; the records and
    cache files are the same as with ``"process"``.
    """
    if backend not in BACKENDS:
        raise UnknownParameterError(backend, BACKENDS, where="backend")
    started = time.perf_counter()
    work = RunWork() if work is None else work
    out = Path(out_dir) / "episodes" / suite.name / suite.env_id
    tasks: list[tuple[Task, Path]] = []
    fingerprints = {entry.name: entry_fingerprint(entry) for entry in entries}
    for entry in entries:
        folder = out / f"{entry.name}-{fingerprints[entry.name]}"
        for member in entry.members:
            for ep in suite.episodes:
                tasks.append((Task(entry, member, suite.env_id, (ep,)), folder / member / f"{ep.key}.json"))
    records: dict[Path, dict[str, Any]] = {}
    todo: dict[tuple[str, str], list[tuple[Task, Path]]] = {}
    for task, path in tasks:
        (ep,) = task.episodes
        expected = {"fingerprint": fingerprints[task.entry.name], "entry": task.entry.name, "member": task.member,
                    "suite": ep.suite, "env_id": suite.env_id, "key": ep.key}
        cached = read_record(path, expected)
        if cached is not None:
            records[path] = cached
        else:
            todo.setdefault((task.entry.name, task.member), []).append((task, path))
    # a member's missing episodes in pieces of at most POOL_PIECE_EPISODES, the longest first, so that the
    # workers end together (every piece builds its policy once; its cores reuse the worker's physics slots)
    pieces = sorted((p for items in todo.values() for p in even_pieces(items, POOL_PIECE_EPISODES)), key=len, reverse=True)
    jobs = [(Task(items[0][0].entry, items[0][0].member, suite.env_id, tuple(t.episodes[0] for t, _ in items)),
             [str(p) for _, p in items], fingerprints[items[0][0].entry.name]) for items in pieces]
    bar = tqdm(total=len(tasks), initial=len(records), desc=f"{suite.name} episodes", disable=not progress,
               unit="ep", dynamic_ncols=True)
    with ExitStack() as stack:  # a worker pool, where one runs the jobs, stays up for after_jobs
        pool = None
        if backend == "ray":
            from fsmm_gym.evaluation.ray_backend import run_jobs  # the optional extra [ray]

            compile_kernels()  # local Ray workers then load the compiled code from the cache
            for paths, stored in run_jobs(jobs, workers, address):
                for path, record in zip(paths, stored):
                    records[Path(path)] = record
                work.add(stored)
                bar.update(len(paths))
        elif workers <= 1 or len(jobs) <= 1:
            init_worker()
            for job in jobs:
                stored = _run_and_store(*job)
                for path, record in zip(job[1], stored):
                    records[Path(path)] = record
                work.add(stored)
                bar.update(len(job[1]))
        else:
            compile_kernels()  # once here, so that the workers load the compiled code from the cache
            pool = stack.enter_context(worker_pool(workers))
            futures = {pool.submit(_run_and_store, *job): job for job in jobs}
            for fut in as_completed(futures):
                stored = fut.result()
                for path, record in zip(futures[fut][1], stored):
                    records[Path(path)] = record
                work.add(stored)
                bar.update(len(futures[fut][1]))
        bar.close()
        work.episodes_wall_s += time.perf_counter() - started
        if after_jobs is not None and pool is not None:
            after_jobs(pool)
    return [records[path] for _, path in tasks]

def default_workers() -> int:
    return max(1, min(os.cpu_count() or 1, 8))
