"""Named evaluation suites with fixed seeds (``configs/suites/*.yaml``).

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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fsmm_gym.config import check_keys, check_name, config_path, is_config_name, load_yaml, resolve_config
from fsmm_gym.errors import ConfigFileError, UnknownParameterError

_SUITE_KEYS = {"name", "env_id", "description", "parts"}
_PART_KEYS = {"episodes", "seed", "env_kwargs", "options", "sweep"}
_SWEEP_KEYS = {"start", "stop", "num"}
MAX_SUITE_EPISODES = 100_000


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


def load_suite(name_or_path: str | Path) -> Suite:
    """A shipped suite by name (``quick``, ``standard``, ``test``) or a YAML file path (``resolve_config``)."""
    path = resolve_config(name_or_path, "suites")
    if is_config_name(name_or_path):
        if not path.exists():
            known = sorted(p.stem for p in config_path("suites").glob("*.yaml"))
            raise UnknownParameterError(str(name_or_path), known, where="suite")
    data = load_yaml(path)
    check_keys(data, _SUITE_KEYS, str(path))
    for key in ("name", "env_id", "parts"):
        if key not in data:
            raise ConfigFileError(str(path), key, "required")
    name = check_name(data["name"], str(path), "name")
    if not isinstance(data["parts"], dict) or not data["parts"]:
        raise ConfigFileError(str(path), "parts", "expected a non-empty mapping of parts")
    episodes: list[EpisodeSpec] = []
    for part, spec in data["parts"].items():
        if not isinstance(spec, dict):
            raise ConfigFileError(str(path), f"parts.{part}", "expected a mapping")
        episodes += _expand_part(name, part, spec, str(path), len(episodes))
    source = f"configs/suites/{path.name}" if path.parent == config_path("suites") else str(path)
    return Suite(name, data["env_id"], str(data.get("description", "")), tuple(episodes), source)


def shipped_suites() -> list[str]:
    return sorted(p.stem for p in config_path("suites").glob("*.yaml"))
