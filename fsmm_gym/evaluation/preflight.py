"""Checks of a leaderboard run before its first episode: every env it builds, every episode's options.

The runner builds one env per distinct (entry, suite part) pair of env kwargs and resets each
episode with its options; a bad kwarg in one part or a bad option in the 200th episode would
otherwise surface only when that episode runs, after minutes of simulation (and, with
``--workers 2``, inside a worker process). ``check_run`` builds each such env once (then
closes it) and validates every episode's options against that env's allowed options and
parameter domains, so that nothing runs and nothing is written when any input is bad.

It then preflights every member's policy (``check_policy``) as the runner builds it (the
factory called with the entry's single env and ``policy_kwargs``; an sb3 model loaded, with its
VecNormalize statistics), and calls one batched ``predict`` on ``PREFLIGHT_BATCH`` observations
of each of those envs: it must return a tuple ``(action, state)`` whose action is a real,
finite array of shape (n, act_dim). A policy that fails any of this, or raises, is a
``ConfigFileError`` naming the entry file, the field (``policy_kwargs``, ``policy`` or
``models``) and the problem in one line, before any episode runs.
"""

from __future__ import annotations

import inspect
import json
from typing import Any

import gymnasium as gym
import numpy as np

from fsmm_gym.errors import ConfigFileError, FSMMError, InvalidActionError, RunInputError, UnknownParameterError
from fsmm_gym.evaluation.entries import Entry, policy_factory
from fsmm_gym.evaluation.rollout import policy_output
from fsmm_gym.evaluation.suites import EpisodeSpec, Suite
from fsmm_gym.tasks.parameters import validate_options

PREFLIGHT_BATCH = 2  # observations in the preflight's predict: a batch, as the leaderboard's (n >= 2)


def env_kwarg_names() -> set[str]:
    """The constructor kwargs every fsmm_gym env accepts (``make_core``'s and the single env's own)."""
    from fsmm_gym.envs.base import FSMMContactEnv, env_kwarg_names as option_names

    return set(option_names()) | (set(inspect.signature(FSMMContactEnv.__init__).parameters) - {"self", "kwargs"})


def _key(entry: Entry, episode: EpisodeSpec) -> str:
    """What determines the env an episode of ``entry`` runs in (its controller and env kwargs)."""
    return json.dumps([entry.baseline, entry.env_kwargs, episode.env_kwargs], sort_keys=True, default=repr)


def _one_line(exc: BaseException) -> str:
    """``Type: message`` of an exception raised by a user's code, on one line."""
    return f"{type(exc).__name__}: {' '.join(str(exc).split())}"


def observation_batch(env: gym.Env, n: int = PREFLIGHT_BATCH) -> np.ndarray:
    """``n`` first observations of ``env`` (reset with seeds 0 .. n-1), stacked: shape (n, obs_dim)."""
    return np.stack([env.reset(seed=seed)[0] for seed in range(n)])


def _policy_field(entry: Entry) -> str:
    return "models" if entry.kind == "sb3" else "policy"


def build_policy(entry: Entry, env: gym.Env, member: str) -> Any:
    """``entry.make_policy(env, member)``, its failures as one-line ``ConfigFileError``s.

    Raises:
        ConfigFileError: Field ``policy_kwargs`` if the factory does not take them, ``policy``
            (``models``) if building raises or gives an object without ``predict``.
        FSMMError: A named error of the loading itself (``ModelMismatchError`` naming the file).
    """
    where = f"entry {entry.name!r}"
    if entry.kind == "policy":
        factory = policy_factory(str(entry.policy))
        try:
            inspect.signature(factory).bind(env, **entry.policy_kwargs)
        except TypeError as exc:
            raise ConfigFileError(entry.source, "policy_kwargs", f"{where}: {entry.policy} cannot be called as "
                                  f"factory(env, **{entry.policy_kwargs!r}) ({exc})") from None
        except ValueError:  # no signature to read (a builtin): the call below tells
            pass
    try:
        policy = entry.make_policy(env, member)
    except FSMMError:
        raise
    except Exception as exc:  # the user's factory: any error
        raise ConfigFileError(entry.source, _policy_field(entry), f"{where}: building the policy raised "
                                                                  f"{_one_line(exc)}") from None
    if not callable(getattr(policy, "predict", None)):
        raise ConfigFileError(entry.source, _policy_field(entry), f"{where}: the factory returned "
                              f"{type(policy).__name__}, which has no predict(obs, state, episode_start, deterministic)")
    return policy


