"""The single-episode Gymnasium face of the batched core; each versioned env file sets the model.

``make_core(model, num_slots, **kwargs)`` validates the constructor kwargs shared by every
face (single env, vector env, SB3 ``VecEnv``) and builds the ``fsmm_gym.batch.core.BatchedCore``;
``FSMMContactEnv`` is a core with one slot. ``SlotAttributes`` (what a user reads of one slot:
``model``/``data``, ``params``, ``dt``, ...), ``SlotRendering`` (a ``SlotRenderer`` per slot) and
``reset_info`` are shared by the faces, so a sub-env of a vector face answers as a single env.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from fsmm_gym.batch.core import BatchedCore
from fsmm_gym.batch.options import CoreOptions
from fsmm_gym.batch.timing import Timing
from fsmm_gym.batch.kernel import O_REWARD
from fsmm_gym.checks import flag, require
from fsmm_gym.control.law import law_of
from fsmm_gym.errors import InvalidActionError, UnknownParameterError
from fsmm_gym.identity import EPISODE_STEPS
from fsmm_gym.sim.physics import ContactPhysics
from fsmm_gym.sim.rendering import DEFAULT_SIZE, RENDER_MODES, SlotRenderer, available_render_modes
from fsmm_gym.tasks.base import MAX_REWARD_WEIGHT, Task, TaskOptions
from fsmm_gym.tasks.contact_terms import REWARD_TERMS
from fsmm_gym.tasks.force_step import ContactTask
from fsmm_gym.tasks.models import ContactModel

__all__ = ["FSMMContactEnv", "MAX_REWARD_WEIGHT", "OPTION_GROUPS", "REWARD_TERMS", "SlotAttributes", "SlotRendering", "as_action",
           "env_class", "env_kwarg_names", "env_metadata", "make_core", "make_env_core", "require", "require_options", "require_seed",
           "reset_info"]


def env_class(env_id: str) -> type["FSMMContactEnv"]:
    """The single-env class registered as ``env_id`` (its ``contact_model`` builds the core)."""
    return gym.envs.registration.load_env_creator(gym.spec(env_id).entry_point)


OPTION_GROUPS = (Timing, TaskOptions, CoreOptions)  # every env kwarg is a field of exactly one


def env_kwarg_names() -> tuple[str, ...]:
    """The kwargs every face takes (the fields of ``OPTION_GROUPS``, less the render and trace kwargs)."""
    return tuple(f.name for group in OPTION_GROUPS for f in fields(group))


def split_options(kwargs: Mapping[str, Any]) -> tuple[Timing, TaskOptions, CoreOptions]:
    """The env kwargs as the three option groups, each validated by its own constructor.

    Raises:
        UnknownParameterError: For a kwarg that is a field of no group.
        InvalidParameterError: For a kwarg of the wrong type or out of its domain.
    """
    group_of = {f.name: group for group in OPTION_GROUPS for f in fields(group)}
    for name in kwargs:
        if name not in group_of:
            raise UnknownParameterError(name, env_kwarg_names(), where="env kwarg")
    timing, task_options, core_options = (group(**{k: v for k, v in kwargs.items() if group_of[k] is group})
                                          for group in OPTION_GROUPS)
    return timing, task_options, core_options


def make_core(model: ContactModel, num_slots: int, **kwargs: Any) -> BatchedCore:
    """Validate the env kwargs (``split_options``; the env docstrings list them) and build a core of
    ``num_slots`` slots: the task from ``task`` (a ``Task`` class or factory, called with the model
    and the ``TaskOptions``) and the inner law from ``controller``.

    Raises:
        UnknownParameterError: For a kwarg that is not one of these.
        InvalidParameterError: For a kwarg of the wrong type or out of its domain.
        ControllerMismatchError: For a controller that cannot run in the batched core.
    """
    timing, task_options, options = split_options(kwargs)
    task = (options.task or ContactTask)(model, task_options)
    require("task", options.task, isinstance(task, Task), "must build a fsmm_gym.tasks.base.Task")
    law = None
    if options.controller is not None:
        law = law_of(options.controller,
                     model.rig_spec(task.space, timing.control_dt, timing.agent_dt, options.max_command_force))
    return BatchedCore(model, task, num_slots, timing, law, options)


def make_env_core(env_cls: type["FSMMContactEnv"], num_slots: int, kwargs: Mapping[str, Any]) -> BatchedCore:
    """``make_core`` for the env class of an id: its model, and its task unless ``task=`` is given."""
    if env_cls.default_task is not None and "task" not in kwargs:
        kwargs = {**kwargs, "task": env_cls.default_task}
    return make_core(env_cls.contact_model, num_slots, **kwargs)


def as_action(action: Any, shape: tuple[int, ...]) -> np.ndarray:
    """``action`` as a float64 array of ``shape``; the one action check of every face.

    Raises:
        InvalidActionError: ``action`` is not an array of real numbers, or has another shape
            (nothing is reshaped: (d,) or (1, d) for a batch of N != 1 is refused). NaN and inf
            are refused by the core, for the slots it steps.
    """
    try:
        raw = np.asarray(action)
        if raw.dtype.kind not in "biuf":
            raise TypeError(raw.dtype)
        a = raw.astype(np.float64)
    except (TypeError, ValueError, OverflowError):
        raise InvalidActionError(f"action {action!r} is not an array of real numbers") from None
    if a.shape != shape:
        raise InvalidActionError(f"action has shape {a.shape}, expected {shape}")
    return a


def require_seed(name: str, seed: Any) -> int | None:
    """``seed`` unless it is neither None nor an integer >= 0 (InvalidParameterError naming ``name``)."""
    require(name, seed, seed is None or (isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_))
                                         and seed >= 0), "must be None or an integer >= 0")
    return None if seed is None else int(seed)


def require_options(options: Any) -> Mapping[str, Any] | None:
    """``options`` unless it is neither None nor a mapping (InvalidParameterError)."""
    require("options", options, options is None or isinstance(options, Mapping),
            "must be a mapping of parameter names to values")
    return options


def reset_info(core: BatchedCore, b: int, params: Mapping[str, float]) -> dict[str, Any]:
    """The info of slot ``b``'s reset (every face returns it): the episode's ``params``, ``time_s`` 0 and
    the ``target_force`` at t = 0."""
    return {"params": dict(params), "time_s": 0.0, "target_force": core.target_force(b)}


def env_metadata(agent_dt: float) -> dict[str, Any]:
    """A single env's ``metadata``: the render modes that can work here and ``render_fps``, the agent rate."""
    return {"render_modes": list(available_render_modes()), "render_fps": int(round(1.0 / agent_dt))}


