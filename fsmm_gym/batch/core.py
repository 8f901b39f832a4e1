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
from collections.abc import Callable
from typing import Any, Mapping

import numba
import numpy as np

from fsmm_gym.batch.kernel import (I_TERMS, N_OUT, O_REWARD, O_TICKS, SlotTables, StepConstants, StepInputs,
                                   StepOutputs, advance_batch, advance_batch_threaded, info_width, sensor_effects,
                                   slot_scratch)
from fsmm_gym.batch.options import CoreOptions, check_residual_options, checked_supervisor
from fsmm_gym.batch.readouts import STEP_TERMS, InfoReader, StepResult
from fsmm_gym.batch.schedules import ScheduleRows
from fsmm_gym.batch.timing import Timing
from fsmm_gym.control.impedance import ACTION_MODES, IMPEDANCE_ACTION_SIZE, ImpedanceBounds, impedance_observation
from fsmm_gym.control.law import (L_PRE_LAG, L_VARIABLE, N_LAW, N_LAW_STATE, N_TASK, S_BD, S_KD, ImpedanceLaw,
                                  law_parameters, reset_task_model)
from fsmm_gym.control.observation import PRIVILEGED_SIZE, encode_row
from fsmm_gym.control.supervisor import N_SUPERVISOR_STATE, reset_supervisor
from fsmm_gym.errors import BatchMismatchError, InvalidActionError, InvalidParameterError
from fsmm_gym.sim.native import MJ_STEP, N_POINTERS, MujocoTimersPaused
from fsmm_gym.sim.physics import ContactPhysics
from fsmm_gym.sim.sensors import SensorSuite, measure
from fsmm_gym.sim.wall import N_STATE, N_WALL, W_HAS_EXTERNAL, W_PATCH_Y0
from fsmm_gym.tasks.base import (CH_BASE_FORCE, CH_TIP_FORCE, COL_BASE_FORCE, COL_SETPOINT, COL_TARGET, COL_TIP_FORCE,
                                 StepTrace, Task, TickTimes)
from fsmm_gym.tasks.force_step import ContactTask
from fsmm_gym.tasks.models import ContactModel

__all__ = ["BatchedCore", "CoreOptions", "MAX_PHYSICS_STEPS_PER_CALL", "MAX_SLOTS", "StepResult", "Timing",
           "available_threads", "checked_num_threads", "compile_kernels"]

