"""A Safety-Gymnasium face of the FSMM envs: ``step`` returns the cost beside the reward.

Safety-Gymnasium's envs return ``(obs, reward, cost, terminated, truncated, info)`` from
``step``; ``SafetyGymnasiumEnv`` gives an env made by ``gym.make`` that signature::

    env = SafetyGymnasiumEnv(gym.make("FSMMContact-v0"))
    obs, info = env.reset(seed=0)
    obs, reward, cost, terminated, truncated, info = env.step(env.action_space.sample())

The cost unit is the benchmark's one: seconds of constraint violation (the constraints of
``fsmm_gym.tasks.force_step``: contact lost after the grace time, force above ``cost_force_limit_n``,
base acceleration above ``cost_accel_limit_m_s2``). A step's cost is the env's
``info["cost"]`` (the fraction of the step's control ticks in violation) times the agent
step ``dt``; a diverged step costs the rest of the episode from the step's start (the
steps the time limit would still have run count as violated). Summed over an episode it
is the leaderboard's ``constraint_violation_s`` (``fsmm_gym.evaluation.metrics``), to
floating-point rounding for an episode that does not diverge; for one that diverges the
sum exceeds it by less than one agent step (the leaderboard counts the diverged step's
ticks before the divergence one by one). The cost is also in ``info["cost_s"]``; the
env's own ``info["cost"]`` and its terms are passed on unchanged. Rewards, observations
and trajectories are the wrapped env's.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

COST_KEY = "cost_s"  # info key of the step's cost, s of constraint violation


def step_cost_s(step_cost: float, dt: float, diverged: bool, steps_left: int) -> float:
    """Seconds of constraint violation of one agent step.

    Args:
        step_cost: The env's ``info["cost"]``: fraction of the step's ticks in violation (1 if diverged).
        dt: Agent step, s.
        diverged: The physics diverged in this step (the episode ends).
        steps_left: Agent steps the time limit would still have run after this one.
    """
    return float(step_cost) * dt + (steps_left * dt if diverged else 0.0)


class SafetyGymnasiumEnv(gym.Wrapper):
    """``step`` -> ``(obs, reward, cost, terminated, truncated, info)``, cost in seconds (module docstring).

    Args:
        env: An FSMM env made by ``gym.make`` (its ``spec.max_episode_steps`` sets what a
            diverged step costs; without a time limit a diverged step costs ``dt``).
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        spec = env.spec
        self._max_steps = spec.max_episode_steps if spec is not None else None
        self._steps = 0

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        self._steps = 0
        return self.env.reset(**kwargs)

    def step(self, action: Any) -> tuple[np.ndarray, float, float, bool, bool, dict[str, Any]]:  # type: ignore[override]
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        steps_left = max(self._max_steps - self._steps, 0) if self._max_steps is not None else 0
        cost = step_cost_s(info["cost"], self.env.unwrapped.dt, bool(info["diverged"]), steps_left)
        info[COST_KEY] = cost
        return obs, reward, cost, terminated, truncated, info
