"""The leaderboard's episode cache: what a cached episode is keyed on, and checked reads.

A cached episode record is valid only for the inputs that produced it. Its entry's
fingerprint (``entry_fingerprint``) covers all of them:

* the entry's config (``Entry.config()``);
* the contents of its baseline config file (``configs/baselines/<name>.yaml`` or a path);
* the source file of a ``kind: policy`` module (found without importing it);
* the bytes of its model files (and of their VecNormalize statistics);
* ``METRICS_VERSION``;
* the source of the simulation and of its evaluation (``simulation_sources()``: every
  module of the package, ``evaluation/metrics.py`` and ``rollout.py`` among them, every
  module of ``baselines/``, the MJCF assets and the randomization configs).

``write_record`` stores the fingerprint inside each record and writes it atomically;
``read_record`` returns a record only if it parses, is complete, and matches the
expected fingerprint and episode identity. A truncated, garbage or foreign file gives a
``CacheRecordWarning`` naming it, and ``None``, so that the episode is recomputed.
"""

from __future__ import annotations

import hashlib
import importlib.util
import json
import warnings
from collections.abc import Mapping
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from fsmm_gym.config import resolve_config
from fsmm_gym.errors import TraceError
from fsmm_gym.evaluation.entries import Entry, model_path
from fsmm_gym.evaluation.metrics import METRICS_VERSION, EpisodeMetrics
from fsmm_gym.evaluation.suites import stable_hash
from fsmm_gym.io import atomic_write_json

MISSING = "missing"  # digest of an input file that does not exist (its episode then fails to run)


class CacheRecordWarning(UserWarning):
    """A cached episode file is unreadable, incomplete or from other inputs; it is recomputed."""


def _file_digest(path: Path | None) -> str:
    if path is None or not path.is_file():
        return MISSING
    return hashlib.sha256(path.read_bytes()).hexdigest()


def baseline_file(name_or_path: str) -> Path:
    """The YAML file of a baseline config, resolved as ``fsmm_gym.baselines.load_baseline`` does."""
    return resolve_config(name_or_path, "baselines")


def policy_file(policy: str) -> Path | None:
    """The source file of a ``"module:factory"`` policy's module (or of a ``"file.py:factory"``
    policy), or None if it is not found.

    The module itself is not imported (its parent packages are).
    """
    module = policy.rpartition(":")[0]
    if module.endswith(".py"):
        return Path(module)
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, ValueError):
        return None
    return Path(spec.origin) if spec is not None and spec.origin not in (None, "built-in", "frozen") else None


def _package_dir(package: str) -> Path:
    return Path(str(resources.files(package)))


def simulation_sources() -> list[tuple[str, Path]]:
    """``(label, path)`` of every file that determines an episode's record, sorted by label.

    Every ``.py`` file of the package and of its baselines (found, not listed: a new module
    or an edited metric counts without a ``METRICS_VERSION`` bump), the MJCF assets and the
    randomization configs. The labels (``fsmm_gym/sim/physics.py``,
    ``fsmm_gym/evaluation/metrics.py``, ``fsmm_gym.baselines/filters.py``, ...) do not depend
    on where the package is installed, so neither does ``simulation_hash()``.
    """
    groups = (("fsmm_gym", "fsmm_gym", "**/*.py"), ("fsmm_gym", "fsmm_gym", "assets/*.xml"),
              ("fsmm_gym.baselines", "fsmm_gym.baselines", "**/*.py"),
              ("fsmm_gym.configs", "fsmm_gym.configs", "randomization/*.yaml"))
    files = {}
    for label, package, pattern in groups:
        root = _package_dir(package)
        for path in root.glob(pattern):
            files[f"{label}/{path.relative_to(root).as_posix()}"] = path
    return sorted(files.items())


@lru_cache(maxsize=1)
def simulation_hash() -> str:
    """SHA-256 over the labels and contents of ``simulation_sources()`` (computed once per process)."""
    digest = hashlib.sha256()
    for label, path in simulation_sources():
        digest.update(label.encode() + b"\0" + hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


def entry_inputs(entry: Entry) -> dict[str, Any]:
    """Everything besides the suite's episode that determines an entry's episodes, as digests."""
    return {
        "config": entry.config(),
        "baseline": _file_digest(baseline_file(entry.baseline)) if entry.baseline is not None else None,
        "policy": _file_digest(policy_file(entry.policy)) if entry.kind == "policy" and entry.policy else None,
        "models": [_file_digest(model_path(m)) for m in entry.models],
        **({"vecnormalize": [_file_digest(model_path(f)) for f in entry.vecnormalize]} if entry.vecnormalize else {}),
        "metrics_version": METRICS_VERSION,
        "simulation": simulation_hash(),
    }


def entry_fingerprint(entry: Entry) -> str:
    """Short hash of ``entry_inputs(entry)``: the cache key of every episode of the entry."""
    return stable_hash(entry_inputs(entry))


def _problem(data: Any, expected: Mapping[str, Any]) -> str | None:
    """Why ``data`` is not a usable record for ``expected``, or None if it is."""
    if not isinstance(data, dict):
        return f"expected a JSON object, got {type(data).__name__}"
    for key, value in expected.items():
        if data.get(key) != value:
            return f"its {key} is {data.get(key)!r}, expected {value!r}"
    if not isinstance(data.get("params"), dict):
        return "no 'params' mapping"
    try:
        EpisodeMetrics.from_dict(data.get("metrics") if isinstance(data.get("metrics"), dict) else {})
    except (TraceError, TypeError) as exc:
        return f"bad 'metrics' ({exc})"
    return None


def read_record(path: str | Path, expected: Mapping[str, Any]) -> dict[str, Any] | None:
    """The cached record in ``path`` if it is complete and its fields equal ``expected``'s.

    Args:
        path: The episode's cache file.
        expected: Fields the record must hold with these values: at least
            ``fingerprint`` (``entry_fingerprint``) and the episode's ``key``.

    Returns:
        The record, or None if the file is absent (silently) or unusable: unreadable,
        not JSON (for example truncated), incomplete, or for other inputs or another
        episode (with a ``CacheRecordWarning`` naming the file).
    """
    path = Path(path)
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        problem = f"unreadable or not JSON ({exc})"
    else:
        problem = _problem(data, expected)
    if problem is None:
        return data
    warnings.warn(f"ignoring cached episode {path}: {problem}; recomputing it", CacheRecordWarning, stacklevel=2)
    return None


def write_record(path: str | Path, record: Mapping[str, Any], fingerprint: str) -> dict[str, Any]:
    """Write ``record`` with its ``fingerprint`` atomically to ``path``; return it as stored (JSON types)."""
    stored = {**record, "fingerprint": fingerprint}
    atomic_write_json(path, stored)
    return json.loads(Path(path).read_text())
