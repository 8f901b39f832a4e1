"""The one rollout path of the evaluation: many episodes of one policy in lockstep on the batched core.

``lockstep_rollouts`` resets every episode in its own slot of a ``fsmm_gym.batch.core.BatchedCore``
(with its own seed and options, as ``env.reset(seed=..., options=...)`` does), then calls
``policy.predict`` once per agent step on the batch of all observations and steps them
together until each has terminated (diverged) or reached the env's time limit. Episodes of
different env kwargs (suite parts) run in separate cores. Each episode's trace holds the true
signals of every control tick (``EpisodeTrace``), exactly as a single env made with
``record_trace=True`` reports them; the results do not depend on which episodes share a batch.

``predict`` receives observations of shape (n, obs_dim) and ``episode_start`` (n,), as SB3
policies do on a vector env, and returns ``(actions, state)`` with actions of shape
(n, act_dim) (``policy_output``: nothing is reshaped); rows of finished episodes are ignored.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding

from fsmm_gym.batch.core import BatchedCore
from fsmm_gym.envs.base import as_action, env_class, make_env_core
from fsmm_gym.errors import InvalidActionError
from fsmm_gym.evaluation.suites import EpisodeSpec, stable_hash
from fsmm_gym.evaluation.trace import EpisodeTrace

MAX_BATCH = 256  # slots per core; larger parts run in several batches


def policy_output(result: Any, shape: tuple[int, int]) -> tuple[np.ndarray, Any]:
    """``(actions, state)`` of a ``predict`` result on a batch: a 2-tuple whose actions are real
    numbers of ``shape`` (n, act_dim), as float64.

    Raises:
        InvalidActionError: Saying what ``predict`` returned instead.
    """
    if not (isinstance(result, tuple) and len(result) == 2):
        kind = f"a tuple of {len(result)}" if isinstance(result, tuple) else type(result).__name__
        raise InvalidActionError(f"predict returned {kind}, not a tuple (action, state)")
    try:
        return as_action(result[0], shape), result[1]
    except InvalidActionError as exc:
        raise InvalidActionError(f"predict on {shape[0]} observations: {exc}") from None


def lockstep_rollouts(env_id: str, env_kwargs: dict[str, Any], episodes: Sequence[EpisodeSpec],
                      policy: Any) -> list[tuple[dict[str, float], EpisodeTrace]]:
    """``(params, trace)`` of every episode, in order, under ``policy`` (deterministic ``predict``).

    Args:
        env_id: A registered FSMM env id.
        env_kwargs: Constructor kwargs shared by all episodes (an episode's own ``env_kwargs`` win).
        episodes: The episodes (seeds, options, env kwargs).
        policy: Object with SB3's batched ``predict``.
    """
    results: list[tuple[dict[str, float], EpisodeTrace] | None] = [None] * len(episodes)
    groups: dict[str, list[int]] = {}
    for i, ep in enumerate(episodes):
        groups.setdefault(stable_hash(ep.env_kwargs), []).append(i)
    max_steps = gym.spec(env_id).max_episode_steps
    for indices in groups.values():
        kwargs = {**env_kwargs, **episodes[indices[0]].env_kwargs}
        for start in range(0, len(indices), MAX_BATCH):
            chunk = indices[start:start + MAX_BATCH]
            core = make_env_core(env_class(env_id), len(chunk), kwargs)
            for i, result in zip(chunk, _run(core, [episodes[i] for i in chunk], policy, max_steps)):
                results[i] = result
            core.release()  # its physics slots serve the next core of this process
    return results  # type: ignore[return-value]


def _run(core: BatchedCore, episodes: Sequence[EpisodeSpec], policy: Any,
         max_steps: int) -> list[tuple[dict[str, float], EpisodeTrace]]:
    B, T, d = core.num_slots, core.timing.ticks_per_step, core.task_dim
    rngs = [seeding.np_random(ep.seed)[0] for ep in episodes]
    params = [dict(core.reset_slot(b, rngs[b], ep.options)) for b, ep in enumerate(episodes)]
    # one block of T ticks per agent step; a slot's last block is cut at its divergence
    force, target = np.zeros((max_steps, B, T)), np.zeros((max_steps, B, T))
    tangential, disturbance = np.zeros((max_steps, B, T)), np.zeros((max_steps, B, T))
    accel, sat = np.zeros((max_steps, B, T, d)), np.zeros((max_steps, B, T), np.bool_)
    steps, last_valid, diverged = np.zeros(B, np.int64), np.full(B, T, np.int64), np.zeros(B, np.bool_)
    active, state = np.ones(B, np.bool_), None
    episode_start = np.ones(B, np.bool_)
    for step in range(max_steps):
        actions, state = policy_output(policy.predict(core.obs.copy(), state=state, episode_start=episode_start,
                                                      deterministic=True), (B, core.action_size))
        episode_start = np.zeros(B, np.bool_)
        r = core.step(actions, rngs, active)
        force[step], target[step], accel[step], sat[step] = core.trace_force, core.targets, core.trace_accel, core.trace_sat
        tangential[step], disturbance[step] = core.tangential_errors, core.disturbances
        steps[active] += 1
        ended = r.terminated & active
        last_valid[ended] = r.valid_ticks[ended]
        diverged |= r.diverged & active
        active &= ~ended
        if not active.any():
            break
    dt, step_time = core.timing.control_dt, core.task.force_step_time_s
    out = []
    for b in range(B):
        n = int((steps[b] - 1) * T + last_valid[b])
        rows = slice(0, int(steps[b]))
        out.append((params[b], EpisodeTrace(
            time_s=np.arange(1, n + 1) * dt, contact_force=force[rows, b].reshape(-1)[:n],
            target_force=target[rows, b].reshape(-1)[:n], base_acceleration=accel[rows, b].reshape(-1, d)[:n],
            actuator_saturated=sat[rows, b].reshape(-1)[:n], diverged=bool(diverged[b]),
            control_dt_s=dt, step_time_s=step_time, episode_duration_s=max_steps * T * dt,
            tangential_error_m=tangential[rows, b].reshape(-1)[:n], disturbance_force_n=disturbance[rows, b].reshape(-1)[:n])))
    return out
