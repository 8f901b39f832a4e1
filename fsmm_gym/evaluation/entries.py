"""Leaderboard entries (``configs/entries/*.yaml``): what runs the env and what acts on it.

Every entry is an inner controller (optional, ``baseline``: a config of
``configs/baselines``) plus a policy with SB3's ``predict(obs, state, episode_start,
deterministic) -> (action, state)`` interface, one of:

* ``kind: baseline`` — the baseline alone (the policy's residual is zero);
* ``kind: sb3`` — stable-baselines3 model files (``algo: sac|ppo``, ``models:`` one path
  per training seed, relative to the ``agents/`` folder), acting on top of ``baseline``;
* ``kind: policy`` — any object with ``predict``, made by ``policy: "module:factory"``,
  called with the env.

Example::

    name: robust_force_fig4_7
    kind: baseline
    baseline: robust_force_fig4_7
    description: Robust force-based impedance control with Q (report Fig 4.7)
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from fsmm_gym.config import check_keys, check_name, config_path, load_yaml
from fsmm_gym.errors import ConfigFileError, ModelMismatchError, UnknownParameterError
from fsmm_gym.evaluation.policies import MLPActor, ZeroPolicy
from fsmm_gym.evaluation.suites import stable_hash

KINDS = ("baseline", "sb3", "policy")
SB3_ALGOS = ("sac", "ppo")
_KEYS = {"name", "kind", "baseline", "algo", "models", "policy", "env_kwargs", "description"}


@dataclass(frozen=True)
class Entry:
    name: str
    kind: str
    baseline: str | None = None
    algo: str | None = None
    models: tuple[str, ...] = ()
    policy: str | None = None
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    source: str = ""

    def config(self) -> dict[str, Any]:
        """The entry as data (what the config hash covers)."""
        return {"name": self.name, "kind": self.kind, "baseline": self.baseline, "algo": self.algo,
                "models": list(self.models), "policy": self.policy, "env_kwargs": self.env_kwargs}

    @property
    def config_hash(self) -> str:
        return stable_hash(self.config())

    @property
    def members(self) -> tuple[str, ...]:
        """One label per independently evaluated member (training seed) of the entry."""
        return tuple(Path(m).parent.name or Path(m).stem for m in self.models) if self.kind == "sb3" else ("single",)

    def env_config(self, env_kwargs: dict[str, Any] | None = None, **extra: Any) -> dict[str, Any]:
        """The env kwargs of this entry's episodes, with its inner controller (``controller=``)."""
        from fsmm_gym.baselines import load_baseline  # controllers sit above evaluation's inputs

        kwargs = {**self.env_kwargs, **(env_kwargs or {}), **extra}
        if self.baseline is not None:
            kwargs["controller"] = load_baseline(self.baseline)
        return kwargs

    def make_env(self, env_id: str, env_kwargs: dict[str, Any] | None = None, **extra: Any) -> gym.Env:
        """A single env of this entry (for its spaces and rig, or to watch an episode)."""
        return gym.make(env_id, **self.env_config(env_kwargs, **extra))

    def make_policy(self, env: gym.Env, member: str):
        """The member's policy; its ``predict`` takes batches of observations (``fsmm_gym.evaluation.rollout``)."""
        if self.kind == "baseline":
            return ZeroPolicy(env.action_space)
        if self.kind == "policy":
            module, _, attr = str(self.policy).partition(":")
            return getattr(importlib.import_module(module), attr)(env)
        model = load_sb3_model(self.algo or "", model_path(self.models[self.members.index(member)]), env)
        return MLPActor.from_sb3(model)


def model_path(path: str) -> Path:
    """A model path as written in an entry: absolute, or relative to the agents/ folder."""
    p = Path(path)
    return p if p.is_absolute() else Path(str(resources.files("fsmm_gym.agents"))) / p


def load_sb3_model(algo: str, path: Path, env: gym.Env):
    """Load a stable-baselines3 model and check that it fits ``env``'s spaces."""
    import stable_baselines3 as sb3

    if algo not in SB3_ALGOS:
        raise ModelMismatchError(f"{path}: unknown algo {algo!r}; expected one of {SB3_ALGOS}")
    if not path.exists():
        raise ModelMismatchError(f"{path}: model file not found")
    try:
        model = getattr(sb3, algo.upper()).load(path, device="cpu")
    except Exception as exc:  # SB3 raises many types for foreign or corrupt zips
        raise ModelMismatchError(f"{path}: cannot be loaded as a {algo.upper()} model ({exc})") from None
    for which in ("observation_space", "action_space"):
        expected, got = getattr(env, which), getattr(model, which)
        if expected.shape != got.shape or not np.allclose(expected.low, got.low) or not np.allclose(expected.high, got.high):
            raise ModelMismatchError(f"{path}: model {which} {got} does not match the env's {expected}")
    return model


def load_entry(name_or_path: str | Path) -> Entry:
    """A shipped entry by name or a YAML file path; unknown keys and kinds raise ConfigFileError."""
    path = Path(name_or_path)
    if not path.suffix:
        path = config_path("entries", f"{name_or_path}.yaml")
        if not path.exists():
            raise UnknownParameterError(str(name_or_path), shipped_entries(), where="entry")
    data = load_yaml(path)
    src = str(path)
    check_keys(data, _KEYS, src)
    for key in ("name", "kind"):
        if key not in data:
            raise ConfigFileError(src, key, "required")
    name = check_name(data["name"], src, "name")
    kind = data["kind"]
    if kind not in KINDS:
        raise ConfigFileError(src, "kind", f"must be one of {KINDS}, got {kind!r}")
    if kind == "baseline" and not data.get("baseline"):
        raise ConfigFileError(src, "baseline", "a baseline entry names its configs/baselines config")
    if data.get("baseline") is not None and not isinstance(data["baseline"], str):
        raise ConfigFileError(src, "baseline", f"expected a configs/baselines name or path, got {data['baseline']!r}")
    if kind == "sb3":
        if data.get("algo") not in SB3_ALGOS:
            raise ConfigFileError(src, "algo", f"must be one of {SB3_ALGOS}")
        models = data.get("models")
        if not isinstance(models, list) or not models or not all(isinstance(m, str) and m for m in models):
            raise ConfigFileError(src, "models", "a non-empty list of model file paths is required")
    if kind == "policy" and not (isinstance(data.get("policy"), str) and ":" in data["policy"]):
        raise ConfigFileError(src, "policy", "expected 'module:factory'")
    env_kwargs = data.get("env_kwargs") or {}
    if not isinstance(env_kwargs, dict) or not all(isinstance(k, str) for k in env_kwargs):
        raise ConfigFileError(src, "env_kwargs", "expected a mapping with kwarg names as keys")
    source = f"configs/entries/{path.name}" if path.parent == config_path("entries") else src
    return Entry(name=name, kind=kind, baseline=data.get("baseline"), algo=data.get("algo"),
                 models=tuple(data.get("models") or ()), policy=data.get("policy"),
                 env_kwargs=dict(data.get("env_kwargs") or {}), description=str(data.get("description", "")),
                 source=source)


def shipped_entries() -> list[str]:
    return sorted(p.stem for p in config_path("entries").glob("*.yaml"))
