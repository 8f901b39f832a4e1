"""Loading of the YAML files shipped under ``configs/`` (import name ``fsmm_gym.configs``)."""

from __future__ import annotations

import copy
import re
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from fsmm_gym.errors import ConfigFileError

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_-]*")


def config_path(*parts: str) -> Path:
    """Path of a shipped config file, e.g. ``config_path("randomization", "fsmm_contact_v0.yaml")``."""
    return Path(str(resources.files("fsmm_gym.configs").joinpath(*parts)))


def is_config_name(name_or_path: str | Path) -> bool:
    """True for a bare config name (``sac``, ``quick``): no suffix and no folder."""
    path = Path(name_or_path)
    return not path.suffix and len(path.parts) == 1


def resolve_config(name_or_path: str | Path, kind: str) -> Path:
    """The file a config named on the command line or in a YAML file means, from any folder.

    * a bare name (``is_config_name``): the shipped ``configs/<kind>/<name>.yaml``;
    * a path that exists (relative to the working folder, or absolute): that path;
    * otherwise a path relative to the shipped configs, with or without the leading
      ``configs/`` (``configs/agents/sac.yaml``, ``agents/sac.yaml``), where such a shipped
      file exists; else the path as given, for the caller's "file not found".

    Args:
        name_or_path: What the user wrote.
        kind: The configs folder of bare names: ``agents``, ``suites``, ``entries``,
            ``baselines``, ``sweeps``.
    """
    if is_config_name(name_or_path):
        return config_path(kind, f"{name_or_path}.yaml")
    path = Path(name_or_path)
    if path.exists() or path.is_absolute():
        return path
    parts = path.parts[1:] if path.parts[0] == "configs" else path.parts
    shipped = config_path(*parts) if parts else path
    return shipped if shipped.is_file() else path


class _AnchorRefused(yaml.YAMLError):
    """An anchor (``&name``) or alias (``*name``, ``<<: *name``) in a config file."""


class _NoAnchorLoader(yaml.SafeLoader):
    """PyYAML's SafeLoader that refuses anchors and aliases before composing them.

    A few hundred bytes of nested aliases expand to gigabytes (a "billion laughs" file);
    fsmm_gym's configs need neither, so the first anchor or alias stops the parse.
    """

    def compose_node(self, parent: Any, index: Any) -> Any:
        event = self.peek_event()
        if event.anchor is not None:  # AliasEvent and the events that can carry an anchor
            sign = "*" if isinstance(event, yaml.AliasEvent) else "&"
            raise _AnchorRefused(f"YAML anchors and aliases are not allowed (found {sign}{event.anchor} at line "
                                 f"{event.start_mark.line + 1}, column {event.start_mark.column + 1}); "
                                 "write the values out")
        return super().compose_node(parent, index)


def parse_yaml(text: str, source: str) -> Any:
    """Parse YAML ``text`` with safe tags only and no anchors or aliases (``_NoAnchorLoader``).

    A text parsed before in this process is not parsed again (PyYAML's pure-Python parser takes ~5 ms
    for a baseline config, and a leaderboard reads each of them for every entry that names it): the
    caller gets its own copy of the earlier result.

    Raises:
        ConfigFileError: Naming ``source``, for malformed YAML or an anchor or alias.
    """
    return copy.deepcopy(_parsed(text, source))


@lru_cache(maxsize=512)
def _parsed(text: str, source: str) -> Any:
    try:
        return yaml.load(text, Loader=_NoAnchorLoader)  # a SafeLoader: safe tags only
    except _AnchorRefused as exc:
        raise ConfigFileError(source, None, str(exc)) from None
    except yaml.YAMLError as exc:
        raise ConfigFileError(source, None, f"malformed YAML: {exc}") from None


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping (``parse_yaml``); a missing, unreadable or non-mapping file raises ConfigFileError."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ConfigFileError(str(path), None, "file not found") from None
    data = parse_yaml(text, str(path))
    if not isinstance(data, dict):
        raise ConfigFileError(str(path), None, f"expected a mapping at top level, got {type(data).__name__}")
    return data


def check_keys(data: dict[str, Any], allowed: set[str], path: str, where: str = "") -> None:
    """Raise ConfigFileError naming the first key of ``data`` not in ``allowed``."""
    for key in data:
        if key not in allowed:
            field = f"{where}.{key}" if where else str(key)
            raise ConfigFileError(path, field, f"unknown key; allowed: {', '.join(sorted(allowed))}")


def check_name(value: Any, path: str, field: str) -> str:
    """Return ``value`` if it is a plain name (letters, digits, ``_``, ``-``; no separators or dots).

    Names of suites and entries become folder names under an output folder, so a name
    such as ``../../x`` must not leave it.

    Raises:
        ConfigFileError: Naming ``path`` and ``field``, for anything else.
    """
    if not isinstance(value, str) or not _NAME.fullmatch(value):
        raise ConfigFileError(path, field, f"{value!r} is not a plain name: use letters, digits, '_' and '-', "
                                           "starting with a letter or digit")
    return value
