"""Loading stable-baselines3 model files (``model.zip``) without running code they carry.

An SB3 zip holds ``data`` (JSON; some of its values are cloudpickled, stored as
``{":serialized:": base64, ...}``), ``policy.pth`` (the torch state dict) and other ``.pth``
files. SB3's own ``load`` unpickles every ``:serialized:`` value with cloudpickle, and
unpickling can run any code the file's author chose: a model file is code. fsmm_gym loads
one (leaderboard entries and their preflight, ``fsmm train --resume``) like this:

* **Sizes first.** The file and the sum of its members' unpacked sizes are at most
  ``MAX_MODEL_BYTES``, and no member over 1 MiB unpacks more than ``MAX_COMPRESSION_RATIO``
  times its packed size (a zip bomb is refused before anything is unpacked). The file is
  read once, so what is checked is what is loaded.
* **No cloudpickle.** Every ``:serialized:`` value is handed to SB3 as a ``custom_objects``
  replacement, which SB3 then does not deserialize:

  - ``observation_space`` and ``action_space`` are (copies of) the env's, after the JSON's
    plain description of the saved spaces (type, shape, bounds) is checked against them;
  - every other value is decoded by a restricted unpickler whose ``find_class`` knows only
    callables that are harmless with any arguments (``collections.deque``, numpy's ``dtype``,
    scalars and ``frombuffer``, the torch activations ``fsmm train`` uses, SB3's schedules and
    ``TrainFreq``), and classes SB3 needs by reference only (the algorithm's ``MlpPolicy``
    and SB3's replay and rollout buffers), which a pickle gets as an inert marker it can
    neither call nor fill. Anything else (``os.system``, ``builtins.open``, a pickled
    function) stops the decoding before it is called;
  - ``policy_class`` must be the algorithm's ``MlpPolicy`` and ``policy_kwargs`` must decode
    (they define the architecture), else ``ModelMismatchError``; another value that does not
    decode (a custom learning-rate function, say) is replaced by None with a ``RuntimeWarning``.

* **Weights as tensors.** SB3 (2.9) reads the ``.pth`` members with
  ``torch.load(weights_only=True)`` into the architecture built from the decoded
  ``policy_kwargs`` and the env's spaces; a tensor of another shape is a
  ``ModelMismatchError`` naming it (torch's ``size mismatch for <tensor>``).
"""

from __future__ import annotations

import base64
import copy
import io
import json
import pickle
import warnings
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fsmm_gym.errors import ModelMismatchError

MAX_STATS_BYTES = 2**20  # a VecNormalize file (FSMMContact-v0's: 1.6 KiB)
MAX_MODEL_BYTES = 256 * 2**20  # the file, and its members unpacked together (the shipped models: < 0.3 MiB)
MAX_COMPRESSION_RATIO = 100  # unpacked / packed, for members over RATIO_CHECK_BYTES (torch weights: ~1.1)
RATIO_CHECK_BYTES = 2**20
_ARCHITECTURE_KEYS = ("policy_class", "policy_kwargs")  # must decode: they define the network


def _mib(n: int) -> str:
    """A byte count for a message: exact, and in MiB."""
    return f"{n} bytes ({n / 2**20:.1f} MiB)"


def _read_capped(path: Path, cap: int, what: str) -> bytes:
    """The bytes of the ``what`` at ``path`` if it is a file of at most ``cap`` bytes, else ModelMismatchError."""
    try:
        size = path.stat().st_size
        if size > cap:
            raise ModelMismatchError(f"{path}: the file is {_mib(size)}, over the {_mib(cap)} cap for a {what}")
        return path.read_bytes()
    except FileNotFoundError:
        raise ModelMismatchError(f"{path}: {what} not found") from None
    except IsADirectoryError:
        raise ModelMismatchError(f"{path}: is a folder, not a {what}") from None


