"""Named exceptions raised by fsmm_gym.

Every error says which value was wrong and why, so that a bad configuration is
caught before any simulation runs.
"""

from __future__ import annotations

import math


def _rebuild(cls: type[BaseException], args: tuple) -> BaseException:
    """Unpickle an error without calling its ``__init__`` (whose arguments differ from ``args``)."""
    error = cls.__new__(cls, *args)
    error.args = args  # OSError.__new__ leaves them to an overridden __init__
    return error


class FSMMError(Exception):
    """Base class of every error raised on purpose by fsmm_gym.

    Errors pickle by their message (``args``) and attributes, not by ``__init__``'s
    arguments, so that subclasses taking several arguments cross process boundaries
    (``ProcessPoolExecutor`` workers) intact.
    """

    def __reduce__(self) -> tuple:
        return _rebuild, (type(self), self.args), self.__dict__


class InvalidParameterError(FSMMError, ValueError):
    """A physical or configuration parameter is out of its valid domain.

    Args:
        name: The parameter's name (for example ``"wall_stiffness"``).
        value: The offending value.
        reason: Why it is invalid (for example ``"must be > 0"``).
    """

    def __init__(self, name: str, value: object, reason: str) -> None:
        self.name = name
        self.value = value
        self.reason = reason
        super().__init__(f"invalid {name}={value!r}: {reason}")


def require_positive_number(name: str, value: object, reason: str = "must be a finite number > 0") -> None:
    """Raise ``InvalidParameterError(name, value, reason)`` unless ``value`` is a finite real number
    > 0 (an ``int`` or ``float``, not a ``bool``)."""
    try:
        ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value) and value > 0
    except OverflowError:  # an int too large for a float
        ok = False
    if not ok:
        raise InvalidParameterError(name, value, reason)


class UnknownParameterError(FSMMError, KeyError):
    """A parameter, option or config key name is not recognised."""

    def __init__(self, name: str, known: list[str] | tuple[str, ...], where: str = "parameter") -> None:
        self.name = name
        self.known = tuple(sorted(known))
        super().__init__(f"unknown {where} {name!r}; known names: {', '.join(self.known)}")

    def __str__(self) -> str:  # KeyError quotes its message otherwise
        return str(self.args[0])


class ConflictingParametersError(FSMMError, ValueError):
    """Two parameters were pinned that determine the same quantity."""


class InvalidActionError(FSMMError, ValueError):
    """An action contains NaN or infinite values, or has the wrong shape."""


class ControllerMismatchError(FSMMError, TypeError):
    """A controller was given to an environment it does not fit."""


class ConfigFileError(FSMMError, ValueError):
    """A YAML configuration file is malformed; the message names the file and field."""

    def __init__(self, path: str, field: str | None, reason: str) -> None:
        self.path = path
        self.field = field
        where = f"{path}" + (f", field {field!r}" if field else "")
        super().__init__(f"{where}: {reason}")


class OutputWriteError(FSMMError, OSError):
    """An output file cannot be written (read-only folder, full disk); the message names it.

    Raised by the atomic writes of ``fsmm_gym.io``, which leave the old file (or none) in
    place and no temporary file behind.
    """

    def __init__(self, path: str, reason: str) -> None:
        self.path = path
        self.reason = reason
        super().__init__(f"cannot write {path}: {reason}")


class TraceError(FSMMError, ValueError):
    """An episode trace is malformed, missing from the step infos, or too short for its metrics."""


class ControllerNotBoundError(FSMMError, RuntimeError):
    """A controller was used before ``bind(spec)`` gave it a rig (and its control period)."""


class FreeSpaceUnstableError(FSMMError, ValueError):
    """An admittance T(s) has poles in the open right half-plane before contact (k = 0).

    Contact-stability analysis assumes the end-effector is stable in free space; the
    message lists the offending poles.
    """

    def __init__(self, poles: object, what: str = "T(s)") -> None:
        self.poles = poles
        super().__init__(f"{what} is unstable in free space (wall stiffness 0): right half-plane poles {poles}")


class LagFilterDesignError(FSMMError, RuntimeError):
    """No lag filter Q(s) on the searched grid keeps contact stable over the base-parameter box."""


