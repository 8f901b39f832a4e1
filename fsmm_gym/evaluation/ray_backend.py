"""Run the leaderboard's members as Ray tasks, on this machine or on a Ray cluster.

``run_jobs`` is the ``backend="ray"`` of ``fsmm_gym.evaluation.runner.evaluate``: each job
(one member's missing episodes) becomes a task of ``_run_member_task``, retried up to
``MAX_RETRIES`` times if its worker process or node dies. Tasks return the episode
records; the driver writes them into the episode cache with the same ``write_record`` as
the process backend, so every output file is the same and an interrupted run resumes.

Workers share no file system with the driver. The inputs that are files reach them
through Ray's object store: the bytes of the member's model and of a baseline config given
as a YAML path are put there by the driver and written into a temporary folder by the task.
The package itself (``fsmm_gym`` with its shipped configs, and the module of a
``kind: policy`` entry) must be installed on every node; a task whose simulation sources
differ from the driver's raises ``ClusterMismatchError``.
"""

from __future__ import annotations

import dataclasses
import logging
import socket
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from fsmm_gym.errors import ClusterMismatchError, ClusterUnreachableError, FSMMError
from fsmm_gym.evaluation.cache import baseline_file, simulation_hash, write_record
from fsmm_gym.evaluation.entries import Entry, model_path
from fsmm_gym.evaluation.members import Task, init_worker, run_member

MAX_RETRIES = 3  # reruns of a task whose worker died (Ray's max_retries; task errors are not retried)
CONNECT_TIMEOUT_S = 5.0  # s to open a TCP connection to --address before Ray is asked to join it

Job = tuple[Task, list[str], str]  # (member's task, its cache files, entry fingerprint), as runner.evaluate builds


def check_address(address: str) -> None:
    """Check that the ``host:port`` of a Ray address accepts TCP connections (``auto`` is left to Ray).

    Ray itself retries an unreachable address for minutes; this fails in seconds.

    Raises:
        ClusterUnreachableError: The address has no port, or nothing answers there.
    """
    if address in ("auto", "local"):
        return
    parts = urlsplit(address if "://" in address else f"//{address}")
    try:
        host, port = parts.hostname, parts.port
    except ValueError as exc:
        raise ClusterUnreachableError(address, f"bad port ({exc})") from None
    if not host or port is None:
        raise ClusterUnreachableError(address, "expected host:port, ray://host:port or auto")
    try:
        socket.create_connection((host, port), timeout=CONNECT_TIMEOUT_S).close()
    except OSError as exc:
        raise ClusterUnreachableError(address, exc.strerror or str(exc)) from None


@contextmanager
def ray_session(address: str | None, workers: int) -> Iterator[None]:
    """Connect to Ray for the block: join ``address``, or start a local Ray with ``workers`` CPUs (its own,
    even where another process runs a Ray on this machine).

    A Ray already initialized in this process is used as it is (and left running; a given
    ``address`` is still checked); one started or joined here is shut down at the end of
    the block.

    Raises:
        MissingExtraError: Ray is not installed (the ``ray`` extra).
        ClusterUnreachableError: ``address`` cannot be reached or joined.
    """
    from fsmm_gym.preflight import require_extra

    require_extra("ray", "--backend ray", ("ray",))
    import ray

    if address is not None:
        check_address(address)
    if ray.is_initialized():
        yield
        return
    if address is None:
        # "local": a Ray of its own, not the latest one another process started on this machine (ray.init's
        # default would join that one, and refuse num_cpus there)
        ray.init(address="local", num_cpus=max(1, workers), include_dashboard=False, logging_level=logging.WARNING)
    else:
        try:
            ray.init(address=address, logging_level=logging.WARNING)
        except (ConnectionError, RuntimeError, TimeoutError) as exc:
            raise ClusterUnreachableError(address, str(exc).splitlines()[0]) from None
    try:
        yield
    finally:
        ray.shutdown()


def _materialize(entry: Entry, files: dict[str, bytes], folder: Path) -> Entry:
    """``entry`` with its shipped files (``_shipped_files``) written under ``folder`` and pointed at."""
    changes: dict[str, Any] = {}
    if "baseline" in files:
        path = folder / "baseline" / Path(str(entry.baseline)).name
        path.parent.mkdir(parents=True)
        path.write_bytes(files["baseline"])
        changes["baseline"] = str(path)
    if entry.models:
        models = []
        for i, model in enumerate(entry.models):
            path = folder / "models" / str(i) / Path(model).name
            path.parent.mkdir(parents=True)
            path.write_bytes(files[f"model{i}"])
            models.append(str(path))
        changes["models"] = tuple(models)
    return dataclasses.replace(entry, **changes)


def _run_member_task(task: Task, files: dict[str, bytes]) -> tuple[str, str, list[dict[str, Any]]]:
    """Body of the Ray task: the member's records, with the worker's node and simulation hash."""
    import ray

    init_worker()
    index = task.entry.members.index(task.member)
    with tempfile.TemporaryDirectory(prefix="fsmm-member-") as tmp:
        entry = _materialize(task.entry, files, Path(tmp))  # its member labels are the folders' names
        results = run_member(Task(entry, entry.members[index], task.env_id, task.episodes))
    records = [{**record, "member": task.member} for record, _ in results]
    return ray.util.get_node_ip_address(), simulation_hash(), records


def _shipped_files(entry: Entry, member: str) -> dict[str, bytes]:
    """The files a worker needs for ``member``: a baseline given as a YAML path, the member's model."""
    files = {}
    if entry.baseline is not None and Path(entry.baseline).suffix in (".yaml", ".yml"):
        files["baseline"] = baseline_file(entry.baseline).read_bytes()
    for i, model in enumerate(entry.models):  # other members' models are replaced by nothing
        files[f"model{i}"] = model_path(model).read_bytes() if entry.members[i] == member else b""
    return files


def run_jobs(jobs: list[Job], workers: int, address: str | None = None) -> Iterator[tuple[list[str], list[dict[str, Any]]]]:
    """Run ``jobs`` as Ray tasks; yield each job's cache files and stored records as it finishes.

    Args:
        jobs: ``(task, cache files, fingerprint)`` per member, as ``runner.evaluate`` makes them.
        workers: CPUs of the local Ray started when none runs and ``address`` is None.
        address: Ray cluster to join (``ray start --head`` prints it); None: local.

    Raises:
        ClusterMismatchError: A worker's simulation sources differ from the driver's.
        FSMMError: The error a task raised (a model that does not fit, ...).
    """
    if not jobs:
        return
    with ray_session(address, workers):
        import ray

        remote = ray.remote(num_cpus=1, max_retries=MAX_RETRIES)(_run_member_task)
        pending = {remote.remote(task, ray.put(_shipped_files(task.entry, task.member))): (paths, fingerprint)
                   for task, paths, fingerprint in jobs}
        expected = simulation_hash()
        try:
            while pending:
                (ref,), _ = ray.wait(list(pending), num_returns=1)
                paths, fingerprint = pending.pop(ref)
                try:
                    node, got, records = ray.get(ref)
                except ray.exceptions.RayTaskError as exc:
                    if isinstance(exc.cause, FSMMError):
                        raise exc.cause from None
                    raise
                if got != expected:
                    raise ClusterMismatchError(node, expected, got)
                yield paths, [write_record(p, r, fingerprint) for p, r in zip(paths, records)]
        finally:
            for ref in pending:
                ray.cancel(ref, force=True)
