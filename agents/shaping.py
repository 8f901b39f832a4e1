"""Training-only reward shaping of the vector env: a Lagrangian cost penalty and an action-rate penalty.

Both wrap the VecEnv that ``agents.envs.make_vec_env`` returns (outside its ``VecMonitor``),
so the Monitor CSV and the learning curves keep the env's own reward; only what the learner
sees changes. Evaluation never uses them: a trained model runs on the plain env.

* ``VecCostPenalty`` (PPO-Lagrangian): ``r_t <- r_t - lam * info["cost"]`` with the
  multiplier ``lam >= 0`` set by ``LagrangeCallback``, which after every rollout takes one
  projected dual-ascent step ``lam <- clip(lam + lr * (mean ep_cost - budget), 0, lam_max)``
  on the mean cost of the episodes that ended in the rollout (``ep_cost``: the episode sum of
  the per-step ``info["cost"]``, the agent steps in violation; ``agents.envs.EPISODE_KEYS``).
  The budget is therefore in agent steps: ``cost_budget * dt`` seconds in the benchmark's
  cost unit (``fsmm_gym.tasks.force_step``; 5.0 steps = 0.05 s at the default 100 Hz). The shipped
  ``configs/agents/ppo_lagrangian.yaml`` and its model keep this convention.
* ``VecActionRatePenalty``: ``r_t <- r_t - w * |a_t - a_{t-1}|^2`` (sum over the action's
  axes, SB3's clipped action in [-1, 1]); no penalty on an episode's first step.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper


@dataclass(frozen=True)
class LagrangianSettings:
    """The ``lagrangian`` section of an agent config.

    Attributes:
        cost_budget: Allowed mean episode cost in agent steps in violation per episode
            (the sum of ``info["cost"]``; times ``dt``: seconds of violation).
        lambda_lr: Dual-ascent step per unit of cost excess, per rollout.
        lambda_init: Multiplier at the start of training.
        lambda_max: Upper clip of the multiplier (keeps the shaped reward bounded).
    """

    cost_budget: float
    lambda_lr: float
    lambda_init: float = 0.0
    lambda_max: float = 10.0


def dual_ascent(lam: float, mean_cost: float, settings: LagrangianSettings) -> float:
    """One projected dual-ascent step of the multiplier, clipped to ``[0, lambda_max]``."""
    return float(np.clip(lam + settings.lambda_lr * (mean_cost - settings.cost_budget), 0.0, settings.lambda_max))


class VecCostPenalty(VecEnvWrapper):
    """Subtract ``lam * info["cost"]`` from every reward (``lam`` is set from outside).

    Args:
        venv: The training VecEnv; its infos carry ``cost``.
        lam: Initial multiplier (>= 0).
    """

    def __init__(self, venv: VecEnv, lam: float = 0.0) -> None:
        super().__init__(venv)
        self.lam = float(lam)

    def reset(self):
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        cost = np.array([float(info["cost"]) for info in infos])
        return obs, rewards - self.lam * cost, dones, infos


class VecActionRatePenalty(VecEnvWrapper):
    """Subtract ``weight * |a_t - a_{t-1}|^2`` from every reward, per sub-env.

    Args:
        venv: The training VecEnv (SB3 resets a finished sub-env at once).
        weight: Penalty weight per unit squared action change (>= 0).
    """

    def __init__(self, venv: VecEnv, weight: float) -> None:
        super().__init__(venv)
        self.weight = float(weight)
        self._prev = np.zeros((self.num_envs, *self.action_space.shape))
        self._has_prev = np.zeros(self.num_envs, np.bool_)
        self._actions = self._prev

    def reset(self):
        self._has_prev[:] = False
        return self.venv.reset()

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(actions)  # unchanged: the face's one action check (shape (N, d)) applies first
        self._actions = np.array(actions, dtype=np.float64)

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        rate = np.sum(np.square(self._actions - self._prev).reshape(self.num_envs, -1), axis=1)
        penalty = np.where(self._has_prev, self.weight * rate, 0.0)
        self._prev = self._actions.copy()
        self._has_prev = ~np.asarray(dones, np.bool_)
        return obs, rewards - penalty, dones, infos


class LagrangeCallback(BaseCallback):
    """Dual ascent of a ``VecCostPenalty``'s multiplier after every rollout; logs ``safety/*``.

    Args:
        penalty: The wrapper whose ``lam`` it updates.
        settings: Budget and step sizes.
    """

    def __init__(self, penalty: VecCostPenalty, settings: LagrangianSettings, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.penalty, self.settings = penalty, settings
        self._costs: list[float] = []

    def _on_step(self) -> bool:
        self._costs += [float(info["ep_cost"]) for info in self.locals.get("infos", []) if "ep_cost" in info]
        return True

    def _on_rollout_end(self) -> None:
        if self._costs:
            mean_cost = float(np.mean(self._costs))
            self.penalty.lam = dual_ascent(self.penalty.lam, mean_cost, self.settings)
            self.logger.record("safety/rollout_ep_cost", mean_cost)
            self._costs = []
        self.logger.record("safety/lambda", self.penalty.lam)


def shape_env(venv: VecEnv, lagrangian: dict[str, float] | None, action_rate_weight: float,
              lam: float | None = None) -> tuple[VecEnv, LagrangeCallback | None]:
    """Wrap ``venv`` with the penalties an agent config asks for.

    Args:
        venv: The training VecEnv (``make_vec_env``).
        lagrangian: The config's ``lagrangian`` section, or None for no cost penalty.
        action_rate_weight: The config's ``action_rate_weight`` (0: no action-rate penalty).
        lam: Multiplier to start from (a resumed run's); None: ``lambda_init``.

    Returns:
        The wrapped env and the callback that updates the multiplier (None without ``lagrangian``).
    """
    if action_rate_weight > 0:
        venv = VecActionRatePenalty(venv, action_rate_weight)
    if lagrangian is None:
        return venv, None
    settings = LagrangianSettings(**lagrangian)
    penalty = VecCostPenalty(venv, settings.lambda_init if lam is None else lam)
    return penalty, LagrangeCallback(penalty, settings)
