"""Checks of a leaderboard run before its first episode: every env it builds, every episode's options.

The runner builds one env per distinct (entry, suite part) pair of env kwargs and resets each
episode with its options; a bad kwarg in one part or a bad option in the 200th episode would
otherwise surface only when that episode runs, after minutes of simulation (and, with
``--workers 2``, inside a worker process). ``check_run`` builds each such env once (then
closes it) and validates every episode's options against that env's allowed options and
parameter domains, so that nothing runs and nothing is written when any input is bad.
"""

from __future__ import annotations

import inspect
import json

from fsmm_gym.errors import FSMMError, RunInputError, UnknownParameterError
from fsmm_gym.evaluation.entries import Entry
from fsmm_gym.evaluation.suites import EpisodeSpec, Suite
from fsmm_gym.parameters import validate_options


def env_kwarg_names() -> set[str]:
    """The constructor kwargs every fsmm_gym env accepts (``make_core``'s and the single env's own)."""
    from fsmm_gym.envs.base import FSMMContactEnv, make_core

    names = set(inspect.signature(make_core).parameters) - {"model", "num_slots"}
    return names | (set(inspect.signature(FSMMContactEnv.__init__).parameters) - {"self", "kwargs"})


def _key(entry: Entry, episode: EpisodeSpec) -> str:
    """What determines the env an episode of ``entry`` runs in (its controller and env kwargs)."""
    return json.dumps([entry.baseline, entry.env_kwargs, episode.env_kwargs], sort_keys=True, default=repr)


def check_run(entries: list[Entry], suite: Suite) -> int:
    """Build every env of the run once and validate every episode's options; return the envs built.

    Args:
        entries: The leaderboard's entries.
        suite: The suite they run on.

    Raises:
        UnknownParameterError: The suite's env id is not an fsmm_gym env.
        RunInputError: An env kwarg of an entry or suite part, or an episode's option, is
            invalid; the message names the suite, part, episode and entry, and the cause.
    """
    from fsmm_gym.preflight import check_env_id

    check_env_id(suite.env_id)
    known = env_kwarg_names()
    groups: dict[str, tuple[Entry, list[EpisodeSpec]]] = {}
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
        finally:
            env.close()
        for episode in episodes:
            try:
                validate_options(episode.options, allowed)
            except FSMMError as exc:
                raise RunInputError(f"suite {suite.source}, part {episode.part!r}, episode {episode.index} "
                                    f"(seed {episode.seed}): options {episode.options!r}", str(exc)) from exc
    return len(groups)
