"""The task's per-tick channels of a batch's slots, evaluated ahead for many ticks at once.

A task's schedules (``fsmm_gym.tasks.base.Task.schedules``: target forces, a shaker, a moving
wall, sensor effects) depend on each tick's time and the episode's parameters, never on the
state, so ``ScheduleRows`` evaluates them for the next ``schedule_ticks`` ticks of a slot in one
call and the kernel reads its tick's row (``StepInputs.schedule``, ``schedule_start``,
``offsets``). A batch of few slots evaluates longer rows; the values never depend on it.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from fsmm_gym.batch.timing import Timing
from fsmm_gym.errors import InvalidParameterError
from fsmm_gym.sim.sensors import MAX_FORCE_DELAY_TICKS
from fsmm_gym.tasks.base import (CH_FORCE_DELAY, CH_FORCE_LOWPASS, CHANNELS, COL_FORCE_DELAY, COL_FORCE_LOWPASS,
                                 N_SCHEDULE_COLUMNS, Task, TickTimes, require_schedule)

# control ticks of the task's schedules evaluated in one call: SCHEDULE_SLOT_TICKS over the batch's slots,
# between SCHEDULE_TICKS (32 agent steps at the default rates) and MAX_SCHEDULE_TICKS (a registered episode,
# 3000 ticks, in one call: a single env evaluates them once per episode, not every 32 steps)
SCHEDULE_TICKS = 320
MAX_SCHEDULE_TICKS = 3_200
SCHEDULE_SLOT_TICKS = 25_600


def schedule_ticks(num_slots: int) -> int:
    """Control ticks of each slot's schedule rows evaluated in one call of the task's schedules for a
    batch of ``num_slots`` (before rounding to whole agent steps): fewer slots, longer rows. The values
    do not depend on it (a schedule is a function of each tick's time), only the number of calls."""
    return max(SCHEDULE_TICKS, min(MAX_SCHEDULE_TICKS, SCHEDULE_SLOT_TICKS // num_slots))


class ScheduleRows:
    """The schedule rows of ``num_slots`` slots of ``task``, and its observation entries at the end
    of each agent step they cover.

    Args:
        task: The bound task.
        timing: The core's rates.
        task_dim: The task-space dimension d (vector channels have d columns).
        ticks: (B,) int64 each slot's episode tick, the core's own table (read, never written).
        obs: (B, obs size) the core's observations; the task's entries are its last columns.
    """

    def __init__(self, task: Task, timing: Timing, task_dim: int, ticks: np.ndarray, obs: np.ndarray) -> None:
        B, T = ticks.shape[0], timing.ticks_per_step
        self.task, self.timing, self.task_dim, self.ticks, self.obs = task, timing, task_dim, ticks, obs
        self.scheduled = np.array([name in task.channels for name in CHANNELS], np.bool_)
        self.n_task_obs = len(task.observation_names)
        # the episode parameters the task's schedules read, as (B, 1) column views
        self.episode_values = np.zeros((B, len(task.schedule_parameters)))
        self.bind_views()
        # the task's channels for the next schedule_ticks ticks of each slot (at least one step), evaluated
        # in one call of its schedules for many steps: row j of slot b is its tick schedule_start[b] + j + 1
        self.schedule_ticks = max(T, (schedule_ticks(B) // T) * T)
        self.schedule = np.zeros((B, self.schedule_ticks, N_SCHEDULE_COLUMNS))
        self.schedule_start = np.full(B, -2 * self.schedule_ticks, np.int64)  # stale: filled at the first step
        self.offsets = np.zeros(B, np.int64)  # the row of each slot's first tick of the last step (the kernel's)
        # the task's observation entries at the end of each agent step the schedule rows cover
        self._task_obs_rows = np.zeros((B, self.schedule_ticks // T, self.n_task_obs))
        self._safe_steps = 0  # steps every slot's schedule rows still cover (0: check them)
        self._slot_index = np.arange(B)[:, None]
        self._step_ticks = np.arange(T)

    def bind_views(self) -> None:
        """``schedule_params``: the task's schedule parameters as (B, 1) views of ``episode_values``
        (again after unpickling, which copies views apart from their table)."""
        names = self.task.schedule_parameters
        self.schedule_params = {name: self.episode_values[:, i:i + 1] for i, name in enumerate(names)}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.bind_views()

    def start_episode(self, b: int, params: Mapping[str, float]) -> None:
        """Slot ``b`` starts an episode of ``params``: its rows are stale until the next step evaluates them."""
        self.episode_values[b] = [params[name] for name in self.task.schedule_parameters]
        self.schedule_start[b] = -2 * self.schedule_ticks
        self._safe_steps = 0

    def slot_row(self, b: int, tick: int) -> np.ndarray:
        """Slot ``b``'s schedule columns at the end of episode tick ``tick`` (a tick that starts one
        period before), as the kernel reads them."""
        dt = self.timing.control_dt
        times = TickTimes(np.array([[(tick - 1) * dt]]), np.array([[tick * dt]]))
        out = np.zeros((1, 1, N_SCHEDULE_COLUMNS))
        self._fill(times, {k: v[b:b + 1] for k, v in self.schedule_params.items()}, out)
        return out[0, 0]

    def _fill(self, times: TickTimes, p: Mapping[str, np.ndarray], out: np.ndarray) -> None:
        """The task's channels for ``times`` into the schedule columns ``out`` (B, T, columns)."""
        values = self.task.schedules(times, p)
        B, T = times.end_s.shape
        name_of = type(self.task).__name__
        for name in self.task.channels:
            if name not in values:
                raise InvalidParameterError(f"{name_of}.schedules()", sorted(values),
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
                raise InvalidParameterError(f"{name_of}.schedules()['force_sensor_delay_s']",
                                            float(out[:, :, COL_FORCE_DELAY].max()),
                                            f"must round to 0..{MAX_FORCE_DELAY_TICKS - 1} control ticks")
        if self.scheduled[CH_FORCE_LOWPASS] and (out[:, :, COL_FORCE_LOWPASS] < 0).any():
            raise InvalidParameterError(f"{name_of}.schedules()['force_sensor_lowpass_hz']",
                                        float(out[:, :, COL_FORCE_LOWPASS].min()), "must be >= 0 Hz (0: no filter)")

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

    def observe_task(self, slots: np.ndarray) -> None:
        """Write the task's extra observation entries of ``slots`` at their current time."""
        if not self.n_task_obs or slots.size == 0:
            return
        self.obs[slots, -self.n_task_obs:] = self._task_observation(slots, self.ticks[slots, None])[:, 0]

    def observe_task_after_step(self, slots: np.ndarray) -> None:
        """``observe_task`` after a whole step of ``slots``, from the rows ``_evaluate`` made with their
        schedules (the entries at the end of each step they cover: the same numbers)."""
        if not self.n_task_obs or slots.size == 0:
            return
        step = (self.ticks[slots] - self.schedule_start[slots]) // self.timing.ticks_per_step - 1
        self.obs[slots, -self.n_task_obs:] = self._task_obs_rows[slots, step]

    def step_rows(self, column: int | None = None) -> np.ndarray:
        """The rows of the last step's ticks, (B, T, columns), or their ``column`` (B, T)."""
        ticks = self.offsets[:, None] + self._step_ticks
        return self.schedule[self._slot_index, ticks] if column is None else self.schedule[self._slot_index, ticks, column]

    def step_channels(self) -> dict[str, np.ndarray]:
        """The task's channels of the last step's ticks, (B, T) or (B, T, d), as its hooks see them."""
        rows, d = self.step_rows(), self.task_dim
        return {name: rows[:, :, CHANNELS[name].column:CHANNELS[name].column + d] if CHANNELS[name].vector
                else rows[:, :, CHANNELS[name].column] for name in self.task.channels}

    def refresh(self, active: np.ndarray) -> None:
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
            self._evaluate(slots)
            covered[slots] = L
        # finished episodes (inactive until a reset, which sets _safe_steps to 0) do not count
        self._safe_steps = int(covered[active].min()) // T - 1 if active.any() else 0  # this step takes one

    def _evaluate(self, slots: np.ndarray) -> None:
        """The schedules of ``slots`` for their next ``schedule_ticks`` ticks."""
        L = self.schedule_ticks
        self.schedule_start[slots] = self.ticks[slots]
        tick_index = self.ticks[slots, None] + np.arange(1, L + 1)  # episode tick after each tick
        dt = self.timing.control_dt
        rows = np.zeros((slots.size, L, N_SCHEDULE_COLUMNS))
        self._fill(TickTimes((tick_index - 1) * dt, tick_index * dt),
                   {k: v[slots] for k, v in self.schedule_params.items()}, rows)
        self.schedule[slots] = rows
        if self.n_task_obs:  # the task's observation entries at the end of each step these rows cover
            T = self.timing.ticks_per_step
            self._task_obs_rows[slots] = self._task_observation(slots, tick_index[:, T - 1::T])