class SlotAttributes:
    """What a user reads of one slot of a core, as attributes of a single env (``core``, ``_slot`` set by the face).

    ``model`` and ``data`` are the slot's ``mujoco.MjModel`` and ``mujoco.MjData`` (as on Gymnasium's
    MuJoCo envs; live: a step advances ``data``, a reset writes the episode's drawn parameters into ``model``);
    the contact model that builds the core (``fsmm_gym.tasks.models``) is ``contact_model``.
    """

    core: BatchedCore
    _slot: int = 0

    @property
    def physics(self) -> ContactPhysics:
        """The slot's ``fsmm_gym.sim.physics.ContactPhysics`` (model, data, readouts)."""
        return self.core.physics[self._slot]

    @property
    def model(self) -> mujoco.MjModel:
        """The slot's ``mujoco.MjModel``."""
        return self.physics.model

    @property
    def data(self) -> mujoco.MjData:
        """The slot's ``mujoco.MjData``."""
        return self.physics.data

    @property
    def params(self) -> dict[str, float]:
        """Every parameter of the current episode, SI units."""
        return self.core.params[self._slot]

    rig_spec = property(lambda self: self.core.rig_spec, doc="What an inner controller may know of the rig.")
    space = property(lambda self: self.core.task.space, doc="The parameter space drawn at reset.")
    control_dt = property(lambda self: self.core.timing.control_dt, doc="Control period, s.")
    dt = property(lambda self: self.core.timing.agent_dt, doc="Agent step, s.")
    ticks_per_step = property(lambda self: self.core.timing.ticks_per_step)
    substeps = property(lambda self: self.core.timing.substeps)
    force_step_time_s = property(lambda self: self.core.task.force_step_time_s)
    residual_scale = property(lambda self: self.core.residual_scale, doc="Action scale with a controller, N.")
    max_command_force = property(lambda self: self.core.max_command_force, doc="Action scale without one, N.")


