"""Policies the evaluation runs: zero residuals, SB3 actors with a batch-invariant forward pass, and
SB3 actors trained under ``VecNormalize`` (``NormalizedObservations``).

The leaderboard steps a whole suite in lockstep and calls ``predict`` once per agent step on
the batch of observations. Torch's batched matrix products round differently at different
batch sizes (about 1e-7 in the action), which would make an episode's result depend on the
batch it ran in. ``MLPActor`` therefore runs an SB3 actor's deterministic forward pass itself:
the same float32 layers, but every output element is a sequential sum over its inputs in a
fixed order, one observation at a time, so each observation's action is the same bits at any
batch size (``tests/test_leaderboard.py``). It supports the MLP actors that
``fsmm train`` makes: SAC (``tanh(mu(latent_pi(obs)))``) and PPO (``action_net(policy_net(obs))``,
clipped to the action space), with ReLU or tanh activations.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from numba import njit

from fsmm_gym.errors import ModelMismatchError
from fsmm_gym.evaluation.model_files import load_actor_layers
from fsmm_gym.evaluation.vecnormalize_files import ObservationStats

ACT_IDENTITY, ACT_RELU, ACT_TANH = 0, 1, 2


class ZeroPolicy:
    """The policy of an analytical entry: always a zero residual (one row per observation)."""

    def __init__(self, action_space: gym.spaces.Box) -> None:
        self.action_space = action_space

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation)
        shape = self.action_space.shape if obs.ndim == 1 else (obs.shape[0], *self.action_space.shape)
        return np.zeros(shape, dtype=self.action_space.dtype), state


@njit(cache=True)
def _dense(x, weight, bias, activation):
    """``act(W x + b)`` for every row of ``x``, each sum taken in input order (batch-invariant)."""
    out = np.empty((x.shape[0], weight.shape[0]), np.float32)
    for r in range(x.shape[0]):
        for j in range(weight.shape[0]):
            acc = np.float32(0.0)
            for i in range(weight.shape[1]):
                acc += weight[j, i] * x[r, i]
            acc += bias[j]
            if activation == ACT_RELU:
                acc = max(acc, np.float32(0.0))
            elif activation == ACT_TANH:
                acc = np.float32(np.tanh(acc))
            out[r, j] = acc
    return out


class MLPActor:
    """The deterministic actor of an SB3 SAC or PPO model as float32 layers (module docstring).

    Args:
        layers: ``(weight (out, in), bias (out,), activation)`` per layer, input first.
        squash: Apply tanh to the output (SAC) rather than clip it to ``[low, high]`` (PPO).
        action_space: The model's action space.
    """

    def __init__(self, layers: list[tuple[np.ndarray, np.ndarray, int]], squash: bool, action_space: gym.spaces.Box):
        self.layers = [(np.ascontiguousarray(w, np.float32), np.ascontiguousarray(b, np.float32), a)
                       for w, b, a in layers]
        self.squash, self.action_space = squash, action_space
        self.low, self.high = action_space.low.astype(np.float32), action_space.high.astype(np.float32)

    @classmethod
    def from_sb3(cls, model: Any) -> "MLPActor":
        """Extract the actor of a loaded SB3 SAC or PPO model.

        Raises:
            ModelMismatchError: For another algorithm, a non-MLP feature extractor or an
                unsupported layer.
        """
        import torch.nn as nn

        policy = model.policy
        if hasattr(policy, "actor") and hasattr(policy.actor, "mu"):  # SAC
            modules, head, squash = list(policy.actor.latent_pi), policy.actor.mu, True
            extractor = policy.actor.features_extractor
        elif hasattr(policy, "mlp_extractor") and hasattr(policy, "action_net"):  # PPO
            modules, head, squash = list(policy.mlp_extractor.policy_net), policy.action_net, False
            extractor = policy.pi_features_extractor
        else:
            raise ModelMismatchError(f"{type(model).__name__}: only SB3 SAC and PPO MLP actors can be evaluated")
        if type(extractor).__name__ != "FlattenExtractor":
            raise ModelMismatchError(f"{type(model).__name__}: feature extractor {type(extractor).__name__} "
                                     "is not supported (FlattenExtractor only)")
        layers: list[tuple[np.ndarray, np.ndarray, int]] = []
        for module in [*modules, head]:
            if isinstance(module, nn.Linear):
                layers.append((module.weight.detach().cpu().numpy(), module.bias.detach().cpu().numpy(), ACT_IDENTITY))
            elif isinstance(module, (nn.ReLU, nn.Tanh)) and layers and layers[-1][2] == ACT_IDENTITY:
                w, b, _ = layers[-1]
                layers[-1] = (w, b, ACT_RELU if isinstance(module, nn.ReLU) else ACT_TANH)
            else:
                raise ModelMismatchError(f"{type(model).__name__}: actor layer {module} is not supported")
        return cls(layers, squash, model.action_space)

    @classmethod
    def from_file(cls, algo: str, path: Path, env: Any) -> "MLPActor":
        """The actor of an SB3 SAC or PPO model file for ``env``'s spaces, read from its weights
        (``fsmm_gym.evaluation.model_files.load_actor_layers``: the same layers as ``from_sb3`` of the
        loaded model, without building it)."""
        import stable_baselines3 as sb3

        layers, squash, action_space = load_actor_layers(getattr(sb3, algo.upper()), path, env)
        codes = {"identity": ACT_IDENTITY, "ReLU": ACT_RELU, "Tanh": ACT_TANH}
        return cls([(w, b, codes[a]) for w, b, a in layers], squash, action_space)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """SB3-style ``predict``: deterministic actions for one observation or a batch."""
        obs = np.asarray(observation, dtype=np.float32)
        x = obs.reshape(1, -1) if obs.ndim == 1 else obs.reshape(obs.shape[0], -1)
        for w, b, act in self.layers:
            x = _dense(x, w, b, act)
        if self.squash:  # SB3's unscale_action of tanh's [-1, 1]
            x = self.low + (np.float32(0.5) * (np.tanh(x) + np.float32(1.0)) * (self.high - self.low))
        else:
            x = np.clip(x, self.low, self.high)
        return (x[0] if obs.ndim == 1 else x), state


class NormalizedObservations:
    """A policy trained under SB3's ``VecNormalize``: it sees the observations normalized with the
    saved statistics (``fsmm_gym.evaluation.vecnormalize_files.read_vecnormalize``), as it did in training.

    Args:
        policy: The policy (an ``MLPActor``).
        stats: The statistics of its ``vecnormalize.pkl``.
    """

    def __init__(self, policy: Any, stats: ObservationStats) -> None:
        self.policy, self.stats = policy, stats

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """``policy.predict`` of the normalized observation(s)."""
        return self.policy.predict(self.stats.normalize(observation), state=state, episode_start=episode_start,
                                   deterministic=deterministic)
