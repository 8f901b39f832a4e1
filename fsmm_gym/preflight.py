"""Checks a command runs before any work: extras installed, env id known, output folders writable.

Each raises a named ``fsmm_gym.errors`` exception, which ``fsmm`` prints as one line with exit
code 2, so that a typo or a read-only folder is reported at once rather than as a traceback
after minutes of simulation.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path

from fsmm_gym.errors import MissingExtraError, UnknownParameterError, UnwritableOutputError
from fsmm_gym.identity import ENV_IDS

# import names that the code behind each extra needs (pyproject's [project.optional-dependencies])
TRAIN_MODULES = ("torch", "stable_baselines3", "tensorboard")
SB3_MODULES = ("torch", "stable_baselines3")


def require_extra(extra: str, feature: str, modules: tuple[str, ...]) -> None:
    """Check that the modules of an extra import (the command needs them right after).

    Args:
        extra: The pyproject extra that provides them (for example ``"train"``).
        feature: What needs them, for the message (for example ``"fsmm train"``).
        modules: Their import names.

    Raises:
        MissingExtraError: Some of ``modules`` are not installed; the message lists them and
            the ``pip install`` line that adds the extra.
    """
    missing = []
    for name in modules:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError:
            missing.append(name)
    if missing:
        raise MissingExtraError(extra, feature, missing)


def check_env_id(env_id: str, known: tuple[str, ...] = ENV_IDS) -> str:
    """Return ``env_id`` if it is one of ``known`` (default: ``fsmm_gym.ENV_IDS``, the benchmark's envs).

    Raises:
        UnknownParameterError: ``env_id`` is not in ``known``; the message lists them.
    """
    if env_id not in known:
        raise UnknownParameterError(env_id, known, where="env id")
    return env_id


def check_writable_dir(path: str | Path, option: str = "--out") -> None:
    """Check that the folder ``path`` exists and is writable, or can be created; create nothing.

    A command writes its outputs at the end (atomically), so it checks this before any work.

    Args:
        path: The folder given on the command line.
        option: The option that gave it, for the message.

    Raises:
        UnwritableOutputError: The nearest existing folder on ``path`` is a file, or the
            process may not write in it (permissions, read-only file system).
    """
    folder = Path(path)
    existing = next(p for p in (folder, *folder.parents) if p.exists())
    if not existing.is_dir():
        raise UnwritableOutputError(option, folder, f"{str(existing)!r} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise UnwritableOutputError(option, folder, f"no permission to write in {str(existing)!r}")
