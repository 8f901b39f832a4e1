"""What a task is: the base class every task file subclasses (as a dm_control suite Task).

A task declares, as data, what an episode asks of the model; the batched core evaluates it on
arrays of ``B`` episodes and never needs an edit for a new task:

* its **parameters**: the shared wall and base randomization of the model's
  ``configs/randomization`` file, plus the task's own ``parameter_ranges`` (drawn after the
  shared ones from the episode's ``np_random``, so adding a task parameter never changes the
  shared draws; pinned by ``reset(options=...)``; reported in ``info["params"]``);
* its **schedules** (``schedules``): per-tick values of named ``CHANNELS`` that do not depend
  on the state, for the ticks of one agent step (``TickTimes``: each tick's start and end, s),
  from the episode parameters the task lists in ``schedule_parameters``. A channel the task does
  not list in ``channels`` keeps its default (the episode's drawn wall, no external force...);
* its **reward, cost and termination** (``reward``, ``cost``, ``terminated``) and **extra info
  keys** (``info``) in NumPy over the agent step's trace (``StepTrace``); by default the
  compiled contact reward and cost terms (``fsmm_gym.tasks.force_step``) and the end at a
  divergence. A task that keeps the defaults costs nothing per step;
* its **extra observation entries** (``observation_names``, ``observation``): functions of the
  episode's time and parameters (a preview of the target, the set-point's motion), appended
  after the model's observation; every controller sees them.

A channel's value at a tick holds over that tick: a force or the wall from the tick's start, a
target (what the sensors record next to the force at the tick's end) is naturally evaluated at
its end.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from fsmm_gym.checks import flag, real_number, require
from fsmm_gym.control.observation import privileged_features
from fsmm_gym.errors import InvalidParameterError
from fsmm_gym.sim.physics import PhysicsParameters
from fsmm_gym.tasks.contact_terms import COST_ACCEL_LIMIT_M_S2, COST_FORCE_LIMIT_N, RewardWeights
from fsmm_gym.tasks.models import ContactModel
from fsmm_gym.tasks.parameters import DERIVED_FROM, ParameterInfo, resolve_derived, validate_options
from fsmm_gym.tasks.randomization import ParameterRange, ParameterSpace


# Each reward term lies in [-1, 0] times its weight (fsmm_gym.tasks.contact_terms), so |reward| <= the
# weights' sum: at this bound 4e6 per step, 1.2e9 per 300-step episode, far inside float32 (3.4e38),
# which SB3 stores rewards in (1e39 would be -inf there).
MAX_REWARD_WEIGHT = 1e6
# the farthest start from the wall (free space): the arm reaches it on the contact configuration's side
MAX_INITIAL_GAP_M = 0.05


@dataclass(frozen=True)
class TaskOptions:
    """The task options every env face takes as kwargs (validated here, the one place they are stated).

    Attributes:
        randomize: Draw parameters at reset (else the nominal values).
        randomization: Overrides of the randomization entries (shared and the task's own):
            ``{parameter: {low: ..., high: ...}}``.
        force_step_time_s: When the task's target profile changes (the force step), s.
        force_weight: Weight of the force-tracking reward term.
        vibration_weight: Weight of the base-vibration reward term.
        effort_weight: Weight of the residual-effort reward term.
        contact_loss_weight: Weight of the contact-loss reward term.
        contact_grace_s: Time after reset before losing contact costs, s.
        initial_gap_m: Gap between the tip and the nominal wall at reset, m (up to 5 cm).
        cost_force_limit_n: Contact force above which a tick violates the force constraint, N.
        cost_accel_limit_m_s2: Base acceleration (norm) above which a tick violates the vibration
            constraint, m/s².
    """

    randomize: bool = True
    randomization: Mapping[str, Mapping[str, Any]] | None = None
    force_step_time_s: float = 1.0
    force_weight: float = 1.0
    vibration_weight: float = 1.0
    effort_weight: float = 0.01
    contact_loss_weight: float = 1.0
    contact_grace_s: float = 0.5
    initial_gap_m: float = 1e-3
    cost_force_limit_n: float = COST_FORCE_LIMIT_N
    cost_accel_limit_m_s2: float = COST_ACCEL_LIMIT_M_S2

    def __post_init__(self) -> None:
        put = object.__setattr__
        put(self, "randomize", flag("randomize", self.randomize))
        require("randomization", self.randomization, self.randomization is None or isinstance(self.randomization, Mapping),
                "must be a mapping {parameter: {low: ..., high: ...}} or None")
        for name in ("force_weight", "vibration_weight", "effort_weight", "contact_loss_weight"):
            w = real_number(name, getattr(self, name))
            require(name, getattr(self, name), w <= MAX_REWARD_WEIGHT,
                    f"must be <= {MAX_REWARD_WEIGHT:g}: a step's reward is up to the sum of the weights in size, "
                    "and SB3 keeps it in float32")
            put(self, name, w)
        for name in ("force_step_time_s", "contact_grace_s"):
            put(self, name, real_number(name, getattr(self, name)))
        gap = real_number("initial_gap_m", self.initial_gap_m)
        require("initial_gap_m", self.initial_gap_m, gap <= MAX_INITIAL_GAP_M, f"must lie in [0, {MAX_INITIAL_GAP_M}] m")
        put(self, "initial_gap_m", gap)
        for name in ("cost_force_limit_n", "cost_accel_limit_m_s2"):
            put(self, name, real_number(name, getattr(self, name), positive=True))

    @property
    def weights(self) -> RewardWeights:
        """The compiled contact reward's weights."""
        return RewardWeights(self.force_weight, self.vibration_weight, self.effort_weight, self.contact_loss_weight)


class ChannelSpec(NamedTuple):
    """One schedule channel: where the kernel reads it and what it means."""

    name: str
    column: int  # first column in the (B, T, N_SCHEDULE_COLUMNS) schedule
    vector: bool  # one value per task axis (base axes X, Y), else a scalar
    unit: str
    meaning: str


_CHANNEL_TABLE = (
    ("normal_force_target", False, "N", "target normal force on the wall (always scheduled)"),
    ("tangential_force_target", False, "N", "target tangential force (recorded for the task's reward)"),
    ("base_force", True, "N", "external force on the base, base axes (a shaker)"),
    ("tip_force", True, "N", "external force on the tip, base axes (acts on the arm; the F/T sensor does not see it)"),
    ("command_force", True, "N", "force added to the inner controller's command, base axes"),
    ("wall_stiffness", False, "N/m", "the wall's stiffness (default: the episode's)"),
    ("wall_damping", False, "N·s/m", "the wall's damping (default: the episode's)"),
    ("wall_position_offset", False, "m", "the wall surface's shift along +X from its nominal place (default: the episode's)"),
    ("setpoint_tangential_offset", False, "m", "shift of the inner law's set-point along the wall (Y), rig only"),
    ("force_sensor_bias", True, "N", "bias added to the F/T reading, base axes (a drift)"),
    ("force_sensor_delay_s", False, "s", "delay of the F/T reading, rounded to control ticks (< 64 ticks)"),
    ("force_sensor_lowpass_hz", False, "Hz", "corner of a first-order low-pass of the F/T signal (0: none)"),
)


def _channels() -> dict[str, ChannelSpec]:
    out, column = {}, 0
    for name, vector, unit, meaning in _CHANNEL_TABLE:
        out[name] = ChannelSpec(name, column, vector, unit, meaning)
        column += 2 if vector else 1
    return out


CHANNELS: dict[str, ChannelSpec] = _channels()
CHANNEL_NAMES = tuple(CHANNELS)
N_SCHEDULE_COLUMNS = sum(2 if c.vector else 1 for c in CHANNELS.values())
# the kernel's column of each channel (fsmm_gym.batch.kernel reads these)
(COL_TARGET, COL_TANGENTIAL_TARGET, COL_BASE_FORCE, COL_TIP_FORCE, COL_COMMAND, COL_WALL_STIFFNESS,
 COL_WALL_DAMPING, COL_WALL_POSITION, COL_SETPOINT, COL_FORCE_BIAS, COL_FORCE_DELAY, COL_FORCE_LOWPASS) = (
    c.column for c in CHANNELS.values())
# the index of each channel in the kernel's mask of scheduled channels
(CH_TARGET, CH_TANGENTIAL_TARGET, CH_BASE_FORCE, CH_TIP_FORCE, CH_COMMAND, CH_WALL_STIFFNESS, CH_WALL_DAMPING,
 CH_WALL_POSITION, CH_SETPOINT, CH_FORCE_BIAS, CH_FORCE_DELAY, CH_FORCE_LOWPASS) = range(len(CHANNELS))


class TickTimes(NamedTuple):
    """The ticks of one agent step, per episode: (B, T) start and end times since reset, s."""

    start_s: np.ndarray
    end_s: np.ndarray


class StepTrace(NamedTuple):
    """What one agent step did, per episode (B rows; T ticks; only ``valid_ticks`` of a diverged
    episode hold numbers), for a task's NumPy reward, cost, termination and info."""

    times: TickTimes
    params: Mapping[str, np.ndarray]  # the task's schedule_parameters as (B, 1) columns
    schedule: Mapping[str, np.ndarray]  # the channels the task scheduled, as it returned them
    contact_force: np.ndarray  # (B, T) normal force of the wall, N
    tangential_force: np.ndarray  # (B, T) friction force on the tip along +Y, N
    tip_position: np.ndarray  # (B, T, 2) tip position in the world's X, Y, m
    base_acceleration: np.ndarray  # (B, T, d) m/s²
    actuator_saturated: np.ndarray  # (B, T) bool
    measured_force: np.ndarray  # (B,) F/T along the wall normal at the step's end, N
    valid_ticks: np.ndarray  # (B,) ticks recorded
    diverged: np.ndarray  # (B,) bool
    reward: np.ndarray  # (B,) the compiled contact reward of the step
    cost: np.ndarray  # (B,) the compiled contact cost of the step
    active: np.ndarray  # (B,) bool: stepped


class Task:
    """Base class of the tasks (module docstring). Subclasses set the class attributes below and
    override ``schedules`` (and any hook). A subclass may add constructor kwargs of its own
    (keyword-only, with defaults; pass them with ``functools.partial``).

    Args:
        model: The contact model (its parameter file and the masses of derived parameters).
        options: The shared task options (``TaskOptions``: the env kwargs of that name).

    Class attributes:
        channels: The schedule channels the task sets (``CHANNELS``); ``normal_force_target`` always.
        schedule_parameters: Episode parameters the schedules and hooks read (``p`` columns).
        parameter_ranges: The task's own per-episode parameters:
            ``{name: (ParameterInfo, nominal, distribution, low, high)}``.
        observation_names: Names of the extra observation entries (``observation``).
        info_keys: Names of the extra info entries (``info``).
    """

    channels: tuple[str, ...] = ("normal_force_target",)
    schedule_parameters: tuple[str, ...] = ()
    parameter_ranges: Mapping[str, tuple[ParameterInfo, float, str, float, float]] = {}
    observation_names: tuple[str, ...] = ()
    info_keys: tuple[str, ...] = ()

    def __init__(self, model: ContactModel, options: TaskOptions = TaskOptions()) -> None:
        self.check_declaration()
        require("options", options, isinstance(options, TaskOptions), "must be a fsmm_gym.tasks.base.TaskOptions")
        self.model, self.options = model, options
        extra = {name: ParameterRange(name, nominal, distribution, low, high, info=info)
                 for name, (info, nominal, distribution, low, high) in self.parameter_ranges.items()}
        overrides = dict(options.randomization or {})
        shared = ParameterSpace.shipped(model.randomization_file,
                                        {k: v for k, v in overrides.items() if k not in extra})
        self.space = shared.with_ranges(extra, {k: v for k, v in overrides.items() if k in extra})
        self.randomize, self.force_step_time_s, self.weights = options.randomize, options.force_step_time_s, options.weights
        self.contact_grace_s, self.initial_gap_m = options.contact_grace_s, options.initial_gap_m
        self.cost_force_limit_n, self.cost_accel_limit_m_s2 = options.cost_force_limit_n, options.cost_accel_limit_m_s2
        self.allowed_options = set(self.space.ranges) | set(DERIVED_FROM)
        self.control_dt_s = 0.0

    # -- reset ----------------------------------------------------------------------------------
    def episode_parameters(self, rng: np.random.Generator, options: Mapping[str, Any] | None) -> dict[str, float]:
        """Every parameter of one episode: drawn from ``rng`` (or nominal), pinned by ``options``."""
        pinned = validate_options(dict(options or {}), self.allowed_options, self.space.infos)
        values = self.space.draw(rng, self.randomize, pinned)
        carried = self.model.carried_mass(values["base_mass"])
        return resolve_derived(values, pinned, self.model.wall_reference_mass(self.space), carried)

    def physics_parameters(self, p: Mapping[str, float]) -> PhysicsParameters:
        """The physics of an episode (a task with patches or friction overrides this)."""
        return PhysicsParameters(
            wall_stiffness=p["wall_stiffness"], wall_damping=p["wall_damping"],
            wall_position_offset=p["wall_position_offset"], base_mass=p["base_mass"],
            base_stiffness=p["base_stiffness"], base_damping=p["base_damping"], ee_mass=p.get("ee_mass"),
            friction_coefficient=p.get("friction_coefficient", 0.0))

    def initial_arm_positions(self, p: Mapping[str, float]) -> tuple[float, ...]:
        """Joint positions at reset: the tip ``initial_gap_m`` before the nominal wall."""
        return self.model.initial_arm_positions(self.initial_gap_m)

    def privileged(self, p: Mapping[str, float]) -> list[float]:
        """The privileged observation block of an episode (``fsmm_gym.control.observation``)."""
        return privileged_features(p, self.space.ranges["base_mass"].nominal)

    def constants(self, control_dt_s: float) -> np.ndarray:
        """The numbers the compiled contact terms need (``fsmm_gym.tasks.contact_terms``)."""
        w = self.weights
        return np.array([w.force, w.vibration, w.effort, w.contact_loss, self.contact_grace_s / control_dt_s,
                         self.cost_force_limit_n, self.cost_accel_limit_m_s2])

    @classmethod
    def check_declaration(cls) -> None:
        """Refuse a task class whose declarations the core cannot run (InvalidParameterError naming ``task``)."""
        if cls.schedules is Task.schedules:
            raise InvalidParameterError("task", cls.__name__, "must define schedules() (every task sets normal_force_target)")
        unknown = [c for c in cls.channels if c not in CHANNELS]
        if unknown or "normal_force_target" not in cls.channels or len(set(cls.channels)) != len(cls.channels):
            raise InvalidParameterError("task", cls.__name__, f"channels {cls.channels} must be distinct names of "
                                        f"{CHANNEL_NAMES}, including 'normal_force_target'")
        for names, what in ((cls.observation_names, "observation_names"), (cls.info_keys, "info_keys")):
            if len(set(names)) != len(names) or not all(isinstance(n, str) and n for n in names):
                raise InvalidParameterError("task", cls.__name__, f"{what} must be distinct non-empty strings")

    def bind(self, control_dt_s: float) -> None:
        """Called once by the core: the control period the schedules run at, s."""
        self.control_dt_s = float(control_dt_s)

    # -- the hooks ------------------------------------------------------------------------------
    def schedules(self, times: TickTimes, p: Mapping[str, np.ndarray]) -> Mapping[str, np.ndarray]:
        """Each of ``channels``: (B, T) for a scalar channel, (B, T, d) for a vector one (every subclass
        defines it; ``check_declaration`` refuses one that does not)."""
        raise InvalidParameterError("task", type(self).__name__, "must define schedules()")

    def observation(self, time_s: np.ndarray, p: Mapping[str, np.ndarray]) -> np.ndarray:
        """(B, len(observation_names)) extra observation entries at ``time_s`` (B, 1), s. The core asks
        for many rows at once (each slot at the end of each agent step its schedule rows cover, the
        slot's ``p`` row repeated), so a row's entries must depend on that row alone."""
        return np.zeros((time_s.shape[0], 0))

    def reward(self, step: StepTrace) -> np.ndarray:
        """(B,) reward of the step (default: the compiled contact reward)."""
        return step.reward

    def cost(self, step: StepTrace) -> np.ndarray:
        """(B,) cost of the step, a fraction of the step in violation (default: the compiled contact cost)."""
        return step.cost

    def terminated(self, step: StepTrace) -> np.ndarray:
        """(B,) bool: the episode ends here (default: at a divergence; the time limit truncates)."""
        return step.diverged.copy()

    def info(self, step: StepTrace) -> Mapping[str, np.ndarray]:
        """``info_keys`` as (B,) arrays."""
        return {}

    def step_hooks(self) -> frozenset[str]:
        """The hooks over the step's trace this task overrides, of ``reward``, ``cost``, ``terminated``
        and ``info`` (the core calls only those, and builds no ``StepTrace`` for none)."""
        cls = type(self)
        return frozenset(h for h in ("reward", "cost", "terminated", "info") if getattr(cls, h) is not getattr(Task, h))


def require_schedule(task: Task, name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    """A task's schedule value as a finite float64 array of ``shape`` (InvalidParameterError naming
    the channel otherwise): the one check of what ``schedules`` returns."""
    a = np.asarray(value, dtype=np.float64)
    if a.shape != shape:
        try:
            a = np.broadcast_to(a, shape)
        except ValueError:
            raise InvalidParameterError(f"{type(task).__name__}.schedules()[{name!r}]", a.shape,
                                        f"must have shape {shape} (or broadcast to it)") from None
    if not np.isfinite(a).all():
        raise InvalidParameterError(f"{type(task).__name__}.schedules()[{name!r}]", "non-finite values",
                                    "must be finite")
    return a
