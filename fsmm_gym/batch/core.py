"""The batched core: B episodes of one model, task and inner law, advanced in lockstep.

Every face of the benchmark runs on this one implementation: the single env
(``gym.make("FSMMContact-v0")`` is a batch of one), the native vector env, the SB3 ``VecEnv``
adapter and the leaderboard runner. A slot holds one episode; ``reset_slot`` starts a new
episode in a slot from that episode's own random generator, and ``step`` advances every
active slot by one agent step through the compiled ``fsmm_gym.batch.kernel.advance_batch``. Each
episode draws its sensor noise from its own generator, so a result never depends on the batch
size or on which episodes share a batch.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Mapping

import numba
import numpy as np

from fsmm_gym.checks import flag, real_number, require
from fsmm_gym.errors import BatchMismatchError, InvalidActionError, InvalidParameterError, require_positive_number
from fsmm_gym.control.impedance import ACTION_MODES, IMPEDANCE_ACTION_SIZE, ImpedanceBounds, impedance_observation
from fsmm_gym.batch.kernel import (I_BASE_ACCELERATION, I_CLIPPED, I_CONTACT, I_DIVERGED, I_IN_CONTACT, I_MEASURED,
                             I_PENETRATION, I_SATURATION, I_TARGET, I_TERMS, I_TIME, N_OUT, O_DIVERGED, O_REWARD,
                             O_TICKS, SlotTables, StepConstants, StepInputs, StepOutputs, advance_batch, info_width,
                             sensor_effects)
from fsmm_gym.control.law import (FORCE_BASED, L_PRE_LAG, L_VARIABLE, N_LAW, N_LAW_STATE, N_TASK, S_BD, S_KD, ImpedanceLaw, law_parameters,
                          reset_task_model)
from fsmm_gym.tasks.models import ContactModel
from fsmm_gym.sim.native import MJ_STEP, N_POINTERS, MujocoTimersPaused
from fsmm_gym.control.observation import PRIVILEGED_SIZE, encode_row
from fsmm_gym.control.supervisor import N_SUPERVISOR_STATE, ResidualSupervisor, reset_supervisor
from fsmm_gym.sim.physics import N_STATE, N_WALL, W_HAS_EXTERNAL, W_PATCH_Y0, ContactPhysics
from fsmm_gym.sim.sensors import MAX_FORCE_DELAY_TICKS, SensorSuite, measure
from fsmm_gym.tasks.base import (CH_BASE_FORCE, CH_FORCE_DELAY, CH_FORCE_LOWPASS, CH_TIP_FORCE, CHANNELS,
                                 COL_BASE_FORCE, COL_FORCE_DELAY, COL_FORCE_LOWPASS, COL_SETPOINT, COL_TARGET,
                                 COL_TIP_FORCE,
                                 N_SCHEDULE_COLUMNS, StepTrace, Task, TickTimes, require_schedule)
from fsmm_gym.tasks.contact_terms import COST_TERMS, REWARD_TERMS
from fsmm_gym.tasks.force_step import ContactTask

STEP_TERMS = (*REWARD_TERMS, "cost", *COST_TERMS)  # in the order of fsmm_gym.tasks.force_step.step_reward
# the info of every step: readouts after it, then STEP_TERMS (BatchedCore.step_info, built once)
INFO_KEYS = ("time_s", "target_force", "contact_force", "measured_force", "penetration", "base_acceleration",
             "in_contact", "diverged", "action_clipped", "actuator_saturation_fraction", "commanded_force", *STEP_TERMS)
IMPEDANCE_INFO_KEYS = ("desired_damping", "desired_stiffness")  # the applied (b_d, k_d), variable impedance only
SUPERVISOR_INFO_KEY = "residual_supervisor_gate"  # with a residual supervisor only: 1 open, 0 switched off
RESIDUAL_ENTRIES = ("after_law", "before_lag_inverse")
MAX_TICKS_PER_STEP = 100_000  # control ticks in one agent step (bounds memory and time per call)
MAX_SUBSTEPS = 1_000  # physics steps per control tick
MAX_PHYSICS_STEPS_PER_STEP = 100_000  # physics steps per agent step (the defaults: 20)
# A slot takes about 0.6 MB (its MuJoCo model and data) and 2 ms to build: 16384 slots about 10 GB, 35 s.
MAX_SLOTS = 16_384
# Work of one ``step`` call, slots x physics steps per agent step: about 3 us each (100 s), with
# trace buffers of at most about 80 B per slot and tick (2.4 GB); the leaderboard's batches of
# 256 episodes stay below it at MAX_PHYSICS_STEPS_PER_STEP.
MAX_PHYSICS_STEPS_PER_CALL = 30_000_000
# control ticks of the task's schedules evaluated in one call: SCHEDULE_SLOT_TICKS over the batch's slots,
# between SCHEDULE_TICKS (32 agent steps at the default rates) and MAX_SCHEDULE_TICKS (a registered episode,
# 3000 ticks, in one call: a single env evaluates them once per episode, not every 32 steps)
SCHEDULE_TICKS = 320
MAX_SCHEDULE_TICKS = 3_200
SCHEDULE_SLOT_TICKS = 25_600
SMALL_BATCH_ENTRIES = 32  # action entries up to which a Python sum is faster than NumPy's


def schedule_ticks(num_slots: int) -> int:
    """Control ticks of each slot's schedule rows evaluated in one call of the task's schedules for a
    batch of ``num_slots`` (before rounding to whole agent steps): fewer slots, longer rows. The values
    do not depend on it (a schedule is a function of each tick's time), only the number of calls."""
    return max(SCHEDULE_TICKS, min(MAX_SCHEDULE_TICKS, SCHEDULE_SLOT_TICKS // num_slots))


# physics slots of released cores (BatchedCore.release), per (physics type, timestep), for the next core
_SPARE_PHYSICS: dict[tuple[type, float], list[ContactPhysics]] = {}


def _take_physics(physics_type: type[ContactPhysics], timestep_s: float,
                  rows: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> list[ContactPhysics]:
    """One physics slot per row triple: a released one moved into the rows where there is one, else a new one."""
    spare = _SPARE_PHYSICS.get((physics_type, timestep_s), [])
    slots = []
    for r in rows:
        if spare:
            ph = spare.pop()
            ph.attach(r)
        else:
            ph = physics_type(timestep_s, r)
        slots.append(ph)
    return slots


@dataclass(frozen=True)
class Timing:
    """Rates of the three nested loops, validated: agent step ⊇ control ticks ⊇ physics steps.

    Attributes:
        agent_frequency_hz: Agent steps per second (the action is held over a step).
        control_frequency_hz: Control ticks per second (the inner law and sensors, zero-order hold);
            an integer multiple of the agent rate.
        physics_timestep_s: MuJoCo's timestep, s (<= 0.0005 s, the timestep-convergence test's bound);
            it divides the control period.
    """

    agent_frequency_hz: float = 100.0
    control_frequency_hz: float = 1000.0
    physics_timestep_s: float = 0.0005

    def __post_init__(self) -> None:
        for name in ("agent_frequency_hz", "control_frequency_hz", "physics_timestep_s"):
            require_positive_number(name, getattr(self, name))
        ticks = self.control_frequency_hz / self.agent_frequency_hz
        if not (abs(ticks - round(ticks)) < 1e-9 and 1 <= ticks <= MAX_TICKS_PER_STEP):
            raise InvalidParameterError("agent_frequency_hz", self.agent_frequency_hz,
                                        f"control_frequency_hz={self.control_frequency_hz} must be an integer "
                                        f"multiple of it, at most {MAX_TICKS_PER_STEP} times")
        if self.physics_timestep_s > 0.0005:
            raise InvalidParameterError("physics_timestep_s", self.physics_timestep_s,
                                        "must be <= 0.0005 s (timestep convergence)")
        substeps = 1.0 / (self.control_frequency_hz * self.physics_timestep_s)
        if not (abs(substeps - round(substeps)) < 1e-6 and 1 <= substeps <= MAX_SUBSTEPS):
            raise InvalidParameterError("physics_timestep_s", self.physics_timestep_s,
                                        f"must divide the control period 1/{self.control_frequency_hz} s into "
                                        f"at most {MAX_SUBSTEPS} steps")
        if round(ticks) * round(substeps) > MAX_PHYSICS_STEPS_PER_STEP:
            raise InvalidParameterError("agent_frequency_hz", self.agent_frequency_hz,
                                        f"gives {round(ticks) * round(substeps)} physics steps per agent step with "
                                        f"physics_timestep_s={self.physics_timestep_s}; at most "
                                        f"{MAX_PHYSICS_STEPS_PER_STEP} (about 0.2 s of computing per step)")

    @property
    def ticks_per_step(self) -> int:
        return int(round(self.control_frequency_hz / self.agent_frequency_hz))

    @property
    def substeps(self) -> int:
        return int(round(1.0 / (self.control_frequency_hz * self.physics_timestep_s)))

    @property
    def control_dt(self) -> float:
        return 1.0 / self.control_frequency_hz

    @property
    def agent_dt(self) -> float:
        return self.ticks_per_step * self.control_dt


@dataclass
class StepResult:
    """What one ``BatchedCore.step`` produced, per slot (rows of inactive slots are zero or stale).
    Its arrays are the core's buffers, written again by the next step: copy what you keep.

    Attributes:
        observation: (B, obs size) float32 observations after the step.
        out: (B, ``kernel.N_OUT``) the kernel's step outputs (reward, terms, costs, counters).
        info: (B, ``kernel.info_width(d)``) the per-step info rows (``BatchedCore.step_info``).
    """

    observation: np.ndarray
    out: np.ndarray
    info: np.ndarray
    terminated: np.ndarray  # (B,) bool: the task ended the episode (Task.terminated; a divergence by default)
    task_info: dict[str, np.ndarray]  # the task's extra info keys (Task.info), (B,) each

    @property
    def reward(self) -> np.ndarray:
        return self.out[:, O_REWARD]

    @property
    def diverged(self) -> np.ndarray:
        return self.out[:, O_DIVERGED] != 0.0

    @property
    def valid_ticks(self) -> np.ndarray:
        """(B,) ticks recorded in the core's trace buffers (all but a diverged one)."""
        return (self.out[:, O_TICKS] - self.out[:, O_DIVERGED]).astype(np.int64)


def info_layout(task_dim: int, variable_impedance: bool,
                supervised: bool = False) -> tuple[tuple[str, int, int, type], ...]:
    """Where each info key sits in a kernel info row: ``(key, column, width, type)``, width 0 for a
    scalar of that Python type, else a vector of ``width`` floats; in the order of ``INFO_KEYS``
    (then ``IMPEDANCE_INFO_KEYS`` in the variable-impedance mode, or ``SUPERVISOR_INFO_KEY`` with a
    residual supervisor, in the same column)."""
    d = task_dim
    layout = (("time_s", I_TIME, 0, float), ("target_force", I_TARGET, 0, float), ("contact_force", I_CONTACT, 0, float),
              ("measured_force", I_MEASURED, 0, float), ("penetration", I_PENETRATION, 0, float),
              ("base_acceleration", I_BASE_ACCELERATION, d, float), ("in_contact", I_IN_CONTACT, 0, bool),
              ("diverged", I_DIVERGED, 0, bool), ("action_clipped", I_CLIPPED, 0, int),
              ("actuator_saturation_fraction", I_SATURATION, 0, float),
              ("commanded_force", I_BASE_ACCELERATION + d, d, float),
              *((name, I_TERMS + i, 0, float) for i, name in enumerate(STEP_TERMS)))
    if variable_impedance:
        layout += tuple((name, I_BASE_ACCELERATION + 2 * d + i, 0, float) for i, name in enumerate(IMPEDANCE_INFO_KEYS))
    elif supervised:
        layout += ((SUPERVISOR_INFO_KEY, I_BASE_ACCELERATION + 2 * d, 0, float),)
    return layout


@dataclass(frozen=True)
class CoreOptions:
    """The options of what the core runs, as every env face takes them as kwargs (the one place they
    are stated; the combinations are checked by ``BatchedCore``).

    Attributes:
        task: A ``fsmm_gym.tasks.base.Task`` class or factory (None: ``ContactTask``, the force step).
        controller: The inner controller: an object stating an ``ImpedanceLaw``, or a baseline's name
            (None: the action is the whole command).
        sensor_noise: Appendix A sensor noise and quantization (False: exact readings).
        privileged_observation: Append the privileged block to observations.
        residual_scale: Action scale with an inner law, N.
        max_command_force: Action scale without one, N.
        residual_lowpass_hz: Corner of a first-order low-pass between the action (held over
            the agent step) and the force it applies, Hz; None: applied as held.
        force_error_integral_observation: Append the integrated measured force error
            (``fsmm_gym.control.observation``) to observations.
        action_mode: ``"residual"`` (the action is a force, N, added to the law's command or,
            without a law, the whole command) or ``"variable_impedance"`` (the action moves the
            force-based law's ``(b_d, k_d)``, ``fsmm_gym.control.impedance``; the applied pair is observed).
        impedance_bounds: The box and rates of ``"variable_impedance"`` (None: the defaults).
        residual_entry: ``"after_law"`` (the residual is added to the law's command) or
            ``"before_lag_inverse"`` (added in front of a force-based law's ``Q⁻¹``).
        residual_energy_tank_j: Capacity of an energy tank on the residual, J
            (``fsmm_gym.control.passivity``; its level is observed); None: no tank.
        residual_supervisor: A mapping of ``fsmm_gym.control.supervisor.ResidualSupervisor`` fields
            (``threshold_n`` required): the residual is switched off for the rest of the episode once
            the measured normal force rings above the threshold; None: no supervisor.
    """

    task: Callable[..., Any] | None = None
    controller: Any = None
    sensor_noise: bool = True
    privileged_observation: bool = False
    residual_scale: float = 20.0
    max_command_force: float = 100.0
    residual_lowpass_hz: float | None = None
    force_error_integral_observation: bool = False
    action_mode: str = "residual"
    impedance_bounds: Mapping[str, Any] | None = None
    residual_entry: str = "after_law"
    residual_energy_tank_j: float | None = None
    residual_supervisor: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        put = object.__setattr__
        require("task", self.task, self.task is None or callable(self.task),
                "must be a Task class (fsmm_gym.tasks) or factory, or None")
        for name in ("sensor_noise", "privileged_observation", "force_error_integral_observation"):
            put(self, name, flag(name, getattr(self, name)))
        for name in ("residual_scale", "max_command_force"):
            put(self, name, real_number(name, getattr(self, name), positive=True))
        for name in ("residual_lowpass_hz", "residual_energy_tank_j"):
            if getattr(self, name) is not None:
                put(self, name, real_number(name, getattr(self, name), positive=True))
        require("action_mode", self.action_mode, isinstance(self.action_mode, str) and self.action_mode in ACTION_MODES,
                f"must be one of {ACTION_MODES}")
        require("impedance_bounds", self.impedance_bounds,
                self.impedance_bounds is None or self.action_mode == "variable_impedance",
                "applies to action_mode='variable_impedance' only")
        if self.action_mode == "variable_impedance":
            ImpedanceBounds.from_mapping(self.impedance_bounds)  # its own checks, named
        if self.residual_supervisor is not None:
            ResidualSupervisor.from_mapping(self.residual_supervisor)


class BatchedCore:
    """B slots of one model and task, with an optional inner law (see the module docstring).

    Args:
        model: The contact model.
        task: The task (parameters, target profile, reward).
        num_slots: Batch size B.
        timing: Agent, control and physics rates.
        law: The inner law (None: the action is the whole command; ``options.controller`` is
            resolved into it by ``fsmm_gym.envs.base.make_core``).
        options: The rest (``CoreOptions``).
    """

    def __init__(self, model: ContactModel, task: Task, num_slots: int, timing: Timing,
                 law: ImpedanceLaw | None = None, options: CoreOptions = CoreOptions()) -> None:
        o = options
        sensor_noise, privileged_observation = o.sensor_noise, o.privileged_observation
        residual_scale, max_command_force, residual_lowpass_hz = o.residual_scale, o.max_command_force, o.residual_lowpass_hz
        force_error_integral_observation, action_mode = o.force_error_integral_observation, o.action_mode
        residual_entry, residual_energy_tank_j = o.residual_entry, o.residual_energy_tank_j
        impedance_bounds = ImpedanceBounds.from_mapping(o.impedance_bounds) if action_mode == "variable_impedance" else None
        self.options = options
        self._check_num_slots(num_slots, timing)
        B, d = int(num_slots), model.task_dim
        self.model, self.task, self.timing, self.law, self.num_slots, self.task_dim = model, task, timing, law, B, d
        task.bind(timing.control_dt)
        self.scheduled = np.array([name in task.channels for name in CHANNELS], np.bool_)
        self._task_hooks = task.step_hooks()
        self.n_task_obs = len(task.observation_names)
        self.rig_spec = model.rig_spec(task.space, timing.control_dt, timing.agent_dt, max_command_force)
        self.sensors = SensorSuite(model.sensor_spec, model.encoder_resolutions, d, timing.control_dt,
                                   enabled=bool(sensor_noise))
        self.layout = model.layout()
        self.torque_constants = model.torque_constants()
        self.task_constants = task.constants(timing.control_dt)
        self.obs_constants = self.layout.constants()
        self.privileged_observation = bool(privileged_observation)
        self.residual_scale, self.max_command_force = float(residual_scale), float(max_command_force)
        self.residual_lowpass_hz = residual_lowpass_hz
        # exact discretization of 1/(s/w + 1) for an input held over a control tick
        self.residual_alpha = (0.0 if residual_lowpass_hz is None
                               else -math.expm1(-2.0 * math.pi * residual_lowpass_hz * timing.control_dt))
        self.integral_dt = timing.control_dt if force_error_integral_observation else 0.0
        if action_mode not in ACTION_MODES:
            raise InvalidParameterError("action_mode", action_mode, f"must be one of {ACTION_MODES}")
        variable = action_mode == "variable_impedance"
        if variable and law is None:
            raise InvalidParameterError("action_mode", action_mode, "needs a controller (a force-based law to vary)")
        if variable and residual_lowpass_hz is not None:
            raise InvalidParameterError("residual_lowpass_hz", residual_lowpass_hz,
                                        "applies to residual actions only (action_mode='residual')")
        self.action_mode = action_mode
        self.impedance_bounds = (impedance_bounds or ImpedanceBounds()) if variable else None
        self.action_size = IMPEDANCE_ACTION_SIZE if variable else d
        # the held value of an action: a force (N), or the normalized impedance target itself
        self.action_scale = 1.0 if variable else self.residual_scale if law is not None else self.max_command_force
        self._check_residual_options(law, variable, residual_entry, residual_energy_tank_j)
        self.residual_entry, self.residual_energy_tank_j = residual_entry, residual_energy_tank_j
        supervisor = self._checked_supervisor(o.residual_supervisor, law, variable)
        self.supervisor_constants = (supervisor.constants(timing.control_dt) if supervisor is not None
                                     else np.zeros(0))
        self.supervisor = np.zeros((B, N_SUPERVISOR_STATE))  # each slot's supervisor state
        tank = residual_energy_tank_j is not None
        self.tank_constants = np.array([residual_energy_tank_j or 0.0, timing.control_dt])
        n_privileged = PRIVILEGED_SIZE if self.privileged_observation else 0
        self.impedance_at = n_privileged if variable else -1  # where the tail holds the applied impedance
        self.tank_at = n_privileged if tank else -1  # ... or the tank level
        self.impedance_constants = (self.impedance_bounds.constants(law, timing.control_dt) if variable
                                    else np.zeros(0))
        n_tail = n_privileged + (2 if variable else 0) + (1 if tank else 0) + (1 if force_error_integral_observation else 0)
        self.obs_size = self.layout.size + n_tail + self.n_task_obs
        self.pointers = np.zeros((B, N_POINTERS), np.int64)
        self.walls, self.states = np.zeros((B, N_WALL)), np.zeros((B, N_STATE))
        self.physics = _take_physics(model.physics_type, timing.physics_timestep_s, [self._rows(b) for b in range(B)])
        self.meas, self.stds = np.zeros((B, self.sensors.row.size)), np.zeros((B, 2))
        self.law_params = law_parameters(law, self.rig_spec) if law is not None else np.zeros(N_LAW)
        self.law_params[L_VARIABLE] = float(variable)
        self.law_params[L_PRE_LAG] = float(residual_entry == "before_lag_inverse")
        self.law_state, self.task_model = np.zeros((B, N_LAW_STATE)), np.zeros((B, N_TASK))
        self.ticks = np.zeros(B, np.int64)
        # the episode parameters the task's schedules read, as (B, 1) column views
        self.episode_values = np.zeros((B, len(task.schedule_parameters)))
        self._bind_schedule_params()
        self.tail = np.zeros((B, n_tail))  # the observation's extra entries (privileged, integral)
        self.obs = np.zeros((B, self.obs_size), np.float32)
        self.measured_force = np.zeros(B)  # F/T along the wall normal at the last observation, N
        self.params: list[dict[str, float]] = [{} for _ in range(B)]
        T = timing.ticks_per_step
        self.trace_force, self.trace_accel = np.zeros((B, T)), np.zeros((B, T, d))
        self.trace_sat = np.zeros((B, T), np.bool_)
        self.trace_tangential, self.trace_tip = np.zeros((B, T)), np.zeros((B, T, 2))
        # the task's channels for the next schedule_ticks ticks of each slot (at least one step), evaluated
        # in one call of its schedules for many steps: row j of slot b is its tick schedule_start[b] + j + 1
        self.schedule_ticks = max(T, (schedule_ticks(B) // T) * T)
        self.schedule = np.zeros((B, self.schedule_ticks, N_SCHEDULE_COLUMNS))
        self.schedule_start = np.full(B, -2 * self.schedule_ticks, np.int64)  # stale: filled at the first step
        # the task's observation entries at the end of each agent step the schedule rows cover
        self._task_obs_rows = np.zeros((B, self.schedule_ticks // T, self.n_task_obs))
        self._offsets = np.zeros(B, np.int64)
        self._safe_steps = 0  # steps every slot's schedule rows still cover (0: check them)
        self._slot_index = np.arange(B)[:, None]
        self._step_ticks = np.arange(T)
        self.commands, self._push, self._noise = np.zeros((B, d)), np.zeros((B, self.action_size)), np.zeros((B, T, 2 * d))
        self.residual = np.zeros((B, d))  # the low-passed applied force, N
        self._tick_offsets = np.arange(1, T + 1)
        self._all, self._active = np.ones(B, np.bool_), np.ones(B, np.bool_)  # all slots; step's mask
        self._actions = np.zeros((B, self.action_size))
        self._bind_inputs()
        self._constants = StepConstants(
            kind=int(model.kind), n=d, substeps=timing.substeps, has_law=law is not None, law_params=self.law_params,
            sensor_consts=self.sensors.constants, torque_consts=self.torque_constants, task_consts=self.task_constants,
            scheduled=self.scheduled, obs_width=self.layout.size + n_tail, setpoint_at=self.sensors.row.setpoint_column,
            obs_consts=self.obs_constants, scale=float(self.action_scale), residual_alpha=float(self.residual_alpha),
            integral_dt=float(self.integral_dt), impedance_consts=self.impedance_constants,
            impedance_at=int(self.impedance_at), tank_consts=self.tank_constants, tank_at=int(self.tank_at),
            supervisor_consts=self.supervisor_constants, control_dt=float(timing.control_dt))
        self._tables = SlotTables(self.pointers, self.walls, self.states, self.meas, self.stds, self.law_state,
                                  self.task_model, self.ticks, self.residual, self.commands, self.tail, self.obs,
                                  self.measured_force, self.supervisor)
        self._outputs = StepOutputs(np.zeros((B, N_OUT)), np.empty((B, info_width(d))), self.trace_force,
                                    self.trace_accel, self.trace_sat, self.trace_tangential, self.trace_tip,
                                    np.zeros(B, np.bool_))
        self._info_layout = info_layout(d, variable, supervisor is not None)
        # slot_infos' plan: the float scalars picked at once, the other scalars converted, the vectors sliced
        scalars = [(key, col) for key, col, width, kind in self._info_layout if not width and kind is float]
        self._info_columns = (
            ([key for key, _ in scalars], operator.itemgetter(*[col for _, col in scalars])),
            [(key, col, kind) for key, col, width, kind in self._info_layout if not width and kind is not float],
            [(key, col, width) for key, col, width, kind in self._info_layout if width])
        self._advance: Callable[..., None] = self._first_advance

    def _first_advance(self, *args: Any) -> None:
        """``advance_batch`` through numba's dispatcher, then its compiled entry point for these argument
        types: the dispatcher's type resolution costs about 7 us a call, and the types never change
        (the core owns every array it passes, and ``step`` makes the actions and mask C-contiguous
        and writeable float64 and bool)."""
        advance_batch(*args)
        compiled = advance_batch.overloads.get(tuple(numba.typeof(a) for a in args))
        self._advance = advance_batch if compiled is None else compiled.entry_point

    def _bind_inputs(self) -> None:
        """The kernel's step inputs, over the core's own buffers: one for every slot, one for ``_active``."""
        buffers = (self._actions, self._push, self.schedule, self.schedule_start, self._offsets, self._noise)
        self._inputs_all, self._inputs_masked = StepInputs(*buffers, self._all), StepInputs(*buffers, self._active)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state.pop("_advance")  # a compiled function: found again after unpickling
        return state

    @staticmethod
    def _check_num_slots(num_slots: Any, timing: Timing) -> None:
        """Refuse a batch size that is not an integer in [1, MAX_SLOTS] or whose step would exceed
        MAX_PHYSICS_STEPS_PER_CALL (InvalidParameterError naming ``num_envs``)."""
        if isinstance(num_slots, bool) or not isinstance(num_slots, (int, np.integer)) or num_slots < 1:
            raise InvalidParameterError("num_envs", num_slots, "must be an integer >= 1")
        if num_slots > MAX_SLOTS:
            raise InvalidParameterError("num_envs", num_slots, f"must be <= {MAX_SLOTS} (each sub-env holds "
                                        "about 0.6 MB; run larger batches as several envs)")
        per_step = timing.ticks_per_step * timing.substeps
        if num_slots * per_step > MAX_PHYSICS_STEPS_PER_CALL:
            raise InvalidParameterError("num_envs", num_slots, f"times {per_step} physics steps per agent step "
                                        f"must be <= {MAX_PHYSICS_STEPS_PER_CALL} (the work of one step call): at "
                                        f"most {MAX_PHYSICS_STEPS_PER_CALL // per_step} sub-envs at these rates")

    @staticmethod
    def _check_residual_options(law: ImpedanceLaw | None, variable: bool, entry: str, tank_j: float | None) -> None:
        if entry not in RESIDUAL_ENTRIES:
            raise InvalidParameterError("residual_entry", entry, f"must be one of {RESIDUAL_ENTRIES}")
        if entry == "before_lag_inverse" and (variable or law is None or law.structure != FORCE_BASED
                                              or law.lag_inverse is None):
            raise InvalidParameterError("residual_entry", entry, "needs residual actions on a force-based law with "
                                        "a lag filter Q (a robust force-based controller)")
        if tank_j is not None:
            require_positive_number("residual_energy_tank_j", tank_j, "must be a finite number > 0 (J) or None")
            if variable or law is None or entry != "after_law":
                raise InvalidParameterError("residual_energy_tank_j", tank_j, "applies to a residual added after a "
                                            "controller's law (it needs the law's task-space velocity)")

    @staticmethod
    def _checked_supervisor(values: Mapping[str, Any] | None, law: ImpedanceLaw | None,
                            variable: bool) -> ResidualSupervisor | None:
        if values is None:
            return None
        supervisor = ResidualSupervisor.from_mapping(values)
        if variable or law is None:
            raise InvalidParameterError("residual_supervisor", dict(values), "applies to residual actions on a "
                                        "controller's law (the law alone is what it falls back to)")
        return supervisor

    def release(self) -> None:
        """Hand this core's physics slots to the next core built in this process (building a slot's
        MuJoCo model and data costs about 1 ms; a reset sets every number of a slot, as the single env's
        successive episodes do on one slot). The core cannot step or reset afterwards."""
        _SPARE_PHYSICS.setdefault((self.model.physics_type, self.timing.physics_timestep_s), []).extend(self.physics)
        self.physics = []

    def _rows(self, b: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.pointers[b], self.walls[b], self.states[b]

    def _bind_schedule_params(self) -> None:
        """``schedule_params``: the task's schedule parameters as (B, 1) views of ``episode_values``."""
        names = self.task.schedule_parameters
        self.schedule_params = {name: self.episode_values[:, i:i + 1] for i, name in enumerate(names)}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._advance = self._first_advance
        self._bind_inputs()
        self._bind_schedule_params()  # pickling copied the views apart from the table
        for b, ph in enumerate(self.physics):  # pickling copied the rows apart from the tables
            ph.attach(self._rows(b))

    # -- episodes -------------------------------------------------------------------------------
    def reset_slot(self, b: int, rng: np.random.Generator, options: Mapping[str, Any] | None = None) -> dict[str, float]:
        """Start a new episode in slot ``b`` with parameters drawn from ``rng``; return them."""
        p = self.task.episode_parameters(rng, options)
        ph = self.physics[b]
        ph.set_parameters(self.task.physics_parameters(p))
        ph.reset(self.task.initial_arm_positions(p))
        self.walls[b, W_HAS_EXTERNAL] = float(self.scheduled[CH_BASE_FORCE] or self.scheduled[CH_TIP_FORCE])
        self.params[b] = p
        self.stds[b] = self.sensors.noise_stds(p["sensor_noise_scale"])
        self.episode_values[b] = [p[name] for name in self.task.schedule_parameters]
        self.ticks[b] = 0
        self.schedule_start[b] = -2 * self.schedule_ticks  # the next step evaluates the new episode's schedules
        self._safe_steps = 0
        self.law_state[b] = 0.0
        if self.impedance_bounds is not None:  # every episode starts at the law's own impedance
            self.law_state[b, S_BD], self.law_state[b, S_KD] = self.law.b_d, self.law.k_d
        self.residual[b] = 0.0
        reset_task_model(self.rig_spec, self.task_model[b])
        self.tail[b] = 0.0
        if self.privileged_observation:
            self.tail[b, :PRIVILEGED_SIZE] = self.task.privileged(p)
        if self.impedance_bounds is not None:
            impedance_observation(self.impedance_constants, self.law_state[b], self.tail[b, self.impedance_at:])
        if self.tank_at >= 0:
            self.tail[b, self.tank_at] = 1.0  # the tank starts full
        self.meas[b] = 0.0
        noise = (rng.standard_normal((1, self.sensors.n_noise_channels))[0] if self.sensors.enabled
                 else np.zeros(self.sensors.n_noise_channels))
        s = self._slot_schedule(b, 0)
        d = self.task_dim
        force = np.array(ph.contact_force_vector())
        effects = np.zeros(d + 2)
        sensor_effects(d, s, self.scheduled, self.timing.control_dt, effects)
        measure(d, self.sensors.constants, self.stds[b], ph.data.qpos[d:], force, ph.data.qacc, s[COL_TARGET],
                noise, effects, self.meas[b])
        self.meas[b, self.sensors.row.setpoint_column] = s[COL_SETPOINT]
        encode_row(self.obs_constants, d, self.meas[b], self.tail[b], self.obs[b, :self._constants.obs_width])
        self._observe_task(np.array([b]))
        self.measured_force[b] = -self.meas[b, 2 * d]
        reset_supervisor(self.supervisor[b], self.meas[b, 2 * d])
        return p

    def _slot_schedule(self, b: int, tick: int) -> np.ndarray:
        """Slot ``b``'s schedule columns at the end of episode tick ``tick`` (a tick that starts one
        period before), as the kernel reads them."""
        dt = self.timing.control_dt
        times = TickTimes(np.array([[(tick - 1) * dt]]), np.array([[tick * dt]]))
        out = np.zeros((1, 1, N_SCHEDULE_COLUMNS))
        self._fill_schedule(times, {k: v[b:b + 1] for k, v in self.schedule_params.items()}, out)
        return out[0, 0]

    def _fill_schedule(self, times: TickTimes, p: Mapping[str, np.ndarray], out: np.ndarray) -> dict[str, np.ndarray]:
        """The task's channels for ``times`` into the schedule columns ``out`` (B, T, columns); return them."""
        values = self.task.schedules(times, p)
        B, T = times.end_s.shape
        for name in self.task.channels:
            if name not in values:
                raise InvalidParameterError(f"{type(self.task).__name__}.schedules()", sorted(values),
                                            f"must return every channel the task declares: {name!r} is missing")
            spec = CHANNELS[name]
            d = self.task_dim
            v = require_schedule(self.task, name, values[name], (B, T, d) if spec.vector else (B, T))
            if spec.vector:
                out[:, :, spec.column:spec.column + d] = v
            else:
                out[:, :, spec.column] = v
        if self.scheduled[CH_FORCE_DELAY]:
            ticks = np.rint(out[:, :, COL_FORCE_DELAY] / self.timing.control_dt)
            if ((ticks < 0) | (ticks >= MAX_FORCE_DELAY_TICKS)).any():
                raise InvalidParameterError(f"{type(self.task).__name__}.schedules()['force_sensor_delay_s']",
                                            float(out[:, :, COL_FORCE_DELAY].max()),
                                            f"must round to 0..{MAX_FORCE_DELAY_TICKS - 1} control ticks")
        if self.scheduled[CH_FORCE_LOWPASS] and (out[:, :, COL_FORCE_LOWPASS] < 0).any():
            raise InvalidParameterError(f"{type(self.task).__name__}.schedules()['force_sensor_lowpass_hz']",
                                        float(out[:, :, COL_FORCE_LOWPASS].min()), "must be >= 0 Hz (0: no filter)")
        return values

    def _task_observation(self, slots: np.ndarray, ticks: np.ndarray) -> np.ndarray:
        """The task's extra observation entries of ``slots`` at episode ticks ``ticks`` (slots, S):
        (slots, S, entries), from one call of ``Task.observation`` over every (slot, tick) row."""
        k, S = slots.size, ticks.shape[1]
        time_s = (ticks * self.timing.control_dt).reshape(k * S, 1)
        params = {name: np.repeat(v[slots], S, axis=0) for name, v in self.schedule_params.items()}
        entries = np.asarray(self.task.observation(time_s, params), dtype=np.float64)
        if entries.shape != (k * S, self.n_task_obs) or not np.isfinite(entries).all():
            raise InvalidParameterError(f"{type(self.task).__name__}.observation()", entries.shape,
                                        f"must be finite, of shape ({k * S}, {self.n_task_obs})")
        return entries.reshape(k, S, self.n_task_obs)

    def _observe_task(self, slots: np.ndarray) -> None:
        """Write the task's extra observation entries of ``slots`` at their current time."""
        if not self.n_task_obs or slots.size == 0:
            return
        self.obs[slots, self.obs_size - self.n_task_obs:] = self._task_observation(slots, self.ticks[slots, None])[:, 0]

    def _observe_task_after_step(self, slots: np.ndarray) -> None:
        """``_observe_task`` after a whole step of ``slots``, from the rows ``_evaluate_schedules`` made
        with their schedules (the entries at the end of each step they cover: the same numbers)."""
        if slots.size == 0:
            return
        step = (self.ticks[slots] - self.schedule_start[slots]) // self.timing.ticks_per_step - 1
        self.obs[slots, self.obs_size - self.n_task_obs:] = self._task_obs_rows[slots, step]

    def target_force(self, b: int) -> float:
        """Target force of slot ``b`` at its current time, N."""
        return float(self._slot_schedule(b, int(self.ticks[b]))[COL_TARGET])

    @property
    def targets(self) -> np.ndarray:
        """(B, T) target normal force of the last step's ticks, N."""
        return self.schedule[self._slot_index, self._offsets[:, None] + self._step_ticks, COL_TARGET]

    @property
    def tangential_errors(self) -> np.ndarray:
        """(B, T) the tip's move along the wall (world Y) since reset minus the set-point's commanded
        offset (``setpoint_tangential_offset``, 0 where not scheduled), at the last step's ticks, m."""
        offset = self.schedule[self._slot_index, self._offsets[:, None] + self._step_ticks, COL_SETPOINT]
        return self.trace_tip[:, :, 1] - self.walls[:, W_PATCH_Y0, None] - offset

    @property
    def disturbances(self) -> np.ndarray:
        """(B, T) the external force along the wall normal (X) on the base plus on the tip, N (the
        ``base_force`` and ``tip_force`` channels, 0 where not scheduled), at the last step's ticks."""
        rows = self.schedule[self._slot_index, self._offsets[:, None] + self._step_ticks]
        return rows[:, :, COL_BASE_FORCE] + rows[:, :, COL_TIP_FORCE]

    def _step_schedule(self) -> dict[str, np.ndarray]:
        """The task's channels of the last step's ticks, (B, T) or (B, T, d), as its hooks see them."""
        rows = self.schedule[self._slot_index, self._offsets[:, None] + self._step_ticks]
        d = self.task_dim
        return {name: rows[:, :, CHANNELS[name].column:CHANNELS[name].column + d] if CHANNELS[name].vector
                else rows[:, :, CHANNELS[name].column] for name in self.task.channels}

    def _refresh_schedules(self, active: np.ndarray) -> None:
        """Evaluate the schedules of every active slot whose rows do not cover this step's ticks
        (all of them together, for the next ``schedule_ticks`` ticks of each); ``_safe_steps`` counts
        the steps after which none can need it, so that most steps check nothing."""
        if self._safe_steps > 0:
            self._safe_steps -= 1
            return
        T, L = self.timing.ticks_per_step, self.schedule_ticks
        covered = self.schedule_start + L - self.ticks  # ticks left in each slot's rows
        stale = active & (covered < T)
        slots = np.flatnonzero(stale)
        if slots.size:
            self._evaluate_schedules(slots)
            covered[slots] = L
        # finished episodes (inactive until a reset, which sets _safe_steps to 0) do not count
        self._safe_steps = int(covered[active].min()) // T - 1 if active.any() else 0  # this step takes one

    def _evaluate_schedules(self, slots: np.ndarray) -> None:
        """The schedules of ``slots`` for their next ``schedule_ticks`` ticks."""
        L = self.schedule_ticks
        self.schedule_start[slots] = self.ticks[slots]
        tick_index = self.ticks[slots, None] + np.arange(1, L + 1)  # episode tick after each tick
        dt = self.timing.control_dt
        rows = np.zeros((slots.size, L, N_SCHEDULE_COLUMNS))
        self._fill_schedule(TickTimes((tick_index - 1) * dt, tick_index * dt),
                            {k: v[slots] for k, v in self.schedule_params.items()}, rows)
        self.schedule[slots] = rows
        if self.n_task_obs:  # the task's observation entries at the end of each step these rows cover
            T = self.timing.ticks_per_step
            self._task_obs_rows[slots] = self._task_observation(slots, tick_index[:, T - 1::T])

    # -- stepping -------------------------------------------------------------------------------
    def step(self, actions: np.ndarray, rngs, active: np.ndarray | None = None) -> StepResult:
        """Advance the active slots by one agent step.

        Args:
            actions: (B, action_size) normalized actions; rows of inactive slots are ignored.
            rngs: One random generator per slot (the episode's own), or None per inactive slot.
            active: (B,) bool; None: all slots.

        Raises:
            BatchMismatchError: For actions of another shape than (B, action_size).
            InvalidActionError: For a non-finite action of an active slot.
        """
        B = self.num_slots
        given = np.asarray(actions)
        if given.shape != (B, self.action_size):
            raise BatchMismatchError(f"actions have shape {given.shape}, expected ({B}, {self.action_size}) for {B} slots")
        if given.dtype.kind not in "biuf":
            raise InvalidActionError(f"actions of dtype {given.dtype} are not real numbers")
        a = self._actions
        np.copyto(a, given)  # the kernel's own float64 buffer (its argument types never change)
        if active is None:
            act, inputs = self._all, self._inputs_all
        else:
            mask = np.asarray(active)
            if mask.shape != (B,):
                raise BatchMismatchError(f"active has shape {mask.shape}, expected ({B},)")
            act, inputs = self._active, self._inputs_masked
            np.copyto(act, mask, casting="unsafe")  # as bool: nonzero is active
        flat = a.ravel()  # a sum is finite unless an entry is not (or it overflowed: then look again)
        total = sum(flat.tolist()) if flat.size <= SMALL_BATCH_ENTRIES else float(flat.sum())
        if not math.isfinite(total) and not np.isfinite(a if active is None else a[act]).all():
            raise InvalidActionError(f"action {a[act].tolist()} contains NaN or inf")
        if self.sensors.enabled:
            for b in (range(B) if active is None else np.flatnonzero(act)):
                rngs[b].standard_normal(out=self._noise[b])  # (T, 2 d), in the order of standard_normal((T, 2 d))
        self._refresh_schedules(act)
        outputs = self._outputs
        outputs.out.fill(0.0)
        with MujocoTimersPaused():  # no clock reads inside mj_step (fsmm_gym.sim.native)
            self._advance(MJ_STEP, self._constants, self._tables, inputs, outputs)
        r = StepResult(self.obs, outputs.out, outputs.info, outputs.diverged, {})
        if self._task_hooks:
            tick_index = self.ticks[:, None] - r.out[:, O_TICKS, None].astype(np.int64) + self._tick_offsets
            dt = self.timing.control_dt
            self._apply_task_hooks(r, TickTimes((tick_index - 1) * dt, tick_index * dt), self._step_schedule(), act)
        if self.n_task_obs:
            self._observe_task_after_step(np.flatnonzero(act & ~outputs.diverged))
        return r

    def _apply_task_hooks(self, r: StepResult, times: TickTimes, values: Mapping[str, np.ndarray],
                          active: np.ndarray) -> None:
        """Run the task's NumPy hooks over the step's trace: its reward and cost replace the compiled
        ones (in ``out`` and the info rows), its ``terminated`` and info keys are the result's."""
        cost_at = I_TERMS + STEP_TERMS.index("cost")
        trace = StepTrace(times, self.schedule_params, values, self.trace_force, self.trace_tangential, self.trace_tip,
                          self.trace_accel, self.trace_sat, self.measured_force, r.valid_ticks, self._outputs.diverged.copy(),
                          r.out[:, O_REWARD].copy(), r.info[:, cost_at].copy(), active)
        task, name, hooks = self.task, type(self.task).__name__, self._task_hooks
        B = self.num_slots
        # a hook the task leaves alone keeps the compiled value (its default returns just that)
        for what, column, target in (("reward", O_REWARD, r.out), ("cost", cost_at, r.info)):
            if what in hooks:
                value = np.asarray(getattr(task, what)(trace), dtype=np.float64)
                if value.shape != (B,):
                    raise InvalidParameterError(f"{name}.{what}()", value.shape, f"must have shape ({B},)")
                if not np.isfinite(value[active]).all():
                    raise InvalidParameterError(f"{name}.{what}()", "non-finite values", "must be finite")
                target[active, column] = value[active]
        if "terminated" in hooks:  # else a divergence ends the episode (r.terminated, from the kernel)
            terminated = np.asarray(task.terminated(trace))
            if terminated.shape != (B,):
                raise InvalidParameterError(f"{name}.terminated()", terminated.shape, f"must have shape ({B},)")
            r.terminated = (terminated.astype(np.bool_) | trace.diverged) & active
        if "info" in hooks:
            info = task.info(trace)
            if set(info) != set(task.info_keys):
                raise InvalidParameterError(f"{name}.info()", sorted(info), f"must give exactly {task.info_keys}")
            r.task_info = {key: np.asarray(info[key]) for key in task.info_keys}

    # -- readouts -----------------------------------------------------------------------------------
    def step_info(self, r: StepResult) -> dict[str, np.ndarray]:
        """The per-step info (``INFO_KEYS``, then ``IMPEDANCE_INFO_KEYS`` in the variable-impedance
        mode) of every slot, as arrays (B, ...), from the kernel's info rows."""
        info = {key: (r.info[:, col:col + width].copy() if width else r.info[:, col].astype(kind))
                for key, col, width, kind in self._info_layout}
        info.update({key: value.copy() for key, value in r.task_info.items()})
        return info

    def slot_infos(self, r: StepResult) -> list[dict[str, Any]]:
        """The per-step info of each slot (``step_info``) as plain Python values (vectors as tuples)."""
        floats, converted, vectors = self._info_columns
        infos = []
        for row in r.info.tolist():
            info = dict(zip(floats[0], floats[1](row)))
            for key, col, kind in converted:
                info[key] = kind(row[col])
            for key, col, width in vectors:
                info[key] = tuple(row[col:col + width])
            infos.append(info)
        for key, value in r.task_info.items():
            for b, v in enumerate(value.tolist()):
                infos[b][key] = v
        return infos


def compile_kernels() -> None:
    """Compile (or load from numba's cache) the core's kernels by stepping a tiny batch once."""
    from fsmm_gym.control.law import FORCE_BASED
    from fsmm_gym.tasks.models import RigModel

    model = RigModel()
    timing = Timing()
    core = BatchedCore(model, ContactTask(model), 1, timing, ImpedanceLaw(FORCE_BASED, 1.0, 1.0, 1.0))
    core.reset_slot(0, np.random.default_rng(0))
    core.step(np.zeros((1, model.task_dim)), [np.random.default_rng(0)])
