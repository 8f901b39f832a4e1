"""Per-episode parameter distributions, read from ``configs/randomization/*.yaml``."""

from __future__ import annotations

import math
from dataclasses import dataclass, field as dataclass_field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from fsmm_gym.config import check_keys, config_path, load_yaml
from fsmm_gym.errors import ConfigFileError, FSMMError, InvalidParameterError, UnknownParameterError
from fsmm_gym.tasks.parameters import PARAMETERS, ParameterInfo

DISTRIBUTIONS = ("uniform", "loguniform")
_ENTRY_KEYS = {"nominal", "distribution", "low", "high"}


@dataclass(frozen=True)
class ParameterRange:
    """Nominal value and per-episode distribution of one primary parameter."""

    name: str
    nominal: float
    distribution: str
    low: float
    high: float
    info: ParameterInfo | None = dataclass_field(default=None, compare=False)  # None: PARAMETERS[name]

    def __post_init__(self) -> None:
        info = self.info or PARAMETERS[self.name]
        object.__setattr__(self, "info", info)
        for field in ("nominal", "low", "high"):  # YAML 1.1 reads 1.0e3 as a string
            object.__setattr__(self, field, info.validate(getattr(self, field)))
        if self.distribution not in DISTRIBUTIONS:
            raise InvalidParameterError(f"{self.name}.distribution", self.distribution, f"must be one of {DISTRIBUTIONS}")
        if self.low > self.high:
            raise InvalidParameterError(f"{self.name}.low", self.low, f"must not exceed high={self.high}")
        if self.distribution == "loguniform" and self.low <= 0.0:
            raise InvalidParameterError(f"{self.name}.low", self.low, "must be > 0 for a loguniform distribution")

    def sample(self, rng: np.random.Generator) -> float:
        if self.distribution == "loguniform":
            return float(math.exp(rng.uniform(math.log(self.low), math.log(self.high))))
        return float(rng.uniform(self.low, self.high))


class ParameterSpace:
    """The primary parameters of one env and how each is drawn."""

    def __init__(self, ranges: Mapping[str, ParameterRange]) -> None:
        self.ranges = dict(ranges)

    @classmethod
    def from_yaml(cls, path: str | Path, overrides: Mapping[str, Mapping[str, Any]] | None = None) -> "ParameterSpace":
        """Load a randomization file; ``overrides`` replaces fields of named entries."""
        path = str(path)
        data = load_yaml(path)
        entries: dict[str, dict[str, Any]] = {}
        for name, entry in data.items():
            if name not in PARAMETERS:
                raise ConfigFileError(path, name, "not a known parameter name")
            if not isinstance(entry, dict):
                raise ConfigFileError(path, name, "expected a mapping with nominal/distribution/low/high")
            check_keys(entry, _ENTRY_KEYS, path, where=name)
            entries[name] = dict(entry)
        ranges = {}
        for name, entry in entries.items():  # the file on its own
            missing = _ENTRY_KEYS - set(entry)
            if missing:
                raise ConfigFileError(path, name, f"missing fields {sorted(missing)}")
            try:
                ranges[name] = ParameterRange(name, **entry)
            except FSMMError as exc:
                raise ConfigFileError(path, name, str(exc)) from None
        for name, fields in (overrides or {}).items():
            if name not in entries:
                raise UnknownParameterError(name, list(entries), where="randomization entry")
            if not isinstance(fields, Mapping):
                raise InvalidParameterError(f"randomization[{name!r}]", fields, "must be a mapping of fields")
            for key in fields:
                if key not in _ENTRY_KEYS:
                    raise UnknownParameterError(key, sorted(_ENTRY_KEYS), where=f"field of randomization[{name!r}]")
            try:  # the file's entry is valid, so what is wrong now is the override
                ranges[name] = ParameterRange(name, **{**entries[name], **fields})
            except FSMMError as exc:
                raise InvalidParameterError(f"randomization[{name!r}]", dict(fields), str(exc)) from None
        return cls(ranges)

    @classmethod
    def shipped(cls, env_file: str, overrides: Mapping[str, Mapping[str, Any]] | None = None) -> "ParameterSpace":
        return cls.from_yaml(config_path("randomization", env_file), overrides)

    def with_ranges(self, extra: Mapping[str, ParameterRange],
                    overrides: Mapping[str, Mapping[str, Any]] | None = None) -> "ParameterSpace":
        """This space and a task's own ranges after it (drawn after the shared ones); ``overrides``
        replaces fields of the extra entries (InvalidParameterError / UnknownParameterError as ``from_yaml``)."""
        ranges = dict(self.ranges)
        for name, r in extra.items():
            fields = (overrides or {}).get(name)
            if fields is not None:
                if not isinstance(fields, Mapping) or any(k not in _ENTRY_KEYS for k in fields):
                    raise InvalidParameterError(f"randomization[{name!r}]", fields,
                                                f"must be a mapping of fields among {sorted(_ENTRY_KEYS)}")
                try:
                    r = ParameterRange(name, **{**{k: getattr(r, k) for k in _ENTRY_KEYS}, **fields}, info=r.info)
                except FSMMError as exc:
                    raise InvalidParameterError(f"randomization[{name!r}]", dict(fields), str(exc)) from None
            ranges[name] = r
        return ParameterSpace(ranges)

    @property
    def infos(self) -> dict[str, ParameterInfo]:
        """The domain of every parameter (shared and the task's own)."""
        return {**PARAMETERS, **{name: r.info for name, r in self.ranges.items()}}

    def draw(self, rng: np.random.Generator, randomize: bool, pinned: Mapping[str, float]) -> dict[str, float]:
        """One value per primary parameter: pinned, else drawn (randomize) or nominal.

        Every range is sampled in a fixed order even when pinned, so pinning one value
        does not change the others drawn from the same seed.
        """
        values = {}
        for name, r in self.ranges.items():
            drawn = r.sample(rng) if randomize else r.nominal
            values[name] = pinned.get(name, drawn)
        return values