def check_predict(entry: Entry, policy: Any, obs: np.ndarray, act_dim: int) -> None:
    """One batched ``predict(obs, None, episode_start=ones, deterministic=True)``, checked (module docstring).

    Raises:
        ConfigFileError: Naming the entry file and field, if it raises, returns no 2-tuple, or
            actions that are not real, finite numbers of shape (n, act_dim).
    """
    where, field, n = f"entry {entry.name!r}", _policy_field(entry), obs.shape[0]
    try:
        result = policy.predict(obs, state=None, episode_start=np.ones(n, np.bool_), deterministic=True)
    except Exception as exc:  # the user's predict: any error
        raise ConfigFileError(entry.source, field, f"{where}: predict on a batch of observations of shape "
                                                   f"{obs.shape} raised {_one_line(exc)}") from None
    try:
        actions, _ = policy_output(result, (n, act_dim))
    except InvalidActionError as exc:
        raise ConfigFileError(entry.source, field, f"{where}: {' '.join(str(exc).split())} (one row of {act_dim} "
                                                   "per observation)") from None
    if not np.all(np.isfinite(actions)):
        raise ConfigFileError(entry.source, field, f"{where}: predict on {n} observations returned non-finite "
                                                   f"actions {actions.tolist()}")


def check_run(entries: list[Entry], suite: Suite) -> int:
    """Build every env of the run once, validate every episode's options and preflight every member's
    policy (``build_policy``, ``check_predict``); return the envs built.

    Args:
        entries: The leaderboard's entries.
        suite: The suite they run on.

    Raises:
        UnknownParameterError: The suite's env id is neither an env of the benchmark nor a task of the suite.
        RunInputError: An env kwarg of an entry or suite part, or an episode's option, is
            invalid; the message names the suite, part, episode and entry, and the cause.
        ConfigFileError: A policy fails its preflight (``build_policy``, ``check_predict``).
    """
    from fsmm_gym import identity
    from fsmm_gym.preflight import check_env_id

    check_env_id(suite.env_id, (*identity.ENV_IDS, *identity.TASK_ENV_IDS))  # the benchmark's envs and the suite's tasks
    known = env_kwarg_names()
    groups: dict[str, tuple[Entry, list[EpisodeSpec]]] = {}
    batches: dict[str, list[tuple[np.ndarray, int]]] = {entry.name: [] for entry in entries}
    for entry in entries:
        for episode in suite.episodes:
            groups.setdefault(_key(entry, episode), (entry, []))[1].append(episode)
    for entry, episodes in groups.values():
        first = episodes[0]
        where = f"suite {suite.source}, part {first.part!r}, entry {entry.name!r} ({entry.source})"
        try:
            for name in {**entry.env_kwargs, **first.env_kwargs}:
                if name not in known:
                    raise UnknownParameterError(name, sorted(known), where="env kwarg")
            env = entry.make_env(suite.env_id, first.env_kwargs)
        except (FSMMError, TypeError, ValueError, OverflowError) as exc:  # the latter: an env's unnamed refusal
            raise RunInputError(f"{where}: env kwargs {({**entry.env_kwargs, **first.env_kwargs})!r}",
                                str(exc)) from exc
        try:
            allowed = env.unwrapped.core.task.allowed_options
            batches[entry.name].append((observation_batch(env), int(env.action_space.shape[0])))
        finally:
            env.close()
        for episode in episodes:
            try:
                validate_options(episode.options, allowed)
            except FSMMError as exc:
                raise RunInputError(f"suite {suite.source}, part {episode.part!r}, episode {episode.index} "
                                    f"(seed {episode.seed}): options {episode.options!r}", str(exc)) from exc
    for entry in entries:
        env = entry.make_env(suite.env_id)  # the env the runner builds each member's policy with
        try:
            for member in entry.members:
                policy = build_policy(entry, env, member)
                for obs, act_dim in batches[entry.name]:
                    check_predict(entry, policy, obs, act_dim)
        finally:
            env.close()
    return len(groups)
