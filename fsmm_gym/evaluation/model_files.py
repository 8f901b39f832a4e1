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
  ``ModelMismatchError`` naming it (torch's ``size mismatch for <tensor>``). To act, only the
  actor's tensors are needed: ``load_actor_layers`` reads them with the same checks and builds
  no SB3 model.
"""

from __future__ import annotations

import base64
import copy
import io
import json
import warnings
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from fsmm_gym.errors import ModelMismatchError
from fsmm_gym.evaluation.safe_pickle import (RestrictedUnpickler, byte_count, numpy_modules, read_capped,
                                             with_numpy_aliases)

MAX_MODEL_BYTES = 256 * 2**20  # the file, and its members unpacked together (the shipped models: < 0.3 MiB)
MAX_COMPRESSION_RATIO = 100  # unpacked / packed, for members over RATIO_CHECK_BYTES (torch weights: ~1.1)
RATIO_CHECK_BYTES = 2**20
_ARCHITECTURE_KEYS = ("policy_class", "policy_kwargs")  # must decode: they define the network


def read_model_zip(path: Path) -> bytes:
    """The bytes of the model file at ``path``, after checking its size and its members' sizes.

    Raises:
        ModelMismatchError: The file is missing, too large, not a zip, or a member unpacks
            to more than the caps allow (the message names the member and its size).
    """
    raw = read_capped(path, MAX_MODEL_BYTES, "model file")
    try:
        with zipfile.ZipFile(io.BytesIO(raw)) as archive:
            members = archive.infolist()
    except zipfile.BadZipFile as exc:
        raise ModelMismatchError(f"{path}: not a zip file ({exc})") from None
    total = 0
    for info in members:
        total += info.file_size
        if total > MAX_MODEL_BYTES:
            raise ModelMismatchError(f"{path}: member {info.filename!r} unpacks to {byte_count(info.file_size)} "
                                     f"(members so far {byte_count(total)}), over the {byte_count(MAX_MODEL_BYTES)} cap")
        if info.file_size > RATIO_CHECK_BYTES and info.file_size > MAX_COMPRESSION_RATIO * max(info.compress_size, 1):
            raise ModelMismatchError(f"{path}: member {info.filename!r} unpacks to {byte_count(info.file_size)} from "
                                     f"{info.compress_size} bytes, over {MAX_COMPRESSION_RATIO} times (a zip bomb?)")
    return raw


def _harmless_callables() -> dict[tuple[str, str], Any]:
    """``(module, name) -> object`` for the callables a model's pickles may use: harmless with any arguments."""
    import collections

    import torch.nn as nn
    from stable_baselines3.common import type_aliases, utils

    multiarray, numeric = numpy_modules()
    objects = (collections.deque, np.dtype, multiarray.scalar, numeric._frombuffer, nn.ReLU, nn.Tanh, nn.ELU,
               nn.LeakyReLU, utils.FloatSchedule, utils.ConstantSchedule, utils.LinearSchedule,
               type_aliases.TrainFreq, type_aliases.TrainFrequencyUnit)
    return with_numpy_aliases({(obj.__module__, obj.__name__): obj for obj in objects})


def _reference_classes(sb3_class: type) -> tuple[type, ...]:
    """The classes a model's pickles may name by reference only: its ``MlpPolicy`` and SB3's buffers."""
    from stable_baselines3.common.buffers import ReplayBuffer, RolloutBuffer

    return sb3_class.policy_aliases["MlpPolicy"], ReplayBuffer, RolloutBuffer


def _decode(item: dict[str, Any], callables: dict[tuple[str, str], Any], references: tuple[type, ...]) -> Any:
    """Decode one ``:serialized:`` value; raises ``pickle.UnpicklingError`` (or a decoding error) if it is unsafe."""
    blob = base64.b64decode(str(item[":serialized:"]).encode(), validate=True)
    return RestrictedUnpickler(blob, callables, references).decode()


def _space_bounds(text: Any, size: int) -> np.ndarray | None:
    """The bounds of a saved Box from the JSON's printed array (``'[-1. -1.]'``); None if not readable."""
    try:
        values = np.array([float(v) for v in str(text).replace("[", " ").replace("]", " ").split()])
    except ValueError:  # numpy printed a summary ("...") of a large array
        return None
    return values if values.size == size else None


def _space_mismatch(path: Path, which: str, saved: Any, expected: Any) -> str | None:
    """How the JSON's description of a saved Box space differs from the env's space, or None.

    Raises:
        ModelMismatchError: The description is not a readable Box space.
    """
    if not isinstance(saved, dict) or "Box" not in str(saved.get(":type:")) or not isinstance(saved.get("_shape"), list):
        raise ModelMismatchError(f"{path}: the model's {which} is not a readable Box space ({str(saved)[:200]})")
    shape = tuple(saved["_shape"])
    if shape != expected.shape:
        return f"model {which} of shape {shape} does not match the env's {expected}"
    for bound in ("low", "high"):
        values = _space_bounds(saved.get(bound), int(np.prod(shape)))
        if values is not None and not np.allclose(values, np.ravel(getattr(expected, bound)), rtol=1e-5):
            return f"model {which} {bound} {saved.get(bound)} does not match the env's {expected}"
    return None


def _data(path: Path, data_json: str) -> dict[str, Any]:
    """A model's ``data`` member as a dict."""
    try:
        data = json.loads(data_json)
    except json.JSONDecodeError as exc:
        raise ModelMismatchError(f"{path}: its 'data' member is not JSON ({exc})") from None
    if not isinstance(data, dict):
        raise ModelMismatchError(f"{path}: its 'data' member is not a JSON object")
    return data


def _spaces_mismatch(path: Path, data: dict[str, Any], env: Any) -> str | None:
    """How the saved spaces of a model's ``data`` differ from ``env``'s (the first that differs), or None."""
    for which in ("observation_space", "action_space"):
        mismatch = _space_mismatch(path, which, data.get(which), getattr(env, which))
        if mismatch is not None:
            return mismatch
    return None


def safe_custom_objects(sb3_class: type, path: Path, data_json: str, env: Any) -> dict[str, Any]:
    """A ``custom_objects`` value for every ``:serialized:`` key of a model's ``data`` (module docstring)."""
    data = _data(path, data_json)
    mismatch = _spaces_mismatch(path, data, env)
    if mismatch is not None:
        raise ModelMismatchError(f"{path}: {mismatch}")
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


def _data_json(path: Path, raw: bytes) -> str:
    """The text of the ``data`` member of the model file ``raw`` (read from ``path``)."""
    with zipfile.ZipFile(io.BytesIO(raw)) as archive:
        if "data" not in archive.namelist():
            raise ModelMismatchError(f"{path}: no 'data' member, not a stable-baselines3 model file")
        try:
            return archive.read("data").decode()
        except Exception as exc:  # a bad CRC, deflate stream, compression method or encoding
            raise ModelMismatchError(f"{path}: its 'data' member cannot be read ({exc})") from None


def saved_spaces_mismatch(path: Path, env: Any) -> str | None:
    """How the spaces a model file describes (in plain JSON) differ from ``env``'s, or None where they
    fit; nothing else is loaded (no torch, no SB3: which envs a model fits, before any is built).

    Raises:
        ModelMismatchError: Naming ``path``: the file or its description of the spaces cannot be read.
    """
    return _spaces_mismatch(path, _data(path, _data_json(path, read_model_zip(path))), env)


# where each algorithm's MlpPolicy keeps its deterministic actor: hidden layers, output layer, default activation,
# whether the output is squashed by tanh (SAC) rather than clipped (PPO)
_ACTOR_LAYERS = {"PPO": ("mlp_extractor.policy_net", "action_net", "Tanh", False),
                 "SAC": ("actor.latent_pi", "actor.mu", "ReLU", True)}


def load_actor_layers(sb3_class: type, path: Path,
                      env: Any) -> tuple[list[tuple[np.ndarray, np.ndarray, str]], bool, Any]:
    """The deterministic actor of an SB3 PPO or SAC model file, read from its weights without building
    the model (no optimizer, no critic; ~7x faster than ``load_sb3_zip``): ``(layers, squash, action_space)``,
    each layer ``(weight (out, in), bias (out,), activation name)``, input first, the last one linear;
    ``squash``: the output goes through tanh (SAC) rather than a clip (PPO).

    The file is checked as ``load_sb3_zip`` checks it (sizes, spaces, policy class, no code run) and
    ``policy.pth`` is read with ``torch.load(weights_only=True)``; the hidden layers are those of the
    state dict and take ``policy_kwargs["activation_fn"]`` (SB3's default where none is saved).

    Raises:
        ModelMismatchError: Naming ``path``: as ``load_sb3_zip``, or the actor is not an MLP of
            ReLU or Tanh layers on the flattened observation, or its shapes do not fit ``env``.
    """
    import torch

    if sb3_class.__name__ not in _ACTOR_LAYERS:
        raise ModelMismatchError(f"{path}: only SB3 SAC and PPO MLP actors can be evaluated, not {sb3_class.__name__}")
    raw = read_model_zip(path)
    custom = safe_custom_objects(sb3_class, path, _data_json(path, raw), env)
    kwargs = custom.get("policy_kwargs") or {}
    hidden, head, default_activation, squash = _ACTOR_LAYERS[sb3_class.__name__]
    extractor = kwargs.get("features_extractor_class")
    if extractor is not None and getattr(extractor, "__name__", None) != "FlattenExtractor":
        raise ModelMismatchError(f"{path}: feature extractor {extractor} is not supported (FlattenExtractor only)")
    activation = getattr(kwargs.get("activation_fn"), "__name__", default_activation)
    if activation not in ("ReLU", "Tanh"):
        raise ModelMismatchError(f"{path}: activation {activation} is not supported (ReLU or Tanh)")
    try:
        with zipfile.ZipFile(io.BytesIO(raw)) as archive:
            state = torch.load(io.BytesIO(archive.read("policy.pth")), map_location="cpu", weights_only=True)
        indices = sorted({int(k[len(hidden) + 1:].split(".")[0]) for k in state if k.startswith(hidden + ".")})
        layers = [(state[f"{hidden}.{i}.weight"].numpy(), state[f"{hidden}.{i}.bias"].numpy(), activation)
                  for i in indices]
        layers.append((state[f"{head}.weight"].numpy(), state[f"{head}.bias"].numpy(), "identity"))
    except Exception as exc:  # a missing member or tensor, a foreign pickle: torch and zipfile raise many types
        raise ModelMismatchError(f"{path}: its actor's weights cannot be read ({type(exc).__name__}: {exc})") from None
    sizes = [int(np.prod(env.observation_space.shape))] + [w.shape[0] for w, _, _ in layers]
    if any(w.shape != (out, inp) or b.shape != (out,) for (w, b, _), inp, out in zip(layers, sizes, sizes[1:])) \
            or sizes[-1] != int(np.prod(env.action_space.shape)):
        raise ModelMismatchError(f"{path}: the actor's layers {[tuple(w.shape) for w, _, _ in layers]} do not "
                                 f"map the env's {env.observation_space.shape} observation to its {env.action_space.shape} action")
    return layers, squash, custom["action_space"]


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
    custom = safe_custom_objects(sb3_class, path, _data_json(path, raw), env)
    try:
        return sb3_class.load(io.BytesIO(raw), env=env if attach_env else None, device=device,
                              custom_objects=custom, **load_kwargs)
    except Exception as exc:  # SB3 and torch raise many types for foreign or corrupt files
        raise ModelMismatchError(f"{path}: cannot be loaded as a {sb3_class.__name__} model "
                                 f"({type(exc).__name__}: {exc})") from None