class SlotRendering:
    """Frames of every slot of a core in one render mode: a ``fsmm_gym.sim.rendering.SlotRenderer`` per slot,
    each opening its OpenGL context (or viewer) at its first frame.

    Args:
        core: The core whose slots are drawn.
        render_mode: One of ``modes``, or None (then ``frame`` warns and returns None).
        width: Frame width, px.
        height: Frame height, px.
        camera_name: A camera of the model's MJCF; None for the default.
        modes: The modes this face accepts.

    Raises:
        InvalidParameterError: For a render mode not in ``modes``, an unknown camera or a bad size.
    """

    def __init__(self, core: BatchedCore, render_mode: str | None, width: int = DEFAULT_SIZE,
                 height: int = DEFAULT_SIZE, camera_name: str | None = None,
                 modes: tuple[str, ...] = RENDER_MODES) -> None:
        require("render_mode", render_mode, render_mode is None or render_mode in modes,
                f"must be None or one of {modes}")
        self.core, self.render_mode, self.modes = core, render_mode, modes
        self._renderers = ([] if render_mode is None else
                           [SlotRenderer(render_mode, ph.model, width, height, camera_name) for ph in core.physics])

    def frame(self, b: int) -> np.ndarray | None:
        """Slot ``b``'s current frame (``SlotRenderer.render``); without a render mode, a warning and None."""
        if not self._has_mode():
            return None
        return self._renderers[b].render(self.core.physics[b], self.core.target_force(b))

    def frames(self) -> tuple[np.ndarray | None, ...] | None:
        """Every slot's current frame, in slot order; without a render mode, a warning and None."""
        if not self._has_mode():
            return None
        return tuple(self.frame(b) for b in range(self.core.num_slots))

    def _has_mode(self) -> bool:
        """Whether a render mode is set; warns, as Gymnasium's envs do, where none is."""
        if self.render_mode is None:
            gym.logger.warn(f"render() called without a render_mode; make the env with a render_mode in {self.modes}")
        return self.render_mode is not None

    def close(self) -> None:
        """Free every slot's renderer."""
        for renderer in self._renderers:
            renderer.close()


class FSMMContactEnv(SlotAttributes, gym.Env):
    """Base class; see ``FSMMContact1DEnv`` / ``FSMMContactRigEnv`` for the documented envs.

    ``model`` / ``data`` are the ``mujoco.MjModel`` / ``mujoco.MjData`` of the env's slot
    (``SlotAttributes``); the contact model class attribute is ``contact_model``.
    """

    # "human" is declared only where a display exists; render_fps is the agent rate (set per instance from dt)
    metadata = {"render_modes": list(available_render_modes()), "render_fps": 100}
    contact_model: ContactModel
    default_task: type[Task] | None = None  # the task of this env id (None: ContactTask, the force step)
    episode_steps: int = EPISODE_STEPS  # the registered time limit (the vector faces' default)

    def __init__(self, *, record_trace: bool = False, render_mode: str | None = None, width: int = DEFAULT_SIZE,
                 height: int = DEFAULT_SIZE, camera_name: str | None = None, **kwargs: Any) -> None:
        self.record_trace = flag("record_trace", record_trace)
        self.render_mode = render_mode
        self.controller = kwargs.get("controller")
        self.core = make_env_core(type(self), 1, kwargs)
        self.metadata = env_metadata(self.dt)
        self._rendering = SlotRendering(self.core, render_mode, width, height, camera_name)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.core.action_size,), dtype=np.float32)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(self.core.obs_size,), dtype=np.float32)

    # -- episode ------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=require_seed("seed", seed))
        p = self.core.reset_slot(0, self.np_random, require_options(options))
        return self.core.obs[0].copy(), reset_info(self.core, 0, p)

    def step(self, action):
        a = as_action(action, self.action_space.shape)
        r = self.core.step(a.reshape(1, -1), (self.np_random,))
        info = self.core.slot_infos(r)[0]
        if self.record_trace:
            info["trace"] = self._trace(int(r.valid_ticks[0]))
        return r.observation[0].copy(), float(r.out[0, O_REWARD]), bool(r.terminated[0]), False, info

    def render(self):
        """The current frame in ``render_mode`` (``fsmm_gym.sim.rendering``): RGB (height, width, 3) uint8,
        depth (height, width) float32 in metres, or None for ``"human"`` (the viewer window is
        updated; call ``render()`` after each step). The wall reddens and an arrow grows with the
        contact force. Without a render mode it warns and returns None, as Gymnasium's envs do.

        Raises:
            RenderingUnavailableError: No OpenGL context (headless Linux: ``MUJOCO_GL=egl``) or no display.
        """
        return self._rendering.frame(0)

    def close(self) -> None:
        """Free the renderer (OpenGL context or viewer window)."""
        self._rendering.close()
        super().close()

    def _trace(self, n: int) -> dict[str, list]:
        core = self.core
        return {"contact_force": core.trace_force[0, :n].tolist(),
                "base_acceleration": [tuple(row) for row in core.trace_accel[0, :n].tolist()],
                "target_force": core.targets[0, :n].tolist(),
                "actuator_saturated": core.trace_sat[0, :n].tolist(),
                "tangential_error": core.tangential_errors[0, :n].tolist(),
                "disturbance": core.disturbances[0, :n].tolist()}
