"""What a leaderboard run computed, and the time it would take with no overhead at all (its ideal).

The ideal of a run is the physics it computed at the speed of raw MuJoCo spread over its workers:
``physics steps x (seconds of one raw mujoco.mj_step, measured in the same run) / workers``, with
the physics steps those of the episodes the run computed (cached ones are not counted): every
control tick of an episode (its record's ``control_ticks``) times the physics steps per tick of
the suite's env. ``RunWork.summary`` sets the run's wall time against it (issue 17's target: the
run's wall time at most 1.3x the ideal); ``fsmm leaderboard`` times the run from its process's
start (``process_start``: the imports, the entries' checks and model loads before the first episode
included), a task of ``--task`` from the task's start. A second figure times ``mj_step`` called from
compiled code (as the batched core calls it, ``fsmm_gym.sim.physics.raw_steps``, with MuJoCo's
profiling timers paused: ``fsmm_gym.sim.native.MujocoTimersPaused``) in ``workers``
processes at once: on this project's 2-core machines a second process gains about 1.3x, not 2x,
so that ideal is the one a run can approach.
"""

from __future__ import annotations

import os
import statistics
import time
from concurrent.futures import Executor, ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from typing import Any

import mujoco

RAW_STEPS_TIMED = 20_000  # raw mj_step calls per timing (about 60 ms)
PARALLEL_TIMING_MIN_STEPS = 10_000_000  # physics steps (~30 s of work) from which a run times the second ideal


def process_start() -> float:
    """The ``time.perf_counter()`` reading at this process's start (on Linux, from ``/proc``, to 10 ms; elsewhere
    the reading now): a run timed from it includes the interpreter's start, the imports and the checks before
    its first episode."""
    now = time.perf_counter()
    try:
        with open("/proc/self/stat") as f:
            start_ticks = int(f.read().rsplit(")", 1)[1].split()[19])  # field 22: starttime, clock ticks after boot
        with open("/proc/uptime") as f:
            uptime_s = float(f.read().split()[0])
        age_s = uptime_s - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return now
    return now - max(age_s, 0.0)


def raw_mj_step_times(model: mujoco.MjModel) -> list[float]:
    """Three timings of a raw ``mujoco.mj_step`` of ``model`` (s each) from a Python loop on a fresh
    ``MjData``; a run takes them before and after its episodes and uses the median of all."""
    times = []
    for _ in range(3):
        data = mujoco.MjData(model)
        t0 = time.perf_counter()
        for _ in range(RAW_STEPS_TIMED):
            mujoco.mj_step(model, data)
        times.append((time.perf_counter() - t0) / RAW_STEPS_TIMED)
    return times


def _time_compiled_steps(xml: str) -> list[float]:
    from fsmm_gym.sim.native import MJ_STEP, MujocoTimersPaused
    from fsmm_gym.sim.physics import raw_steps

    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    raw_steps(MJ_STEP, model._address, data._address, 10)  # compiled (or loaded) first
    times = []
    for _ in range(5):
        with MujocoTimersPaused():  # as the batched core calls it
            t0 = time.perf_counter()
            raw_steps(MJ_STEP, model._address, data._address, 10 * RAW_STEPS_TIMED)
            times.append((time.perf_counter() - t0) / (10 * RAW_STEPS_TIMED))
    return times


def parallel_compiled_mj_step_s(xml: str, workers: int, pool: Executor | None = None) -> float:
    """Seconds per ``mj_step`` of the MJCF ``xml`` called from compiled code while ``workers``
    processes step at once (the median over all of them): the processes of ``pool``, idle (a
    leaderboard's own workers, once its episodes are done), or a pool of new ones."""
    if pool is not None:
        return statistics.median(t for times in pool.map(_time_compiled_steps, [xml] * workers) for t in times)
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as own:
        return parallel_compiled_mj_step_s(xml, workers, own)


@dataclass
class RunWork:
    """The episodes a run computed (not read from the cache) and their control ticks."""

    computed_episodes: int = 0
    control_ticks: int = 0
    episodes_wall_s: float = 0.0  # wall time of the evaluation itself (no plots, no reports)
    notes: list[str] = field(default_factory=list)

    def add(self, records: list[dict[str, Any]]) -> None:
        self.computed_episodes += len(records)
        self.control_ticks += sum(int(r["control_ticks"]) for r in records)

    def summary(self, substeps: int, raw_step_times: list[float], workers: int, wall_s: float,
                parallel_raw_step_s: float | None = None) -> str:
        """The run's wall time, the episodes' wall time, their ideal and the ratios (and the ideal with the
        raw step timed in ``workers`` processes at once, where given)."""
        raw_step_s = statistics.median(raw_step_times)
        if not self.computed_episodes:
            return f"Wall time of this run: {wall_s:.0f} s (every episode read from the cache)."
        physics = self.control_ticks * substeps
        ideal = physics * raw_step_s / max(workers, 1)
        return (f"Wall time of this run: {wall_s:.0f} s, of which its {self.computed_episodes} episodes "
                f"{self.episodes_wall_s:.0f} s; their ideal {ideal:.0f} s = {physics:,} physics steps x "
                f"{raw_step_s * 1e6:.2f} us (a raw mj_step, median of six timings in this run) / {workers} workers: "
                f"episodes {self.episodes_wall_s / ideal:.2f}x ideal, whole run {wall_s / ideal:.2f}x."
                + ("" if parallel_raw_step_s is None else
                   f" With mj_step called from compiled code in {workers} processes at once "
                   f"({parallel_raw_step_s * 1e6:.2f} us a step) the ideal is {physics * parallel_raw_step_s / max(workers, 1):.0f} s: episodes "
                   f"{self.episodes_wall_s / (physics * parallel_raw_step_s / max(workers, 1)):.2f}x."))