def read_model_zip(path: Path) -> bytes:
    """The bytes of the model file at ``path``, after checking its size and its members' sizes.

    Raises:
        ModelMismatchError: The file is missing, too large, not a zip, or a member unpacks
            to more than the caps allow (the message names the member and its size).
    """
    raw = _read_capped(path, MAX_MODEL_BYTES, "model file")
    try:
        with zipfile.ZipFile(io.BytesIO(raw)) as archive:
            members = archive.infolist()
    except zipfile.BadZipFile as exc:
        raise ModelMismatchError(f"{path}: not a zip file ({exc})") from None
    total = 0
    for info in members:
        total += info.file_size
        if total > MAX_MODEL_BYTES:
            raise ModelMismatchError(f"{path}: member {info.filename!r} unpacks to {_mib(info.file_size)} "
                                     f"(members so far {_mib(total)}), over the {_mib(MAX_MODEL_BYTES)} cap")
        if info.file_size > RATIO_CHECK_BYTES and info.file_size > MAX_COMPRESSION_RATIO * max(info.compress_size, 1):
            raise ModelMismatchError(f"{path}: member {info.filename!r} unpacks to {_mib(info.file_size)} from "
                                     f"{info.compress_size} bytes, over {MAX_COMPRESSION_RATIO} times (a zip bomb?)")
    return raw


class _Reference:
    """What a pickle gets for a class it may name but not call or fill (no ``__call__``, no attributes)."""

    __slots__ = ()


def _with_numpy_aliases(table: dict[tuple[str, str], Any]) -> dict[tuple[str, str], Any]:
    """``table`` with each numpy entry under both module names: numpy 2 pickles say numpy._core, numpy < 2 numpy.core."""
    for (module, name), obj in list(table.items()):
        for old, new in (("numpy._core.", "numpy.core."), ("numpy.core.", "numpy._core.")):
            if module.startswith(old):
                table[(new + module[len(old):], name)] = obj
    return table


def _numpy_modules() -> tuple[Any, Any]:
    """numpy's ``multiarray`` and ``numeric`` modules (``numpy._core``, or ``numpy.core`` before numpy 2)."""
    try:
        from numpy._core import multiarray, numeric
    except ImportError:  # numpy < 2
        from numpy.core import multiarray, numeric
    return multiarray, numeric


def _harmless_callables() -> dict[tuple[str, str], Any]:
    """``(module, name) -> object`` for the callables a model's pickles may use: harmless with any arguments."""
    import collections

    import torch.nn as nn
    from stable_baselines3.common import type_aliases, utils

    multiarray, numeric = _numpy_modules()
    objects = (collections.deque, np.dtype, multiarray.scalar, numeric._frombuffer, nn.ReLU, nn.Tanh, nn.ELU,
               nn.LeakyReLU, utils.FloatSchedule, utils.ConstantSchedule, utils.LinearSchedule,
               type_aliases.TrainFreq, type_aliases.TrainFrequencyUnit)
    return _with_numpy_aliases({(obj.__module__, obj.__name__): obj for obj in objects})


def _reference_classes(sb3_class: type) -> tuple[type, ...]:
    """The classes a model's pickles may name by reference only: its ``MlpPolicy`` and SB3's buffers."""
    from stable_baselines3.common.buffers import ReplayBuffer, RolloutBuffer

    return sb3_class.policy_aliases["MlpPolicy"], ReplayBuffer, RolloutBuffer


class _Record:
    """What a pickle gets for a class or function it may name as a record: calling or instantiating
    it gives an object that holds the pickled state as attributes and runs none of the named
    code (``record_type`` says what it stood for)."""

    record_type: tuple[str, str] = ("", "")

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        """Ignore the arguments: a record's content is its pickled state."""

    def __setstate__(self, state: Any) -> None:
        """A pickled attribute dict becomes the attributes; any other state is kept as ``state``."""
        if isinstance(state, dict) and all(isinstance(k, str) for k in state):
            vars(self).update(state)
        else:
            self.state = state


def _record_class(module: str, name: str) -> type[_Record]:
    """A ``_Record`` subclass standing for ``module.name``."""
    return type(f"{name}Record", (_Record,), {"record_type": (module, name)})


