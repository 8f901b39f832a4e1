"""The native Gymnasium vector env: N episodes in one batched core, autoreset as Gymnasium 1.x defines it.

``gym.make_vec("FSMMContact-v0", num_envs=N, vectorization_mode="vector_entry_point")`` builds
this class. Sub-env ``i`` is the same episode sequence as a single env seeded with
``seed + i`` (each has its own generator), so a vector rollout equals N single rollouts. An
episode that ends (diverged: terminated; ``max_episode_steps``: truncated) is reset by the
*next* ``step`` call (``AutoresetMode.NEXT_STEP``): that call ignores the sub-env's action and
returns its reset observation with reward 0 and both flags False.

Input is checked as the single env checks it: actions of shape (N, d) exactly (nothing is
reshaped), ``ResetNeeded`` before a sub-env's first reset, seeds None, an int >= 0 or N such,
``options["reset_mask"]`` a (N,) bool array. N is at most ``fsmm_gym.batch.core.MAX_SLOTS`` and the
work of one step (N x physics steps per agent step) at most ``MAX_PHYSICS_STEPS_PER_CALL``.

``render_mode="rgb_array"`` (or ``"depth_array"``, with ``width``, ``height``, ``camera_name`` as on the
single env) makes ``render()`` return a tuple of N frames, one per sub-env, as Gymnasium's
``SyncVectorEnv`` does, so ``gymnasium.wrappers.vector.RecordVideo`` tiles them into a video.
Each sub-env is drawn by its own ``fsmm_gym.sim.rendering.SlotRenderer`` (an OpenGL context opened at
its first frame). ``"human"`` (N viewer windows) is not offered.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from fsmm_gym.batch.core import checked_num_threads
from fsmm_gym.envs.base import SlotRendering, as_action, require, require_options, require_seed
from fsmm_gym.sim.rendering import DEFAULT_SIZE

VECTOR_RENDER_MODES = ("rgb_array", "depth_array")  # offscreen: a frame per sub-env

class FSMMContactVectorEnv(VectorEnv):
    """N sub-envs of one FSMM model; each versioned env file sets ``env_class``.

    Args:
        num_envs: Number of sub-envs N.
        max_episode_steps: Steps after which an episode is truncated (None: the env id's limit).
        render_mode: None, ``"rgb_array"`` or ``"depth_array"`` (``render()`` returns N frames).
        width: Frame width, px.
        height: Frame height, px.
        camera_name: A camera of the model's MJCF; None for the default (``fsmm_gym.sim.rendering``).
        num_threads: Threads that share each step's sub-envs (``BatchedCore.num_threads``): the same
            numbers at any count, faster on a free core (1: the calling thread alone).
        **kwargs: The single env's constructor kwargs (shared by all sub-envs).

    Raises:
        InvalidParameterError: For a bad kwarg, or a render mode not in ``VECTOR_RENDER_MODES``.
    """

    metadata = {"render_modes": list(VECTOR_RENDER_MODES), "autoreset_mode": AutoresetMode.NEXT_STEP}
    env_class: type

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = None, *, render_mode: str | None = None,
                 width: int = DEFAULT_SIZE, height: int = DEFAULT_SIZE, camera_name: str | None = None,
                 num_threads: int = 1, **kwargs: Any) -> None:
        from fsmm_gym.envs.base import env_metadata, make_env_core

        max_episode_steps = self.env_class.episode_steps if max_episode_steps is None else max_episode_steps

        require("max_episode_steps", max_episode_steps,
                isinstance(max_episode_steps, int) and not isinstance(max_episode_steps, bool) and max_episode_steps >= 1,
                "must be an integer >= 1")
        num_threads = checked_num_threads(num_threads)
        self.core = make_env_core(self.env_class, num_envs, kwargs)
        self.core.num_threads = num_threads
        self.render_mode = render_mode
        self._rendering = SlotRendering(self.core, render_mode, width, height, camera_name, VECTOR_RENDER_MODES)
        self.metadata = {**self.metadata, "render_fps": env_metadata(self.core.timing.agent_dt)["render_fps"]}
        self.num_envs, self.max_episode_steps = int(num_envs), max_episode_steps
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(self.core.action_size,), dtype=np.float32)
        self.single_observation_space = spaces.Box(-np.inf, np.inf, shape=(self.core.obs_size,), dtype=np.float32)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._elapsed = np.zeros(self.num_envs, np.int64)
        self._autoreset = np.zeros(self.num_envs, np.bool_)
        self._started = np.zeros(self.num_envs, np.bool_)  # reset at least once
        self._options: Mapping[str, Any] | None = None

    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None):
        """Reset every sub-env (or those of ``options["reset_mask"]``); ``seed`` int gives sub-env i ``seed + i``.

        Raises:
            InvalidParameterError: For a seed that is not None, an integer >= 0 or one such per
                sub-env, options that are not a mapping, or a ``reset_mask`` that is not a bool
                array of shape (N,) with at least one True.
        """
        opts = dict(require_options(options) or {})
        mask = self._mask(opts.pop("reset_mask")) if "reset_mask" in opts else np.ones(self.num_envs, np.bool_)
        seeds = self._seeds(seed)
        for i in np.flatnonzero(mask):
            if seeds[i] is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(seeds[i])
        self._options = opts
        params = [self._reset_one(i) for i in np.flatnonzero(mask)]
        info: dict[str, Any] = {"params": np.array([None] * self.num_envs, dtype=object), "_params": mask.copy()}
        for i, p in zip(np.flatnonzero(mask), params):
            info["params"][i] = p
        return self.core.obs.copy(), info

    def _mask(self, mask: Any) -> np.ndarray:
        """``options["reset_mask"]`` as a (N,) bool array, or InvalidParameterError."""
        m = np.asarray(mask) if isinstance(mask, (np.ndarray, list, tuple)) else None
        require("reset_mask", mask, m is not None and m.dtype == np.bool_ and m.shape == (self.num_envs,),
                f"must be a bool array of shape ({self.num_envs},), one entry per sub-env")
        require("reset_mask", mask, bool(m.any()), "must select at least one sub-env")
        return m.copy()

    def _seeds(self, seed: Any) -> list[int | None]:
        """One seed per sub-env: None, ``seed + i`` for an int, or the sequence's (InvalidParameterError)."""
        if not isinstance(seed, (list, tuple, np.ndarray)):
            first = require_seed("seed", seed)
            return [None if first is None else first + i for i in range(self.num_envs)]
        require("seed", seed, len(seed) == self.num_envs, f"needs one seed per sub-env ({self.num_envs})")
        return [require_seed(f"seed[{i}]", s) for i, s in enumerate(seed)]

    def _reset_one(self, i: int) -> dict[str, float]:
        p = self.core.reset_slot(int(i), self._rngs[i], self._options)
        self._elapsed[i] = 0
        self._autoreset[i] = False
        self._started[i] = True
        return p

    def step(self, actions):
        """Step every sub-env (autoreset as the module docstring says).

        Raises:
            gymnasium.error.ResetNeeded: Before a sub-env's first reset.
            InvalidActionError: For ``actions`` that are not real numbers of shape (N, d), or NaN/inf
                in a sub-env that steps.
        """
        if not self._started.all():
            raise ResetNeeded(f"sub-envs {np.flatnonzero(~self._started).tolist()} were never reset: call reset() "
                              "before step()")
        a = as_action(actions, self.action_space.shape)
        resetting = self._autoreset.copy()
        stepping = ~resetting
        r = self.core.step(a, self._rngs, stepping)
        for i in np.flatnonzero(resetting):
            self._reset_one(i)
        self._elapsed[stepping] += 1
        terminated = r.terminated & stepping
        truncated = (self._elapsed >= self.max_episode_steps) & stepping  # as TimeLimit does
        reward = np.where(stepping, r.reward, 0.0)
        self._autoreset = terminated | truncated
        return self.core.obs.copy(), reward, terminated, truncated, self._info(r, stepping)

    def _info(self, r, stepping: np.ndarray) -> dict[str, Any]:
        info: dict[str, Any] = {}
        for key, value in self.core.step_info(r).items():
            info[key], info[f"_{key}"] = value, stepping.copy()
        return info

    def render(self) -> tuple[np.ndarray, ...] | None:
        """A frame per sub-env, in sub-env order (``render_mode``: RGB (height, width, 3) uint8 or depth
        (height, width) float32, m); without a render mode, a warning and None.

        Raises:
            RenderingUnavailableError: No OpenGL context (headless Linux: ``MUJOCO_GL=egl``).
        """
        return self._rendering.frames()

    def close_extras(self, **kwargs: Any) -> None:
        """Free the sub-envs' renderers."""
        self._rendering.close()
