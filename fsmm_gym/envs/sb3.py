"""A stable-baselines3 ``VecEnv`` on the batched core (needs the ``train`` extra).

``FSMMVecEnv("FSMMContact-v0", num_envs=N, **env_kwargs)`` trains SB3 algorithms on N
episodes advanced together in one compiled call, instead of N Python envs. It keeps the contract
of SB3's ``DummyVecEnv`` of ``gym.make(env_id, **env_kwargs)``:

* a finished episode is reset at once, its last observation is in ``info["terminal_observation"]``
  and ``info["TimeLimit.truncated"]`` tells a time-limit end from a divergence;
* ``reset_infos[i]`` holds sub-env ``i``'s last reset info (``params``, ``time_s``, ``target_force``,
  as the single env's ``reset``), at ``reset()`` and at every autoreset;
* ``seed(s)`` gives sub-env ``i`` the seed ``s + i`` and ``set_options`` its options, both at the
  next ``reset()`` only (an autoreset uses neither), so its episodes are those of a single env;
* ``get_attr`` / ``set_attr`` / ``env_method`` answer per sub-env as a single env would
  (``SubEnv``), and refuse what a sub-env cannot answer with ``SubEnvAttributeError``;
* ``render_mode="rgb_array"`` makes ``get_images()`` a frame per sub-env, which SB3's ``render()``
  tiles (so ``VecVideoRecorder`` records them).

Actions must have shape (N, d) (nothing is reshaped; ``InvalidActionError``), stepping before
``reset()`` raises Gymnasium's ``ResetNeeded``, and N has the vector env's bounds
(``fsmm_gym.envs.vector``).
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.utils import seeding
from stable_baselines3.common.vec_env import VecEnv

from fsmm_gym.batch.core import checked_num_threads
from fsmm_gym.identity import ENV_IDS, EPISODE_STEPS, TASK_ENV_IDS
from fsmm_gym.envs.base import (SlotAttributes, SlotRendering, as_action, env_class, env_kwarg_names, env_metadata,
                                make_env_core, require, require_options, require_seed, reset_info)
from fsmm_gym.envs.vector import VECTOR_RENDER_MODES
from fsmm_gym.errors import SubEnvAttributeError
from fsmm_gym.sim.rendering import DEFAULT_SIZE

# What a single env has but a sub-env cannot give, and why.
REFUSED = {
    "core": "the sub-envs share one batched core of N slots (a single env's has one): read the VecEnv's `core`",
    "unwrapped": "a sub-env is a slot of the batched core, not an env object: read its attributes with get_attr",
    "env": "a sub-env is a slot of the batched core, not an env object: read its attributes with get_attr",
    "reset": "the sub-envs reset together: call the VecEnv's reset() (after seed() / set_options())",
    "step": "the sub-envs step together: call the VecEnv's step()",
    "close": "the sub-envs close together: call the VecEnv's close()",
    "record_trace": "FSMMVecEnv records no traces (use a single env with record_trace=True)",
}


def single_env_wrappers() -> tuple[type[gym.Wrapper], ...]:
    """The wrappers ``gym.make`` puts on a single env now (FSMMVecEnv applies both: time limit and
    ResetNeeded), read at each call: rl-zoo3 replaces ``gymnasium.wrappers.TimeLimit`` when imported."""
    return (gym.wrappers.TimeLimit, gym.wrappers.OrderEnforcing)

METHODS = ("render", "get_wrapper_attr", "has_wrapper_attr", "set_wrapper_attr")  # what env_method runs
RENDER_DEFAULTS = {"render_mode": None, "width": DEFAULT_SIZE, "height": DEFAULT_SIZE, "camera_name": None}


class SubEnv(SlotAttributes):
    """Sub-env ``i`` of an ``FSMMVecEnv`` as ``get_attr`` / ``set_attr`` / ``env_method`` see it.

    It has the attributes of ``gym.make(env_id, **kwargs)`` (``SlotAttributes``: ``model``, ``data``,
    ``params``, ``dt``, ...; and ``spec``, ``render_mode``, ``metadata``, ``controller``, the spaces,
    ``np_random``) and the methods ``render``, ``get_wrapper_attr``, ``has_wrapper_attr`` and
    ``set_wrapper_attr``. ``np_random`` is the sub-env's own generator (live: its resets and sensor
    noise draw from it), made from ``seed + i`` at a seeded reset, or from fresh entropy when read
    before any (as ``gymnasium.Env.np_random``); setting it replaces that generator. A name a
    single env lacks may be set and read back (as on DummyVecEnv's envs); the single env's
    attributes and kwargs cannot be set (they are fixed when the VecEnv is made).
    """

    def __init__(self, venv: FSMMVecEnv, slot: int) -> None:
        self._venv, self._slot, self._user = venv, slot, {}

    core = property(lambda self: self._venv.core)
    spec = property(lambda self: self._venv._spec, doc="What gym.make(env_id, **kwargs).spec would be.")
    render_mode = property(lambda self: self._venv.render_mode)
    metadata = property(lambda self: env_metadata(self.dt), doc="The single env's metadata.")
    controller = property(lambda self: self._venv.env_kwargs.get("controller"))
    contact_model = property(lambda self: self.core.model, doc="The contact model (fsmm_gym.tasks.models).")
    action_space = property(lambda self: self._venv.action_space)
    observation_space = property(lambda self: self._venv.observation_space)

    @property
    def np_random(self) -> np.random.Generator:
        """The sub-env's generator (class docstring)."""
        return self._venv._generator(self._slot)

    @property
    def np_random_seed(self) -> int:
        """The seed ``np_random`` was made from (-1 where it was set as a generator)."""
        self._venv._generator(self._slot)
        return self._venv._rng_seeds[self._slot]

    # -- what get_attr / set_attr / env_method call -----------------------------------------------
    def get_wrapper_attr(self, name: str) -> Any:
        """The value of attribute ``name`` (SubEnvAttributeError where a sub-env has none)."""
        if name in self._user:
            return self._user[name]
        self._check_public(name)
        if not isinstance(getattr(type(self), name, None), property) and name not in METHODS:
            kwarg = name in env_kwarg_names() or name in RENDER_DEFAULTS
            raise SubEnvAttributeError(name, "a constructor kwarg, not an attribute of a single env: read "
                                       f"get_attr('spec')[i].kwargs" if kwarg else
                                       f"not an attribute of a single {self._venv.env_id} env")
        return getattr(self, name)

    def has_wrapper_attr(self, name: str) -> bool:
        """Whether ``get_wrapper_attr(name)`` answers."""
        try:
            self.get_wrapper_attr(name)
        except SubEnvAttributeError:
            return False
        return True

    def set_wrapper_attr(self, name: str, value: Any) -> None:
        """Set ``np_random`` (a ``numpy.random.Generator``) or a name a single env lacks (class docstring).

        Raises:
            SubEnvAttributeError: For an attribute or constructor kwarg of the single env, or a private name.
            InvalidParameterError: For an ``np_random`` that is not a ``numpy.random.Generator``.
        """
        self._check_public(name)
        if name == "np_random":
            require("np_random", value, isinstance(value, np.random.Generator), "must be a numpy.random.Generator")
            self._venv._rngs[self._slot], self._venv._rng_seeds[self._slot] = value, -1
        elif hasattr(type(self), name) or name in env_kwarg_names() or name in RENDER_DEFAULTS:
            raise SubEnvAttributeError(name, "fixed when the FSMMVecEnv is made (the sub-envs share one batched "
                                       "core): make a new FSMMVecEnv with other kwargs")
        else:
            self._user[name] = value

    def render(self) -> np.ndarray | None:
        """The sub-env's current frame in ``render_mode`` (``FSMMContactEnv.render``)."""
        return self._venv._rendering.frame(self._slot)

    def method(self, name: str) -> Any:
        """The bound method ``name`` of ``env_method`` (SubEnvAttributeError for any other name)."""
        self._check_public(name)
        if name not in METHODS:
            raise SubEnvAttributeError(name, f"not a method a sub-env runs; its methods: {', '.join(METHODS)}")
        return getattr(self, name)

    @staticmethod
    def _check_public(name: str) -> None:
        """SubEnvAttributeError for a name that is not a string, is private, or is in ``REFUSED``."""
        if not isinstance(name, str) or name.startswith("_"):
            raise SubEnvAttributeError(str(name), "not a public attribute name")
        if name in REFUSED:
            raise SubEnvAttributeError(name, REFUSED[name])


class FSMMVecEnv(VecEnv):
    """N episodes of a registered FSMM env as one SB3 ``VecEnv``.

    Args:
        env_id: A registered id (``FSMMContact-v0`` or ``FSMMContact1D-v0``).
        num_envs: Number of sub-envs.
        max_episode_steps: Steps after which an episode is truncated (None: the env id's registered limit).
        num_threads: Threads that share each step's sub-envs (``BatchedCore.num_threads``): the same
            numbers at any count, faster on a free core (1: the calling thread alone).
        **kwargs: The env's constructor kwargs (shared by all sub-envs), render kwargs included:
            ``render_mode`` (None, ``"rgb_array"`` or ``"depth_array"``), ``width``, ``height``,
            ``camera_name`` as on the single env. ``record_trace`` is not offered.

    Attributes:
        env_kwargs: The kwargs as given (what ``get_attr("spec")[i].kwargs`` holds).
        core: The ``fsmm_gym.batch.core.BatchedCore`` of the N sub-envs.

    Raises:
        InvalidParameterError: For a bad id, kwarg or render mode.
        UnknownParameterError: For a kwarg that is not one of the env's.
    """

    def __init__(self, env_id: str, num_envs: int = 1, max_episode_steps: int | None = None, *, num_threads: int = 1,
                 **kwargs: Any) -> None:
        ids = (*ENV_IDS, *TASK_ENV_IDS)
        require("env_id", env_id, env_id in ids, f"must be one of {ids}")
        if max_episode_steps is None:  # the env id's registered time limit
            max_episode_steps = gym.spec(env_id).max_episode_steps or EPISODE_STEPS
        require("max_episode_steps", max_episode_steps, isinstance(max_episode_steps, int) and max_episode_steps >= 1,
                "must be an integer >= 1")
        self.env_kwargs = dict(kwargs)
        render = {k: kwargs.pop(k, default) for k, default in RENDER_DEFAULTS.items()}
        num_threads = checked_num_threads(num_threads)
        self.core = make_env_core(env_class(env_id), num_envs, kwargs)
        self.core.num_threads = num_threads
        self.env_id, self.max_episode_steps = env_id, max_episode_steps
        self._spec = dataclasses.replace(gym.spec(env_id), kwargs=dict(self.env_kwargs),
                                         max_episode_steps=max_episode_steps)
        self._rendering = SlotRendering(self.core, modes=VECTOR_RENDER_MODES, **render)
        self.render_mode = render["render_mode"]
        self._sub_envs = [SubEnv(self, i) for i in range(self.core.num_slots)]
        self.num_envs = self.core.num_slots  # VecEnv.__init__ reads get_attr("render_mode") before it sets this
        d = self.core.action_size
        super().__init__(self.core.num_slots, gym.spaces.Box(-np.inf, np.inf, (self.core.obs_size,), np.float32),
                         gym.spaces.Box(-1.0, 1.0, (d,), np.float32))
        self.metadata = {**self.metadata, "render_fps": env_metadata(self.core.timing.agent_dt)["render_fps"]}
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._rng_seeds: list[int | None] = [None] * self.num_envs
        self._elapsed = np.zeros(self.num_envs, np.int64)
        self._actions = np.zeros((self.num_envs, d))
        self._started = False  # reset() was called

    def seed(self, seed: int | None = None) -> list[int | None]:
        """Seed sub-env ``i`` with ``seed + i`` at the next reset (InvalidParameterError unless
        ``seed`` is None or an integer >= 0)."""
        return super().seed(require_seed("seed", seed))

    def set_options(self, options: list[dict] | dict | None = None) -> None:
        """Options of the next ``reset()`` (not of autoresets): one mapping for every sub-env, or a list
        of N (InvalidParameterError otherwise; SB3 reads a mapping that is not a ``dict`` as a list)."""
        if isinstance(options, list):
            require("options", options, len(options) == self.num_envs,
                    f"needs one mapping per sub-env ({self.num_envs})")
            for o in options:
                require_options(o)
        else:
            require("options", options, options is None or isinstance(options, dict),
                    "must be a dict of parameter names to values, or a list of one per sub-env")
        super().set_options(options)

    def _generator(self, i: int, seed: int | None = None) -> np.random.Generator:
        """Sub-env ``i``'s generator: made anew from ``seed`` if given (or if it has none yet, from entropy)."""
        if seed is not None or self._rngs[i] is None:
            self._rngs[i], self._rng_seeds[i] = seeding.np_random(seed)
        return self._rngs[i]

    def _reset_one(self, i: int, seed: int | None = None, options: Mapping[str, Any] | None = None) -> None:
        params = self.core.reset_slot(i, self._generator(i, seed), options or None)
        self.reset_infos[i] = reset_info(self.core, i, params)
        self._elapsed[i] = 0

    def reset(self) -> np.ndarray:
        """Reset every sub-env, with the seeds and options of ``seed`` and ``set_options`` (once)."""
        for i in range(self.num_envs):
            self._reset_one(i, self._seeds[i], self._options[i])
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
        """Step every sub-env with the actions of ``step_async``; reset those that end (no seed, no options).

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
        dones = r.terminated | truncated
        infos = core.slot_infos(r)
        obs = core.obs.copy()
        for i in np.flatnonzero(dones) if dones.any() else ():
            infos[i]["terminal_observation"] = obs[i].copy()
            infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not r.terminated[i])
            self._reset_one(int(i))
            obs[i] = core.obs[i]
        return obs, r.reward.astype(np.float32), dones, infos

    def get_images(self) -> list[np.ndarray | None]:
        """A frame per sub-env (``render_mode="rgb_array"``), which SB3's ``render()`` tiles; with another
        render mode a warning and N Nones, as ``DummyVecEnv``."""
        if self.render_mode != "rgb_array":
            warnings.warn(f"The render mode is {self.render_mode}, but get_images() needs 'rgb_array'")
            return [None] * self.num_envs
        return list(self._rendering.frames())

    def close(self) -> None:
        """Free the sub-envs' renderers (the core holds no processes or files)."""
        self._rendering.close()

    # -- VecEnv plumbing: per sub-env, as DummyVecEnv's single envs (SubEnv) ---------------------------
    def _targets(self, indices) -> list[SubEnv]:
        return [self._sub_envs[i] for i in self._get_indices(indices)]

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        """Attribute ``attr_name`` of each sub-env of ``indices`` (SubEnvAttributeError where a single env has none)."""
        return [env.get_wrapper_attr(attr_name) for env in self._targets(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        """Set attribute ``attr_name`` of each sub-env of ``indices`` (``SubEnv.set_wrapper_attr``)."""
        for env in self._targets(indices):
            env.set_wrapper_attr(attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        """Call method ``method_name`` of each sub-env of ``indices`` (``SubEnv.method``)."""
        return [env.method(method_name)(*method_args, **method_kwargs) for env in self._targets(indices)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices=None) -> list[bool]:
        """Per sub-env, whether ``gym.make`` would have wrapped a single env in ``wrapper_class``
        (``TimeLimit``, ``OrderEnforcing``; FSMMVecEnv applies both); False for any other wrapper."""
        require("wrapper_class", wrapper_class, isinstance(wrapper_class, type), "must be a wrapper class")
        wrapped = any(issubclass(w, wrapper_class) for w in single_env_wrappers())
        return [wrapped for _ in self._targets(indices)]