class _RestrictedUnpickler(pickle.Unpickler):
    """Unpickles only plain data, ``callables``, inert markers of ``references`` and ``records``
    (instances of the classes they name rebuilt as ``_Record`` objects); see the module docstring."""

    def __init__(self, blob: bytes, callables: dict[tuple[str, str], Any], references: tuple[type, ...],
                 records: frozenset[tuple[str, str]] = frozenset()) -> None:
        super().__init__(io.BytesIO(blob))
        self.callables = callables
        self.references = {(c.__module__, c.__name__): c for c in references}
        self.records = {key: _record_class(*key) for key in records}
        self.markers: dict[_Reference, type] = {}

    def find_class(self, module: str, name: str) -> Any:
        if (module, name) in self.callables:
            return self.callables[(module, name)]
        if (module, name) in self.records:
            return self.records[(module, name)]
        if (module, name) in self.references:
            marker = _Reference()
            self.markers[marker] = self.references[(module, name)]
            return marker
        raise pickle.UnpicklingError(f"{module}.{name} is not on fsmm_gym's list of safe values")

    def decode(self) -> Any:
        """The unpickled value; a marker standing alone is its class."""
        value = self.load()
        return self.markers.get(value, value) if isinstance(value, _Reference) else value


def _decode(item: dict[str, Any], callables: dict[tuple[str, str], Any], references: tuple[type, ...]) -> Any:
    """Decode one ``:serialized:`` value; raises ``pickle.UnpicklingError`` (or a decoding error) if it is unsafe."""
    blob = base64.b64decode(str(item[":serialized:"]).encode(), validate=True)
    return _RestrictedUnpickler(blob, callables, references).decode()


def _space_bounds(text: Any, size: int) -> np.ndarray | None:
    """The bounds of a saved Box from the JSON's printed array (``'[-1. -1.]'``); None if not readable."""
    try:
        values = np.array([float(v) for v in str(text).replace("[", " ").replace("]", " ").split()])
    except ValueError:  # numpy printed a summary ("...") of a large array
        return None
    return values if values.size == size else None


def _check_space(path: Path, which: str, saved: Any, expected: Any) -> None:
    """Compare the JSON's description of a saved Box space with the env's space."""
    if not isinstance(saved, dict) or "Box" not in str(saved.get(":type:")) or not isinstance(saved.get("_shape"), list):
        raise ModelMismatchError(f"{path}: the model's {which} is not a readable Box space ({str(saved)[:200]})")
    shape = tuple(saved["_shape"])
    if shape != expected.shape:
        raise ModelMismatchError(f"{path}: model {which} of shape {shape} does not match the env's {expected}")
    for bound in ("low", "high"):
        values = _space_bounds(saved.get(bound), int(np.prod(shape)))
        if values is not None and not np.allclose(values, np.ravel(getattr(expected, bound)), rtol=1e-5):
            raise ModelMismatchError(f"{path}: model {which} {bound} {saved.get(bound)} does not match the env's {expected}")