# A slot takes about 0.6 MB (its MuJoCo model and data) and 2 ms to build: 16384 slots about 10 GB, 35 s.
MAX_SLOTS = 16_384
# Work of one ``step`` call, slots x physics steps per agent step: about 3 us each (100 s), with
# trace buffers of at most about 80 B per slot and tick (2.4 GB); the leaderboard's batches of
# 256 episodes stay below it at MAX_PHYSICS_STEPS_PER_STEP.
MAX_PHYSICS_STEPS_PER_CALL = 30_000_000
SMALL_BATCH_ENTRIES = 32  # action entries up to which a Python sum is faster than NumPy's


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
        num_threads: Threads that share a step's slots (``advance_batch_threaded``; 1: the caller's
            thread alone). The numbers do not depend on it, only the speed: a slot's step runs
            whole on one thread. At most ``available_threads()``.
    """

    def __init__(self, model: ContactModel, task: Task, num_slots: int, timing: Timing,
                 law: ImpedanceLaw | None = None, options: CoreOptions = CoreOptions(), num_threads: int = 1) -> None:
        num_threads = checked_num_threads(num_threads)  # refused before any slot is built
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
        check_residual_options(law, variable, residual_entry, residual_energy_tank_j)
        self.residual_entry, self.residual_energy_tank_j = residual_entry, residual_energy_tank_j
        supervisor = checked_supervisor(o.residual_supervisor, law, variable)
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
        self.tail = np.zeros((B, n_tail))  # the observation's extra entries (privileged, integral)
        self.obs = np.zeros((B, self.obs_size), np.float32)
        self.measured_force = np.zeros(B)  # F/T along the wall normal at the last observation, N
        self.params: list[dict[str, float]] = [{} for _ in range(B)]
        T = timing.ticks_per_step
        self.trace_force, self.trace_accel = np.zeros((B, T)), np.zeros((B, T, d))
        self.trace_sat = np.zeros((B, T), np.bool_)
        self.trace_tangential, self.trace_tip = np.zeros((B, T)), np.zeros((B, T, 2))
        self.rows = ScheduleRows(task, timing, d, self.ticks, self.obs)  # the task's channels, ahead
        self.scheduled = self.rows.scheduled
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
        self._scratch = slot_scratch(B, d)  # the kernel's working vectors
        self.info_reader = InfoReader(d, variable, supervisor is not None)  # step_info, slot_infos
        self._advance: Callable[..., None] = self._first_advance
        self.num_threads = num_threads

    @property
    def num_threads(self) -> int:
        """Threads that share a step's slots (the constructor's argument; settable between steps)."""
        return self._num_threads

    @num_threads.setter
    def num_threads(self, value: int) -> None:
        self._num_threads = checked_num_threads(value)
        self._advance = self._first_advance  # the kernel of this count is found at the next step

    def _first_advance(self, *args: Any) -> None:
        """The kernel (``advance_batch``, or ``advance_batch_threaded`` for ``num_threads`` > 1) through
        numba's dispatcher, then its compiled entry point for these argument types: the dispatcher's
        type resolution costs about 7 us a call, and the types never change (the core owns every array
        it passes, and ``step`` makes the actions and mask C-contiguous and writeable float64 and bool)."""
        kernel = advance_batch_threaded if self._num_threads > 1 else advance_batch
        kernel(*args)
        compiled = kernel.overloads.get(tuple(numba.typeof(a) for a in args))
        self._advance = kernel if compiled is None else compiled.entry_point

    def _bind_inputs(self) -> None:
        """The kernel's step inputs, over the core's own buffers: one for every slot, one for ``_active``."""
        rows = self.rows
        buffers = (self._actions, self._push, rows.schedule, rows.schedule_start, rows.offsets, self._noise)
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

    def release(self) -> None:
        """Hand this core's physics slots to the next core built in this process (building a slot's
        MuJoCo model and data costs about 1 ms; a reset sets every number of a slot, as the single env's
        successive episodes do on one slot). The core cannot step or reset afterwards."""
        _SPARE_PHYSICS.setdefault((self.model.physics_type, self.timing.physics_timestep_s), []).extend(self.physics)
        self.physics = []

    def _rows(self, b: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.pointers[b], self.walls[b], self.states[b]

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._advance = self._first_advance
        self._bind_inputs()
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
        self.rows.start_episode(b, p)
        self.ticks[b] = 0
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
        s = self.rows.slot_row(b, 0)
        d = self.task_dim
        force = np.array(ph.contact_force_vector())
        effects = np.zeros(d + 2)
        sensor_effects(d, s, self.scheduled, self.timing.control_dt, effects)
        measure(d, self.sensors.constants, self.stds[b], ph.data.qpos[d:], force, ph.data.qacc, s[COL_TARGET],
                noise, effects, self.meas[b])
        self.meas[b, self.sensors.row.setpoint_column] = s[COL_SETPOINT]
        encode_row(self.obs_constants, d, self.meas[b], self.tail[b], self.obs[b, :self._constants.obs_width])
        self.rows.observe_task(np.array([b]))
        self.measured_force[b] = -self.meas[b, 2 * d]
        reset_supervisor(self.supervisor[b], self.meas[b, 2 * d])
        return p

    def target_force(self, b: int) -> float:
        """Target force of slot ``b`` at its current time, N."""
        return float(self.rows.slot_row(b, int(self.ticks[b]))[COL_TARGET])

    @property
    def targets(self) -> np.ndarray:
        """(B, T) target normal force of the last step's ticks, N."""
        return self.rows.step_rows(COL_TARGET)

    @property
    def tangential_errors(self) -> np.ndarray:
        """(B, T) the tip's move along the wall (world Y) since reset minus the set-point's commanded
        offset (``setpoint_tangential_offset``, 0 where not scheduled), at the last step's ticks, m."""
        offset = self.rows.step_rows(COL_SETPOINT)
        return self.trace_tip[:, :, 1] - self.walls[:, W_PATCH_Y0, None] - offset

    @property
    def disturbances(self) -> np.ndarray:
        """(B, T) the external force along the wall normal (X) on the base plus on the tip, N (the
        ``base_force`` and ``tip_force`` channels, 0 where not scheduled), at the last step's ticks."""
        rows = self.rows.step_rows()
        return rows[:, :, COL_BASE_FORCE] + rows[:, :, COL_TIP_FORCE]

    def step_info(self, r: StepResult) -> dict[str, np.ndarray]:
        """The per-step info of every slot as arrays (B, ...) (``InfoReader.step_info``)."""
        return self.info_reader.step_info(r)

    def slot_infos(self, r: StepResult) -> list[dict[str, Any]]:
        """The per-step info of each slot as plain Python values (``InfoReader.slot_infos``)."""
        return self.info_reader.slot_infos(r)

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
        self.rows.refresh(act)
        outputs = self._outputs
        outputs.out.fill(0.0)
        if self._num_threads > 1:  # numba's thread count is the calling thread's own setting
            numba.set_num_threads(self._num_threads)
        with MujocoTimersPaused():  # no clock reads inside mj_step (fsmm_gym.sim.native)
            self._advance(MJ_STEP, self._constants, self._tables, inputs, outputs, self._scratch)
        r = StepResult(self.obs, outputs.out, outputs.info, outputs.diverged, {})
        if self._task_hooks:
            tick_index = self.ticks[:, None] - r.out[:, O_TICKS, None].astype(np.int64) + self._tick_offsets
            dt = self.timing.control_dt
            self._apply_task_hooks(r, TickTimes((tick_index - 1) * dt, tick_index * dt), self.rows.step_channels(), act)
        if self.n_task_obs:
            self.rows.observe_task_after_step(np.flatnonzero(act & ~outputs.diverged))
        return r

    def _apply_task_hooks(self, r: StepResult, times: TickTimes, values: Mapping[str, np.ndarray],
                          active: np.ndarray) -> None:
        """Run the task's NumPy hooks over the step's trace: its reward and cost replace the compiled
        ones (in ``out`` and the info rows), its ``terminated`` and info keys are the result's."""
        cost_at = I_TERMS + STEP_TERMS.index("cost")
        trace = StepTrace(times, self.rows.schedule_params, values, self.trace_force, self.trace_tangential, self.trace_tip,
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


def available_threads() -> int:
    """The most threads a core can use here: ``numba.config.NUMBA_NUM_THREADS`` (the CPUs, unless the
    environment variable of that name says fewer)."""
    return int(numba.config.NUMBA_NUM_THREADS)


def checked_num_threads(num_threads: Any) -> int:
    """``num_threads`` as an int in [1, ``available_threads()``], or InvalidParameterError."""
    most = available_threads()
    if isinstance(num_threads, bool) or not isinstance(num_threads, (int, np.integer)) or not 1 <= num_threads <= most:
        raise InvalidParameterError("num_threads", num_threads, f"must be an integer in [1, {most}] (numba's threads "
                                    "on this machine: NUMBA_NUM_THREADS)")
    return int(num_threads)


def compile_kernels() -> None:
    """Compile (or load from numba's cache) the core's kernels by stepping a tiny batch once."""
    from fsmm_gym.control.law import FORCE_BASED
    from fsmm_gym.tasks.models import RigModel

    model = RigModel()
    timing = Timing()
    core = BatchedCore(model, ContactTask(model), 1, timing, ImpedanceLaw(FORCE_BASED, 1.0, 1.0, 1.0))
    core.reset_slot(0, np.random.default_rng(0))
    core.step(np.zeros((1, model.task_dim)), [np.random.default_rng(0)])
