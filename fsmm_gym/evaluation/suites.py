"""Named evaluation suites with fixed seeds (``configs/suites/*.yaml``), one set per task.

``FSMMContact-v0``'s suites are ``configs/suites/<suite>.yaml``; every other task of the suite
(``task_ids``: ``fsmm_gym.identity.TASK_ENV_IDS``) has its own in ``configs/suites/<slug>/``,
``slug`` the snake case of its id without ``FSMM`` and version (``task_slug``:
``force_tracking``, ``contact_acquisition``, ...). ``load_suite("standard", task="force_tracking")``
and ``load_suite("force_tracking/standard")`` read the same file.

A suite is a list of parts; each part expands to episodes, each with its own reset seed
and pinned options, so that every episode is reproducible on its own (and the results do
not depend on how episodes are spread over worker processes).

YAML layout::

    name: standard
    env_id: FSMMContact-v0
    description: ...
    parts:
      randomized: {episodes: 200, seed: 10000}
      stiffness_sweep:
        seed: 20000
        env_kwargs: {randomize: false}
        sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 13}}   # log-spaced

Episode ``i`` of a part resets with ``seed = part.seed + i``. A suite holds at most
``MAX_SUITE_EPISODES`` (100 000) episodes over all its parts (``episodes`` and sweep ``num``
summed; the largest shipped suite, ``stress``, has 4000): a larger one is refused when it is
loaded, before its episodes are listed.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fsmm_gym import identity
from fsmm_gym.config import check_keys, check_name, config_path, is_config_name, load_yaml, resolve_config
from fsmm_gym.errors import ConfigFileError, UnknownParameterError

_SUITE_KEYS = {"name", "env_id", "description", "parts"}
_PART_KEYS = {"episodes", "seed", "env_kwargs", "options", "sweep"}
_SWEEP_KEYS = {"start", "stop", "num"}
MAX_SUITE_EPISODES = 100_000
BASE_TASK = "FSMMContact-v0"  # the first task; its suites are the top-level configs/suites/*.yaml
# The tasks the adaptation-gap gate admitted (results/gap/gap.md, docs/gap.md): the suite board ranks
# on these; tests/test_suite_board.py checks them against the committed verdicts.
GATED_TASKS = ("FSMMForceTracking-v0", "FSMMLayeredWall-v0", "FSMMDegradedSensing-v0")


def stable_hash(obj: Any) -> str:
    """Short SHA-256 of the canonical JSON form of ``obj``."""
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:12]


@dataclass(frozen=True)
class EpisodeSpec:
    """One evaluation episode: where it belongs and how to reset it."""

    suite: str
    part: str
    index: int
    seed: int
    options: dict[str, float] = field(default_factory=dict)
    env_kwargs: dict[str, Any] = field(default_factory=dict)

    @property
    def key(self) -> str:
        return f"{self.part}-{self.index:04d}-{stable_hash([self.seed, self.options, self.env_kwargs])}"


@dataclass(frozen=True)
class Suite:
    name: str
    env_id: str
    description: str
    episodes: tuple[EpisodeSpec, ...]
    source: str

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "env_id": self.env_id, "description": self.description,
                "source": self.source, "n_episodes": len(self.episodes),
                "hash": stable_hash([e.__dict__ for e in self.episodes])}


def _integer(value: Any, low: int, path: str, field: str) -> int:
    """``value`` if it is an int >= ``low`` (not a bool, which YAML's ``true`` gives), else ConfigFileError."""
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ConfigFileError(path, field, f"must be an integer >= {low}, got {value!r}")
    return value


def _count(value: Any, already: int, path: str, field: str) -> int:
    """``value`` as a part's episode count (an int >= 1) that keeps the suite within ``MAX_SUITE_EPISODES``."""
    n = _integer(value, 1, path, field)
    if already + n > MAX_SUITE_EPISODES:
        raise ConfigFileError(path, field, f"{n} episodes would make the suite hold {already + n}, over the cap of "
                                           f"{MAX_SUITE_EPISODES} episodes per suite")
    return n


def _mapping(spec: dict[str, Any], key: str, path: str, field: str) -> dict[str, Any]:
    """``spec[key]`` as a dict with string keys (absent or null: empty), else ConfigFileError."""
    value = spec.get(key) or {}
    if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
        raise ConfigFileError(path, field, f"expected a mapping with names as keys, got {value!r}")
    return dict(value)


def _positive(grid: dict[str, Any], key: str, path: str, field: str) -> float:
    """``grid[key]`` as a finite float > 0 (a log-spaced sweep end), else ConfigFileError."""
    value = grid.get(key)
    try:
        x = float(value) if not isinstance(value, bool) else math.nan
    except (TypeError, ValueError, OverflowError):
        x = math.nan
    if not (math.isfinite(x) and x > 0):
        raise ConfigFileError(path, f"{field}.{key}", f"must be a finite number > 0 (log-spaced), got {value!r}")
    return x


def _expand_part(suite: str, part: str, spec: dict[str, Any], path: str, already: int) -> list[EpisodeSpec]:
    """The episodes of one part, after the ``already`` listed of the suite's earlier parts."""
    check_name(part, path, f"parts.{part}")  # part names go into the episodes' file names
    check_keys(spec, _PART_KEYS, path, where=f"parts.{part}")
    if "seed" not in spec:
        raise ConfigFileError(path, f"parts.{part}.seed", "an integer seed is required")
    seed = _integer(spec["seed"], 0, path, f"parts.{part}.seed")
    env_kwargs = _mapping(spec, "env_kwargs", path, f"parts.{part}.env_kwargs")
    options = _mapping(spec, "options", path, f"parts.{part}.options")
    if "sweep" in spec:
        if "episodes" in spec:
            raise ConfigFileError(path, f"parts.{part}", "give either 'episodes' or 'sweep', not both")
        sweep = spec["sweep"]
        if not isinstance(sweep, dict) or len(sweep) != 1:
            raise ConfigFileError(path, f"parts.{part}.sweep", "expected one parameter name with start/stop/num")
        (name, grid), = sweep.items()
        field = f"parts.{part}.sweep.{name}"
        if not isinstance(name, str) or not isinstance(grid, dict):
            raise ConfigFileError(path, field, "expected a parameter name mapped to {start, stop, num}")
        check_keys(grid, _SWEEP_KEYS, path, where=field)
        start, stop = _positive(grid, "start", path, field), _positive(grid, "stop", path, field)
        num = _count(grid.get("num"), already, path, f"{field}.num")
        values = np.logspace(np.log10(start), np.log10(stop), num)
        return [EpisodeSpec(suite, part, i, seed + i, {**options, name: float(v)}, env_kwargs)
                for i, v in enumerate(values)]
    n = _count(spec.get("episodes"), already, path, f"parts.{part}.episodes")
    return [EpisodeSpec(suite, part, i, seed + i, options, env_kwargs) for i in range(n)]


def task_ids() -> tuple[str, ...]:
    """The env ids of the suite's tasks: ``FSMMContact-v0`` and ``fsmm_gym.identity.TASK_ENV_IDS``."""
    return (BASE_TASK, *(t for t in identity.TASK_ENV_IDS if t != BASE_TASK))


def task_slug(env_id: str) -> str:
    """The task's folder name: the snake case of its id without ``FSMM`` and version (``FSMMForceTracking-v0`` ->
    ``force_tracking``)."""
    stem = re.sub(r"-v\d+$", "", env_id).removeprefix("FSMM")
    return re.sub(r"(?<!^)(?=[A-Z])", "_", stem).lower()


def resolve_task(task: str) -> str:
    """The env id of a task named by its slug or its env id.

    Raises:
        UnknownParameterError: Neither, listing the slugs.
    """
    by_slug = {task_slug(env_id): env_id for env_id in task_ids()}
    if task in by_slug.values():
        return task
    if task not in by_slug:
        raise UnknownParameterError(task, sorted(by_slug), where="task")
    return by_slug[task]


def _suite_folder(env_id: str) -> Path:
    return config_path("suites") if env_id == BASE_TASK else config_path("suites", task_slug(env_id))


def _task_suite_name(name_or_path: str | Path) -> tuple[str, str] | None:
    """``(task, suite)`` of a name ``<task slug>/<suite>`` (no suffix, not an existing file), else None."""
    path = Path(name_or_path)
    if path.suffix or len(path.parts) != 2 or path.exists():
        return None
    return path.parts[0], path.parts[1]


def load_suite(name_or_path: str | Path, task: str | None = None) -> Suite:
    """A shipped suite by name (``quick``, ``standard``, ``test``, ``validation``, ``stress``) or a YAML file
    path (``resolve_config``).

    Args:
        name_or_path: The suite's name, ``<task slug>/<name>``, or a file path.
        task: The task (slug or env id) whose shipped suite a bare name means; default ``FSMMContact-v0``.
            With a file path, the file's ``env_id`` must be the task's.

    Raises:
        UnknownParameterError: An unknown task, or a name that is no shipped suite of the task.
        ConfigFileError: A malformed file, or one for another env than ``task``.
    """
    split = _task_suite_name(name_or_path) if task is None else None
    if split is not None:
        task, name_or_path = split
    env_id = resolve_task(task) if task is not None else None
    if is_config_name(name_or_path):
        folder = _suite_folder(env_id or BASE_TASK)
        path = folder / f"{name_or_path}.yaml"
        if not path.exists():
            where = "suite" if env_id is None else f"suite of task {task_slug(env_id)}"
            raise UnknownParameterError(str(name_or_path), sorted(p.stem for p in folder.glob("*.yaml")), where=where)
    else:
        path = resolve_config(name_or_path, "suites")
    data = load_yaml(path)
    check_keys(data, _SUITE_KEYS, str(path))
    for key in ("name", "env_id", "parts"):
        if key not in data:
            raise ConfigFileError(str(path), key, "required")
    if env_id is not None and data["env_id"] != env_id:
        raise ConfigFileError(str(path), "env_id", f"{data['env_id']!r} is not the env of task {task_slug(env_id)} "
                                                   f"({env_id})")
    name = check_name(data["name"], str(path), "name")
    if not isinstance(data["parts"], dict) or not data["parts"]:
        raise ConfigFileError(str(path), "parts", "expected a non-empty mapping of parts")
    episodes: list[EpisodeSpec] = []
    for part, spec in data["parts"].items():
        if not isinstance(spec, dict):
            raise ConfigFileError(str(path), f"parts.{part}", "expected a mapping")
        episodes += _expand_part(name, part, spec, str(path), len(episodes))
    shipped = config_path("suites")
    source = f"configs/suites/{path.relative_to(shipped).as_posix()}" if path.is_relative_to(shipped) else str(path)
    return Suite(name, data["env_id"], str(data.get("description", "")), tuple(episodes), source)


def shipped_suites(task: str | None = None) -> list[str]:
    """The names of a task's shipped suites (default ``FSMMContact-v0``'s)."""
    return sorted(p.stem for p in _suite_folder(resolve_task(task) if task else BASE_TASK).glob("*.yaml"))
