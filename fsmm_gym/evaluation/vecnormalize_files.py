"""The observation statistics of a saved SB3 ``VecNormalize``, read without running its code.

``VecNormalize.load`` unpickles the whole object; ``read_vecnormalize`` reads the file with the
restricted unpickler (``fsmm_gym.evaluation.safe_pickle``) and returns only what the leaderboard
applies before ``predict`` (``ObservationStats``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fsmm_gym.errors import ModelMismatchError
from fsmm_gym.evaluation.safe_pickle import Record, RestrictedUnpickler, numpy_modules, read_capped, with_numpy_aliases

MAX_STATS_BYTES = 2**20  # a VecNormalize file (FSMMContact-v0's: 1.6 KiB)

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
    if not isinstance(value, Record) or value.record_type != module_name:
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
    file's author chose. This reads the file with the restricted unpickler (``fsmm_gym.evaluation.safe_pickle``):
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
    raw = read_capped(path, MAX_STATS_BYTES, "VecNormalize statistics file")
    multiarray, numeric = numpy_modules()
    callables = with_numpy_aliases({(obj.__module__, obj.__name__): obj for obj in (
        np.dtype, multiarray.scalar, numeric._frombuffer)})
    callables.update(with_numpy_aliases({(multiarray.__name__, "_reconstruct"): _empty_array}))
    try:
        value = RestrictedUnpickler(raw, callables, (np.ndarray,), VECNORMALIZE_RECORDS).decode()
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
