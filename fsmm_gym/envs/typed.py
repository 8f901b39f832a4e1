"""The ``gym.make`` kwargs of the contact envs as one typed signature, derived, never restated.

``FSMMContactEnv.__init__`` takes ``**kwargs``; each kwarg is a field of exactly one option group
(``fsmm_gym.envs.base.OPTION_GROUPS``: ``Timing``, ``TaskOptions``, ``CoreOptions``, each validating
its own values), where its type, default and meaning are stated once. ``TypedContactEnv`` carries
the signature built from those fields and the face's own kwargs (trace and rendering), so that
``help()`` and ``inspect.signature`` show every kwarg with its type and default.
"""

from __future__ import annotations

import inspect
from dataclasses import MISSING, fields
from typing import Any

from fsmm_gym.envs.base import OPTION_GROUPS, FSMMContactEnv


def options_signature() -> inspect.Signature:
    """``(self, *, <every option field>, <the face's own kwargs>)`` with their annotations and defaults."""
    params = [inspect.Parameter("self", inspect.Parameter.POSITIONAL_OR_KEYWORD)]
    for group in OPTION_GROUPS:
        for f in fields(group):
            default = f.default if f.default is not MISSING else inspect.Parameter.empty
            params.append(inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY, default=default, annotation=f.type))
    face = inspect.signature(FSMMContactEnv.__init__).parameters
    params += [p for name, p in face.items() if p.kind is inspect.Parameter.KEYWORD_ONLY]
    return inspect.Signature(params)


class TypedContactEnv(FSMMContactEnv):
    """``FSMMContactEnv`` whose ``__init__`` shows every kwarg (``options_signature``; see the env docstrings)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)

    __init__.__signature__ = options_signature()  # type: ignore[attr-defined]
