"""A stable-baselines3 ``VecEnv`` on the batched core (needs the ``train`` extra).

``FSMMVecEnv("FSMMContact-v0", num_envs=N, **env_kwargs)`` trains SB3 algorithms on N
episodes advanced together in one compiled call, instead of N Python envs. It follows SB3's
conventions: a finished episode is reset at once, its last observation is in
``info["terminal_observation"]`` and ``info["TimeLimit.truncated"]`` tells a time-limit end
from a divergence. Sub-env ``i`` is seeded with ``seed + i`` (``VecEnv.seed``), so its episodes
are those of a single env with that seed. Actions must have shape (N, d) (nothing is reshaped;
``InvalidActionError``), stepping before ``reset()`` raises Gymnasium's ``ResetNeeded``, and N
has the vector env's bounds (``fsmm_gym.envs.vector``).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.utils import seeding
from stable_baselines3.common.vec_env import VecEnv

from fsmm_gym import EPISODE_STEPS
from fsmm_gym.envs.base import as_action, env_class, make_core, require, require_options, require_seed


class FSMMVecEnv(VecEnv):
    """N episodes of a registered FSMM env as one SB3 ``VecEnv``.

    Args:
        env_id: A registered id (``FSMMContact-v0`` or ``FSMMContact1D-v0``).
        num_envs: Number of sub-envs.
        max_episode_steps: Steps after which an episode is truncated.
        **kwargs: The env's constructor kwargs (shared by all sub-envs).
    """

    def __init__(self, env_id: str, num_envs: int = 1, max_episode_steps: int = EPISODE_STEPS, **kwargs: Any) -> None:
        import fsmm_gym  # noqa: F401  (registers the ids)

        require("env_id", env_id, env_id in fsmm_gym.ENV_IDS, f"must be one of {fsmm_gym.ENV_IDS}")
        require("max_episode_steps", max_episode_steps, isinstance(max_episode_steps, int) and max_episode_steps >= 1,
                "must be an integer >= 1")
        self.core = make_core(env_class(env_id).model, num_envs, **kwargs)
        self.env_id, self.max_episode_steps = env_id, max_episode_steps
        d = self.core.action_size
        self.render_mode = None
        super().__init__(int(num_envs), gym.spaces.Box(-np.inf, np.inf, (self.core.obs_size,), np.float32),
                         gym.spaces.Box(-1.0, 1.0, (d,), np.float32))
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._elapsed = np.zeros(self.num_envs, np.int64)
        self._actions = np.zeros((self.num_envs, d))
        self._started = False  # reset() was called

    def seed(self, seed: int | None = None) -> list[int | None]:
        """Seed sub-env ``i`` with ``seed + i`` at the next reset (InvalidParameterError unless
        ``seed`` is None or an integer >= 0)."""
        return super().seed(require_seed("seed", seed))

    def set_options(self, options: list[dict] | dict | None = None) -> None:
        """Options of the next reset: one mapping for every sub-env, or a list of N (InvalidParameterError
        otherwise; SB3 reads a mapping that is not a ``dict`` as a list)."""
        if isinstance(options, list):
            require("options", options, len(options) == self.num_envs,
                    f"needs one mapping per sub-env ({self.num_envs})")
            for o in options:
                require_options(o)
        else:
            require("options", options, options is None or isinstance(options, dict),
                    "must be a dict of parameter names to values, or a list of one per sub-env")
        super().set_options(options)

    def _reset_one(self, i: int) -> None:
        if self._seeds[i] is not None or self._rngs[i] is None:
            self._rngs[i], _ = seeding.np_random(self._seeds[i])
        self.core.reset_slot(i, self._rngs[i], self._options[i] or None)
        self._elapsed[i] = 0

    def reset(self) -> np.ndarray:
        """Reset every sub-env, with the seeds and options of ``seed`` and ``set_options`` (once)."""
        for i in range(self.num_envs):
            self._reset_one(i)
        self._started = True
        self._reset_seeds()
        self._reset_options()
        return self.core.obs.copy()

    def step_async(self, actions: np.ndarray) -> None:
        """Take the actions of the next ``step_wait``.

        Raises:
            InvalidActionError: For actions that are not real numbers of shape (N, d) (NaN and inf:
                at ``step_wait``).
        """
        self._actions = as_action(actions, (self.num_envs, self.core.action_size))

    def step_wait(self):
        """Step every sub-env with the actions of ``step_async``; reset those that end.

        Raises:
            gymnasium.error.ResetNeeded: Before the first ``reset``.
            InvalidActionError: For NaN or inf in the actions.
        """
        if not self._started:
            raise ResetNeeded("FSMMVecEnv stepped before reset(): call reset() first")
        core = self.core
        r = core.step(self._actions, self._rngs)
        self._elapsed += 1
        truncated = self._elapsed >= self.max_episode_steps
        dones = r.diverged | truncated
        infos = [core.slot_info(r, i) for i in range(self.num_envs)]
        obs = core.obs.copy()
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = obs[i].copy()
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not r.diverged[i])
            self._reset_one(int(i))
            obs[i] = core.obs[i]
        return obs, r.reward.astype(np.float32), dones, infos

    def close(self) -> None:
        """Nothing to release: the core holds no processes, files or render contexts."""

    # -- VecEnv plumbing (one core: every sub-env has the same attributes) ---------------------------
    def _indices(self, indices) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        return [indices] if isinstance(indices, int) else list(indices)

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        value = getattr(self, attr_name) if attr_name == "render_mode" else getattr(self.core, attr_name)
        return [value for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        raise AttributeError(f"FSMMVecEnv sub-envs share one core; cannot set {attr_name!r} per sub-env")

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        raise AttributeError(f"FSMMVecEnv has no per-sub-env method {method_name!r}")

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices=None) -> list[bool]:
        return [False for _ in self._indices(indices)]