def safe_custom_objects(sb3_class: type, path: Path, data_json: str, env: Any) -> dict[str, Any]:
    """A ``custom_objects`` value for every ``:serialized:`` key of a model's ``data`` (module docstring)."""
    try:
        data = json.loads(data_json)
    except json.JSONDecodeError as exc:
        raise ModelMismatchError(f"{path}: its 'data' member is not JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ModelMismatchError(f"{path}: its 'data' member is not a JSON object")
    for which in ("observation_space", "action_space"):
        _check_space(path, which, data.get(which), getattr(env, which))
    custom: dict[str, Any] = {which: copy.deepcopy(getattr(env, which)) for which in ("observation_space", "action_space")}
    callables, references = _harmless_callables(), _reference_classes(sb3_class)
    for key, item in data.items():
        if key in custom or not (isinstance(item, dict) and ":serialized:" in item):
            continue
        try:
            custom[key] = _decode(item, callables, references)
        except Exception as exc:  # pickle and base64 raise many types for refused or malformed values
            if key in _ARCHITECTURE_KEYS:
                raise ModelMismatchError(f"{path}: its {key} cannot be read safely ({type(exc).__name__}: {exc})") from None
            warnings.warn(f"{path}: ignored the model's pickled {key!r} ({exc}); fsmm_gym does not unpickle "
                          "code from model files", RuntimeWarning, stacklevel=3)
            custom[key] = None
    policy = sb3_class.policy_aliases["MlpPolicy"]
    if custom.get("policy_class") is not policy:
        raise ModelMismatchError(f"{path}: its policy_class is not {sb3_class.__name__}'s MlpPolicy "
                                 f"({policy.__module__}.{policy.__name__}); is it a {sb3_class.__name__} model?")
    return custom


def load_sb3_zip(sb3_class: type, path: Path, env: Any, *, attach_env: bool = False, device: str = "cpu",
                 **load_kwargs: Any) -> Any:
    """Load an SB3 model file for ``env``'s spaces without unpickling code (module docstring).

    Args:
        sb3_class: ``stable_baselines3.SAC`` or ``PPO``.
        path: The ``model.zip``.
        env: A gymnasium env or SB3 VecEnv: its spaces become the model's.
        attach_env: Hand ``env`` to the model (to continue training it).
        device: Torch device of the model.
        load_kwargs: More keyword arguments of SB3's ``load`` (``tensorboard_log``, ...).

    Raises:
        ModelMismatchError: Naming ``path``: the file is missing, too large, not an SB3 model
            of ``sb3_class``, holds values that cannot be read safely, or does not fit ``env``.
    """
    raw = read_model_zip(path)
    with zipfile.ZipFile(io.BytesIO(raw)) as archive:
        if "data" not in archive.namelist():
            raise ModelMismatchError(f"{path}: no 'data' member, not a stable-baselines3 model file")
        try:
            data_json = archive.read("data").decode()
        except Exception as exc:  # a bad CRC, deflate stream, compression method or encoding
            raise ModelMismatchError(f"{path}: its 'data' member cannot be read ({exc})") from None
    custom = safe_custom_objects(sb3_class, path, data_json, env)
    try:
        return sb3_class.load(io.BytesIO(raw), env=env if attach_env else None, device=device,
                              custom_objects=custom, **load_kwargs)
    except Exception as exc:  # SB3 and torch raise many types for foreign or corrupt files
        raise ModelMismatchError(f"{path}: cannot be loaded as a {sb3_class.__name__} model "
                                 f"({type(exc).__name__}: {exc})") from None


# What a VecNormalize file may hold besides plain data: numpy arrays, dtypes and scalars, and, as
# records (their pickled state only, none of their code), VecNormalize, its RunningMeanStd
# statistics, its copies of the spaces and their random generators (a seeded space pickles its
# numpy Generator, whose state is not used here).
_RANDOM = "numpy.random."
VECNORMALIZE_RECORDS = frozenset({
    ("stable_baselines3.common.vec_env.vec_normalize", "VecNormalize"),
    ("stable_baselines3.common.running_mean_std", "RunningMeanStd"),
    ("gymnasium.spaces.box", "Box"),
    *((_RANDOM + "_pickle", ctor) for ctor in ("__generator_ctor", "__bit_generator_ctor", "__randomstate_ctor")),
    *((_RANDOM + module, name) for module, name in (
        ("_mt19937", "MT19937"), ("_pcg64", "PCG64"), ("_pcg64", "PCG64DXSM"), ("_philox", "Philox"),
        ("_sfc64", "SFC64"), ("bit_generator", "SeedSequence"), ("bit_generator", "__pyx_unpickle_SeedSequence"))),
})


def _empty_array(subtype: Any, shape: Any, dtype: Any) -> np.ndarray:
    """numpy's ``_reconstruct`` for a statistics pickle: an empty array whatever it asks for; the
    pickle's next step (``ndarray.__setstate__``) sets shape, dtype and bytes, which it must carry."""
    return np.empty(0, dtype=np.uint8)


@dataclass(frozen=True)
class ObservationStats:
    """The observation statistics of a saved SB3 ``VecNormalize`` (``read_vecnormalize``)."""

    mean: np.ndarray
    var: np.ndarray
    clip_obs: float
    epsilon: float

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        """``clip((obs - mean) / sqrt(var + epsilon), -clip_obs, clip_obs)`` as float32, as
        ``VecNormalize.normalize_obs`` computes it."""
        scaled = (np.asarray(obs) - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(scaled, -self.clip_obs, self.clip_obs).astype(np.float32)


def _record_state(value: Any, module_name: tuple[str, str], path: Path, what: str) -> dict[str, Any]:
    """The pickled attributes of a record of ``module_name``; ModelMismatchError naming ``path`` otherwise."""
    if not isinstance(value, _Record) or value.record_type != module_name:
        raise ModelMismatchError(f"{path}: {what} is {type(value).__name__}, not a {'.'.join(module_name)}")
    return vars(value)


def _statistic(state: dict[str, Any], name: str, obs_dim: int, path: Path) -> np.ndarray:
    """``obs_rms.<name>``: a finite float array of shape (obs_dim,)."""
    value = state.get(name)
    if not isinstance(value, np.ndarray) or value.dtype.kind != "f" or value.shape != (obs_dim,):
        described = f"{value.dtype} array of shape {value.shape}" if isinstance(value, np.ndarray) else repr(value)[:80]
        raise ModelMismatchError(f"{path}: obs_rms.{name} is {described}; expected floats of shape ({obs_dim},), "
                                 "the env's observation")
    if not np.all(np.isfinite(value)) or (name == "var" and np.any(value < 0)):
        raise ModelMismatchError(f"{path}: obs_rms.{name} holds non-finite{' or negative' if name == 'var' else ''} "
                                 "values")
    return value.astype(np.float64)


def _scalar(state: dict[str, Any], name: str, path: Path, *, positive: bool) -> float:
    value = state.get(name)
    ok = isinstance(value, (int, float, np.floating)) and not isinstance(value, bool) and np.isfinite(value)
    if not ok or (value <= 0 if positive else value < 0):
        raise ModelMismatchError(f"{path}: {name} is {value!r}; expected a finite number {'>' if positive else '>='} 0")
    return float(value)


def read_vecnormalize(path: Path, obs_dim: int) -> ObservationStats | None:
    """The observation statistics of an SB3 ``VecNormalize.save`` file, read without running its code.

    ``VecNormalize.load`` unpickles the whole object, and unpickling can run any code the
    file's author chose. This reads the file with the restricted unpickler of model files:
    numpy arrays, dtypes and scalars, and ``VECNORMALIZE_RECORDS`` as inert records; anything
    else stops the decoding. The file is at most ``MAX_STATS_BYTES``.

    Args:
        path: The ``vecnormalize.pkl``.
        obs_dim: The env's observation size (the statistics must have it).

    Returns:
        The statistics, or None if the file normalizes no observations (``norm_obs=False``).

    Raises:
        ModelMismatchError: Naming ``path``: missing, too large, unsafe or malformed, a dict
            observation, or statistics of another size.
    """
    raw = _read_capped(path, MAX_STATS_BYTES, "VecNormalize statistics file")
    multiarray, numeric = _numpy_modules()
    callables = _with_numpy_aliases({(obj.__module__, obj.__name__): obj for obj in (
        np.dtype, multiarray.scalar, numeric._frombuffer)})
    callables.update(_with_numpy_aliases({(multiarray.__name__, "_reconstruct"): _empty_array}))
    try:
        value = _RestrictedUnpickler(raw, callables, (np.ndarray,), VECNORMALIZE_RECORDS).decode()
    except Exception as exc:  # pickle raises many types for refused or malformed data
        raise ModelMismatchError(f"{path}: cannot be read safely as VecNormalize statistics "
                                 f"({type(exc).__name__}: {exc})") from None
    state = _record_state(value, ("stable_baselines3.common.vec_env.vec_normalize", "VecNormalize"), path,
                          "the pickled object")
    if not isinstance(state.get("norm_obs"), (bool, np.bool_)):
        raise ModelMismatchError(f"{path}: norm_obs is {state.get('norm_obs')!r}, not True or False")
    if not state["norm_obs"]:
        return None
    rms = _record_state(state.get("obs_rms"), ("stable_baselines3.common.running_mean_std", "RunningMeanStd"), path,
                        "obs_rms (a dict observation's statistics?)")
    return ObservationStats(mean=_statistic(rms, "mean", obs_dim, path), var=_statistic(rms, "var", obs_dim, path),
                            clip_obs=_scalar(state, "clip_obs", path, positive=True),
                            epsilon=_scalar(state, "epsilon", path, positive=False))
