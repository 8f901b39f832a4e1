"""The batched core: B episodes of one model, task and law advanced in lockstep by one compiled call.

``kernel`` (the compiled inner loop over slots and control ticks), ``timing`` (``Timing``: the
nested rates), ``options`` (``CoreOptions``: what the core runs), ``schedules`` (``ScheduleRows``:
the task's channels, evaluated ahead), ``readouts`` (``StepResult`` and the per-step info) and
``core`` (``BatchedCore``: the slots' tables, resets and steps). Every face (single env, vector
env, SB3 VecEnv, the leaderboard's rollouts) runs on it.
"""
