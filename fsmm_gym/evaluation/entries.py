"""Leaderboard entries (``configs/entries/*.yaml``): what runs the env and what acts on it.

Every entry is an inner controller (optional, ``baseline``: a config of
``configs/baselines``) plus a policy with SB3's ``predict(obs, state, episode_start,
deterministic) -> (action, state)`` interface, one of:

* ``kind: baseline`` — the baseline alone (the policy's residual is zero);
* ``kind: sb3`` — stable-baselines3 model files (``algo: sac|ppo``, ``models:`` one path
  per training seed, relative to the ``agents/`` folder), acting on top of ``baseline``. A model
  trained under SB3's ``VecNormalize`` needs ``vecnormalize:``, either ``beside`` (each model's
  ``vecnormalize.pkl`` in its folder, or in a sub-folder of it as rl-zoo3 writes
  ``<log folder>/<env id>/vecnormalize.pkl``) or a list of statistics files parallel to
  ``models`` (paths as models' are); its observations are then normalized with the saved
  statistics before ``predict`` (``fsmm_gym.evaluation.vecnormalize_files.read_vecnormalize``: read
  without unpickling code). A model with a ``vecnormalize.pkl`` beside it and no
  ``vecnormalize:`` is refused (``ConfigFileError``), not ranked on raw observations;
* ``kind: policy`` — any object with ``predict``, made by ``policy: "module:factory"`` (an
  importable module) or ``policy: "path/to/my_policy.py:factory"`` (a file; a relative path is
  relative to the entry YAML's folder), called as ``factory(env, **policy_kwargs)`` with a single
  env of the suite (for its spaces and ``env.unwrapped.rig_spec``); optional on top of ``baseline``.
  The module or file, and that the factory is callable, are checked when the entry is loaded,
  before any worker starts (``ConfigFileError`` naming the file and the field otherwise).

The leaderboard calls ``predict(obs, state, episode_start, deterministic=True)`` once per agent
step (100 Hz by default) with a **batch**: ``obs`` of shape (n, obs_dim), ``episode_start`` of
shape (n,) (True at each episode's first step), and expects actions of shape (n, act_dim) in
[-1, 1] (``fsmm_gym.evaluation.rollout``); videos call it with n = 1. The observation is
scaled (``fsmm_gym.control.observation``: joint angles / 0.05 rad from the contact pose, rates / 0.5
rad/s, F/T force / 50 N — the wall's force on the tip, so pressing reads negative along X —,
base acceleration / 1.7 g, target / 50 N); ``env.unwrapped.rig_spec.observation_layout
.decode_batch(obs)`` gives the SI rows (q, q', f, a, F*) back. An action is a tip force in
[-1, 1], scaled by ``max_command_force`` (100 N) without a baseline or by ``residual_scale``
(20 N) on top of one.

Example::

    name: robust_force_fig4_7
    kind: baseline
    baseline: robust_force_fig4_7
    description: Robust force-based impedance control with Q (report Fig 4.7)
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import importlib.util
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import gymnasium as gym

from fsmm_gym.config import check_keys, check_name, config_path, is_config_name, load_yaml, resolve_config
from fsmm_gym.errors import ConfigFileError, ModelMismatchError, UnknownParameterError
from fsmm_gym.evaluation.model_files import load_sb3_zip
from fsmm_gym.evaluation.policies import MLPActor, NormalizedObservations, ZeroPolicy
from fsmm_gym.evaluation.suites import stable_hash
from fsmm_gym.evaluation.vecnormalize_files import read_vecnormalize

KINDS = ("baseline", "sb3", "policy")
SB3_ALGOS = ("sac", "ppo")
_KEYS = {"name", "kind", "baseline", "algo", "models", "vecnormalize", "policy", "policy_kwargs", "env_kwargs", "per_task",
         "description"}
STATS_FILE = "vecnormalize.pkl"  # what VecNormalize.save writes in rl-zoo3 and SB3's examples


@dataclass(frozen=True)
class Entry:
    name: str
    kind: str
    baseline: str | None = None
    algo: str | None = None
    models: tuple[str, ...] = ()
    vecnormalize: tuple[str, ...] = ()  # one VecNormalize statistics file per model, or none
    policy: str | None = None  # "module:factory" or "/absolute/path/file.py:factory"
    policy_kwargs: dict[str, Any] = field(default_factory=dict)
    env_kwargs: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    source: str = ""
    per_task: dict[str, dict[str, Any]] = field(default_factory=dict)  # env id -> overrides (``for_task``)

    def for_task(self, env_id: str) -> Entry:
        """The entry as it runs on ``env_id``: its ``per_task`` overrides of that id applied (``baseline``
        replaced, ``policy_kwargs`` and ``env_kwargs`` updated), no ``per_task`` left; itself where it has none."""
        if not self.per_task:
            return self
        own = self.per_task.get(env_id, {})
        return dataclasses.replace(self, baseline=own.get("baseline", self.baseline),
                                   policy_kwargs={**self.policy_kwargs, **own.get("policy_kwargs", {})},
                                   env_kwargs={**self.env_kwargs, **own.get("env_kwargs", {})}, per_task={})

    def config(self) -> dict[str, Any]:
        """The entry as data (what the config hash covers)."""
        return {"name": self.name, "kind": self.kind, "baseline": self.baseline, "algo": self.algo,
                "models": list(self.models), "policy": self.policy, "policy_kwargs": self.policy_kwargs,
                "env_kwargs": self.env_kwargs,
                **({"vecnormalize": list(self.vecnormalize)} if self.vecnormalize else {}),  # older hashes kept
                **({"per_task": self.per_task} if self.per_task else {})}

    @property
    def config_hash(self) -> str:
        return stable_hash(self.config())

    @property
    def members(self) -> tuple[str, ...]:
        """One label per independently evaluated member (training seed) of the entry (``member_label``)."""
        return tuple(member_label(m) for m in self.models) if self.kind == "sb3" else ("single",)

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
            return policy_factory(str(self.policy))(env, **self.policy_kwargs)
        index = self.members.index(member)
        actor = load_actor(self.algo or "", model_path(self.models[index]), env)
        if not self.vecnormalize:
            return actor
        stats = read_vecnormalize(model_path(self.vecnormalize[index]), int(env.observation_space.shape[0]))
        return actor if stats is None else NormalizedObservations(actor, stats)


def policy_factory(policy: str) -> Callable[..., Any]:
    """The factory named by ``"module:factory"`` or ``"path/to/file.py:factory"`` (imported once per process).

    Raises:
        ImportError: The module or file is not found (``ModuleNotFoundError``, ``FileNotFoundError``
            is re-raised as ``ImportError``) — or any error its code raises while importing.
        AttributeError: It has no callable ``factory``.
    """
    target, _, attr = policy.rpartition(":")
    if target.endswith(".py"):
        path = Path(target)
        name = f"fsmm_policy_{path.stem}_{hashlib.sha256(str(path).encode()).hexdigest()[:8]}"
        module = sys.modules.get(name)
        if module is None:
            if not path.is_file():
                raise ImportError(f"policy file {str(path)!r} not found")
            spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(spec)  # type: ignore[arg-type]
            sys.modules[name] = module
            try:
                spec.loader.exec_module(module)  # type: ignore[union-attr]
            except BaseException:
                del sys.modules[name]
                raise
    else:
        module = importlib.import_module(target)
    factory = getattr(module, attr, None)
    if not callable(factory):
        raise AttributeError(f"{target} has no callable {attr!r}")
    return factory


def _checked_policy(data: dict[str, Any], src: str, folder: Path) -> str:
    """A policy spec with its file path made absolute, after importing it (see ``policy_factory``)."""
    policy = data.get("policy")
    target, _, attr = str(policy).rpartition(":")
    if not isinstance(policy, str) or not target or not attr.isidentifier():
        raise ConfigFileError(src, "policy", f"expected 'module:factory' or 'path/to/file.py:factory', got {policy!r}")
    if target.endswith(".py"):
        path = Path(target).expanduser()
        target = str(path if path.is_absolute() else (folder / path).resolve())
    try:
        policy_factory(f"{target}:{attr}")
    except ModuleNotFoundError as exc:
        raise ConfigFileError(src, "policy", f"module {target!r} not found ({exc}); put it on PYTHONPATH or give "
                                             f"a file path 'path/to/file.py:{attr}'") from None
    except AttributeError as exc:
        raise ConfigFileError(src, "policy", str(exc)) from None
    except Exception as exc:  # the user's module failed while importing (SyntaxError, ImportError, ...)
        raise ConfigFileError(src, "policy", f"importing {target} failed: {type(exc).__name__}: {exc}") from None
    return f"{target}:{attr}"


def member_label(model: str) -> str:
    """A model's member label, the name of its folder of cached episodes: the name of the model
    file's folder (``seed0`` of ``models/sac/seed0/model.zip``), or the file's stem if it has none."""
    path = Path(model)
    return path.parent.name or path.stem


def _check_models(models: Any, src: str) -> None:
    """Check that an sb3 entry's model paths each give a label of its own that names a folder (``member_label``).

    Raises:
        ConfigFileError: Field ``models``: not a non-empty list of paths; a label that is empty,
            ``.``, ``..`` or holds a path separator (its records would land outside the entry's
            folder); two paths with the same label (the second would never run).
    """
    if not isinstance(models, list) or not models or not all(isinstance(m, str) and m for m in models):
        raise ConfigFileError(src, "models", "a non-empty list of model file paths is required")
    seen: dict[str, str] = {}
    for model in models:
        label = member_label(model)
        if label in ("", ".", "..") or "/" in label or "\\" in label:
            raise ConfigFileError(src, "models", f"{model!r} gives the member label {label!r} (its folder's name), "
                                                 "which cannot name a folder of records: put each model file in "
                                                 "a folder named after its seed, such as seed0/model.zip")
        if label in seen:
            raise ConfigFileError(src, "models", f"{seen[label]!r} and {model!r} give the same member label "
                                                 f"{label!r} (their folder's name), so only one would run: put "
                                                 "each model file in a folder of its own name, such as seed0/, "
                                                 "seed1/")
        seen[label] = model


def stats_beside(model: str) -> list[str]:
    """The ``vecnormalize.pkl`` files beside a model, as entry paths: in its folder, or one level
    down (rl-zoo3 saves ``<log folder>/<env id>.zip`` and ``<log folder>/<env id>/vecnormalize.pkl``)."""
    folder = model_path(model).parent
    found = [folder / STATS_FILE] if (folder / STATS_FILE).is_file() else []
    found += sorted(p for p in folder.glob(f"*/{STATS_FILE}") if p.is_file())
    return [str(Path(model).parent / p.relative_to(folder)) for p in found]


def _vecnormalize_files(value: Any, models: list[str], src: str) -> tuple[str, ...]:
    """The statistics file of each model of an sb3 entry (``vecnormalize:``; module docstring).

    Raises:
        ConfigFileError: Field ``vecnormalize``: not ``beside`` or a list of one existing file per
            model; ``beside`` for a model with no (or several) ``vecnormalize.pkl`` beside it; the
            field missing while a model has statistics beside it.
    """
    beside = {m: stats_beside(m) for m in models}
    if value is None:
        for model, files in beside.items():
            if files:
                raise ConfigFileError(src, "vecnormalize", f"model {model!r} has VecNormalize statistics beside it "
                                                           f"({files[0]}) but the entry gives none, so it would be "
                                                           "ranked on raw observations: add 'vecnormalize: beside' "
                                                           "(or a list of one statistics file per model)")
        return ()
    if value == "beside":
        for model, files in beside.items():
            if len(files) != 1:
                listed = f" ({', '.join(files)})" if files else ""
                raise ConfigFileError(src, "vecnormalize", f"'beside': model {model!r} has {len(files) or 'no'} "
                                                           f"{STATS_FILE} beside it{listed}; list one statistics "
                                                           "file per model instead")
        return tuple(files[0] for files in beside.values())
    if not (isinstance(value, list) and len(value) == len(models) and all(isinstance(v, str) and v for v in value)):
        raise ConfigFileError(src, "vecnormalize", f"expected 'beside' or a list of {len(models)} statistics file "
                                                   f"path(s), one per model, got {value!r}")
    for file in value:
        if not model_path(file).is_file():
            raise ConfigFileError(src, "vecnormalize", f"{file!r}: file not found ({model_path(file)}; paths are "
                                                       "absolute or relative to the agents/ folder, as models')")
    return tuple(value)


def model_path(path: str) -> Path:
    """A model path as written in an entry: absolute, or relative to the agents/ folder."""
    p = Path(path)
    return p if p.is_absolute() else Path(str(resources.files("fsmm_gym.agents"))) / p


def load_sb3_model(algo: str, path: Path, env: gym.Env):
    """Load a stable-baselines3 model for ``env``'s spaces without unpickling code from the file
    (``fsmm_gym.evaluation.model_files``: size caps, spaces checked, weights as tensors only)."""
    _check_algo(algo, path)
    import stable_baselines3 as sb3

    return load_sb3_zip(getattr(sb3, algo.upper()), path, env)


def _check_algo(algo: str, path: Path) -> None:
    if algo not in SB3_ALGOS:
        raise ModelMismatchError(f"{path}: unknown algo {algo!r}; expected one of {SB3_ALGOS}")


def load_actor(algo: str, path: Path, env: gym.Env) -> MLPActor:
    """The deterministic actor (``MLPActor``) of the model at ``path`` for ``env``'s spaces, loaded once
    per process for each version of the file (its path, size and modification time) and pair of
    spaces: the preflight, the CLI's check and every piece of a member's episodes in a worker share it
    (the actor is read-only)."""
    try:
        stat = path.stat()
    except OSError:  # missing or unreadable: the loading names it (ModelMismatchError)
        return _actor_of_file(algo, path, env)
    key = (algo, str(path.resolve()), stat.st_size, stat.st_mtime_ns,
           _space_key(env.observation_space), _space_key(env.action_space))
    actor = _ACTORS.get(key)
    if actor is None:
        actor = _actor_of_file(algo, path, env)
        if len(_ACTORS) >= _MAX_ACTORS:
            _ACTORS.pop(next(iter(_ACTORS)))  # the oldest
        _ACTORS[key] = actor
    return actor


def _actor_of_file(algo: str, path: Path, env: gym.Env) -> MLPActor:
    _check_algo(algo, path)
    return MLPActor.from_file(algo, path, env)


_MAX_ACTORS = 128  # the shipped entries have ~60 models
_ACTORS: dict[tuple, MLPActor] = {}  # load_actor's, per process


def _space_key(space: gym.Space) -> tuple:
    """What identifies a Box space: shape, dtype and bounds (gymnasium's spaces are not hashable)."""
    low, high = getattr(space, "low", None), getattr(space, "high", None)
    return (type(space).__name__, getattr(space, "shape", None), str(getattr(space, "dtype", None)),
            None if low is None else low.tobytes(), None if high is None else high.tobytes())


def load_entry(name_or_path: str | Path) -> Entry:
    """A shipped entry by name or a YAML file path (``resolve_config``); unknown keys and kinds raise ConfigFileError."""
    path = resolve_config(name_or_path, "entries")
    if is_config_name(name_or_path):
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
        _check_models(data.get("models"), src)
    elif data.get("vecnormalize") is not None:
        raise ConfigFileError(src, "vecnormalize", f"only a kind: sb3 entry takes VecNormalize statistics, not kind: "
                                                   f"{kind}")
    vecnormalize = _vecnormalize_files(data.get("vecnormalize"), data["models"], src) if kind == "sb3" else ()
    policy = _checked_policy(data, src, path.parent) if kind == "policy" else data.get("policy")
    policy_kwargs = data.get("policy_kwargs") or {}
    if not isinstance(policy_kwargs, dict) or not all(isinstance(k, str) and k.isidentifier() for k in policy_kwargs):
        raise ConfigFileError(src, "policy_kwargs", f"expected a mapping of keyword arguments, got {policy_kwargs!r}")
    if policy_kwargs and kind != "policy":
        raise ConfigFileError(src, "policy_kwargs", f"only a kind: policy entry takes policy_kwargs, not kind: {kind}")
    env_kwargs = data.get("env_kwargs") or {}
    if not isinstance(env_kwargs, dict) or not all(isinstance(k, str) for k in env_kwargs):
        raise ConfigFileError(src, "env_kwargs", "expected a mapping with kwarg names as keys")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ConfigFileError(src, "description", f"expected a string, got {type(description).__name__} {description!r:.80}")
    source = f"configs/entries/{path.name}" if path.parent == config_path("entries") else src
    return Entry(name=name, kind=kind, baseline=data.get("baseline"), algo=data.get("algo"),
                 models=tuple(data.get("models") or ()), vecnormalize=vecnormalize, policy=policy, policy_kwargs=dict(policy_kwargs),
                 env_kwargs=dict(data.get("env_kwargs") or {}), description=description,
                 source=source, per_task=_per_task(data.get("per_task"), kind, src))


_PER_TASK_KEYS = {"baseline", "policy_kwargs", "env_kwargs"}


def _per_task(value: Any, kind: str, src: str) -> dict[str, dict[str, Any]]:
    """An entry's ``per_task`` overrides: env id -> a mapping of ``baseline`` (a name or path),
    ``policy_kwargs`` (kind: policy only) and ``env_kwargs``.

    Raises:
        ConfigFileError: Field ``per_task``: not a mapping of fsmm_gym env ids to such mappings.
    """
    from fsmm_gym import identity

    if value is None:
        return {}
    known = (*identity.ENV_IDS, *identity.TASK_ENV_IDS)
    if not isinstance(value, dict):
        raise ConfigFileError(src, "per_task", f"expected a mapping of env ids to overrides, got {value!r:.80}")
    out = {}
    for env_id, own in value.items():
        where = f"per_task.{env_id}"
        if env_id not in known:
            raise ConfigFileError(src, "per_task", f"{env_id!r} is not an fsmm_gym env id ({', '.join(known)})")
        if not isinstance(own, dict) or not set(own) <= _PER_TASK_KEYS:
            raise ConfigFileError(src, where, f"expected a mapping with keys among {sorted(_PER_TASK_KEYS)}, got "
                                              f"{own!r:.80}")
        if "baseline" in own and not isinstance(own["baseline"], str):
            raise ConfigFileError(src, f"{where}.baseline", f"expected a configs/baselines name or path, got "
                                                            f"{own['baseline']!r}")
        if "policy_kwargs" in own and kind != "policy":
            raise ConfigFileError(src, f"{where}.policy_kwargs", f"only a kind: policy entry takes policy_kwargs, "
                                                                 f"not kind: {kind}")
        for key in ("policy_kwargs", "env_kwargs"):
            if key in own and not (isinstance(own[key], dict) and all(isinstance(k, str) for k in own[key])):
                raise ConfigFileError(src, f"{where}.{key}", f"expected a mapping with names as keys, got "
                                                            f"{own[key]!r:.80}")
        out[env_id] = {k: dict(v) if isinstance(v, dict) else v for k, v in own.items()}
    return out


def shipped_entries() -> list[str]:
    return sorted(p.stem for p in config_path("entries").glob("*.yaml"))