class ModelMismatchError(FSMMError, ValueError):
    """A saved model does not fit the env it is evaluated or trained on (spaces, algorithm)."""


class RunStateError(FSMMError, RuntimeError):
    """A training run's folder does not fit the requested run.

    For example a fresh run over a folder that already holds checkpoints (pass
    ``--resume`` or remove it), or a resume with another algorithm, baseline, seed or
    config than the run that wrote the checkpoints. The message names the folder.
    """


class MissingExtraError(FSMMError, ImportError):
    """A command or feature needs an optional dependency group (a pyproject extra) that is not installed.

    Args:
        extra: The extra's name (for example ``"train"``).
        feature: What needs it (for example ``"fsmm train"``).
        missing: The import names that were not found.
    """

    def __init__(self, extra: str, feature: str, missing: list[str] | tuple[str, ...]) -> None:
        self.extra = extra
        self.feature = feature
        self.missing = tuple(missing)
        super().__init__(f"{feature} needs the {extra!r} extra (not installed: {', '.join(self.missing)}); "
                         f"install it with: pip install 'fsmm-gym[{extra}]'")


class UnwritableOutputError(FSMMError, OSError):
    """An output path given on the command line cannot be created or written to.

    Args:
        option: The command-line option (for example ``"--out"``).
        path: The path that was given.
        reason: Why it cannot be written (the operating system's message).
    """

    def __init__(self, option: str, path: object, reason: str) -> None:
        self.option = option
        self.path = path
        self.reason = reason
        super().__init__(f"{option} {str(path)!r} is not a writable folder: {reason}")


class PhysicsBindingError(FSMMError, RuntimeError):
    """The compiled core cannot reach this MuJoCo build (library or ``mjData`` layout not as expected)."""


class BatchMismatchError(FSMMError, ValueError):
    """Arrays handed to the batched core do not match its batch size or layout; the message says which."""


class RenderingUnavailableError(FSMMError, RuntimeError):
    """A render mode cannot run here: no display for ``"human"``, or no OpenGL context offscreen.

    The message names the mode and what to do (for headless Linux: ``MUJOCO_GL=egl``, set
    before ``mujoco`` is first imported).
    """


class SubEnvAttributeError(FSMMError, AttributeError):
    """A vector env's sub-env cannot answer ``get_attr`` / ``set_attr`` / ``env_method`` for an attribute.

    Args:
        name: The attribute or method name.
        reason: Why (for example "not an attribute of a single env").
    """

    def __init__(self, name: str, reason: str) -> None:
        self.reason = reason
        super().__init__(f"sub-env attribute {name!r}: {reason}", name=name)  # AttributeError's own ``name``


class RunInputError(FSMMError, ValueError):
    """An input of a leaderboard run is invalid: found before its first episode runs.

    Args:
        where: What holds the bad input (for example ``"suite s.yaml, part randomized, episode 199"``).
        reason: The underlying error's message (which value and why).
    """

    def __init__(self, where: str, reason: str) -> None:
        self.where = where
        self.reason = reason
        super().__init__(f"{where}: {reason}")


class ClusterUnreachableError(FSMMError, ConnectionError):
    """A Ray cluster address (``--address``) cannot be reached or joined.

    Args:
        address: The address that was given (``host:port``, ``ray://host:port`` or ``auto``).
        reason: Why it cannot be used (the connection's or Ray's message).
    """

    def __init__(self, address: str, reason: str) -> None:
        self.address = address
        self.reason = reason
        super().__init__(f"--address {address!r}: cannot join a Ray cluster there: {reason}")


class ClusterMismatchError(FSMMError, RuntimeError):
    """A Ray worker runs other simulation sources than the driver, so its episodes would differ.

    Args:
        node: The worker node's IP address.
        expected: The driver's ``simulation_hash()``.
        got: The worker's.
    """

    def __init__(self, node: str, expected: str, got: str) -> None:
        self.node = node
        self.expected = expected
        self.got = got
        super().__init__(f"Ray worker on {node} has fsmm_gym simulation sources {got[:12]}, the driver "
                         f"{expected[:12]}: install the same fsmm_gym on every node")
