"""The batched core: B episodes of one model, task and law advanced in lockstep by one compiled call.

``kernel`` (the compiled inner loop over slots and control ticks) and ``core`` (``BatchedCore``,
``Timing``: the slots' tables, resets and steps). Every face (single env, vector env, SB3 VecEnv,
the leaderboard's rollouts) runs on it.
"""
