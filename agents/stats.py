"""Per-episode statistics of training episodes, from their step infos (no stable-baselines3 needed).

``EpisodeStats`` aggregates one episode; the single env's ``EpisodeStatsWrapper``
(``fsmm_gym.agents.envs``) and the VecEnv's ``VecEpisodeStats`` (``fsmm_gym.agents.vec``) both
use it, so it sits below both.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fsmm_gym.envs.base import REWARD_TERMS
from fsmm_gym.evaluation.metrics import FORCE_ERROR_DELAY_S, FORCE_ERROR_REL_WORST

# Episode aggregates that EpisodeStatsWrapper adds to the info of an episode's last step;
# the Monitor CSV (info_keywords) and TensorBoard (episode/...) carry them.
EPISODE_KEYS = (
    "force_error_rel",  # RMS of (F - F*)/F* from step + 0.5 s to the end, at the agent rate, capped at 1
    "diverged",  # the physics diverged (the episode was cut short)
    "contact_force",  # true contact force at the last step, N
    "target_force",  # target force at the last step, N
    "max_contact_force",  # largest true contact force at an agent step, N
    "base_acc_rms",  # RMS of the base-acceleration norm after the step, m/s^2
    "saturation",  # mean fraction of control ticks with a saturated actuator
    "contact_lost_steps",  # agent steps after the step time with zero contact force
) + tuple(f"ep_{t}" for t in ("cost", *REWARD_TERMS))  # episode sum of the cost and of each reward term
INFO_KEYWORDS = EPISODE_KEYS


class EpisodeStats:
    """Per-episode aggregates (``EPISODE_KEYS``) of one episode, from its step infos."""

    def __init__(self, step_time_s: float) -> None:
        self.step_time_s = float(step_time_s)
        self._sq_err: list[float] = []
        self._acc_sq: list[float] = []
        self._sat: list[float] = []
        self._terms = dict.fromkeys(("cost", *REWARD_TERMS), 0.0)
        self._max_force = 0.0
        self._lost = 0

    def update(self, info: dict[str, Any]) -> None:
        """Add one step's info."""
        t, force, target = info["time_s"], info["contact_force"], info["target_force"]
        terms = self._terms
        for term in terms:
            terms[term] += float(info[term])
        self._sat.append(float(info["actuator_saturation_fraction"]))
        if force > self._max_force and math.isfinite(force):
            self._max_force = force
        if t >= self.step_time_s:
            self._acc_sq.append(float(sum([a * a for a in info["base_acceleration"]])))
            self._lost += force <= 0.0
        if t >= self.step_time_s + FORCE_ERROR_DELAY_S and target > 0:
            self._sq_err.append(((force - target) / target) ** 2)

    def summary(self, info: dict[str, Any]) -> dict[str, Any]:
        """The aggregates at the episode's last step (``info``)."""
        diverged = bool(info["diverged"])
        err = math.sqrt(float(np.mean(self._sq_err))) if self._sq_err else FORCE_ERROR_REL_WORST
        out: dict[str, Any] = {
            "force_error_rel": FORCE_ERROR_REL_WORST if diverged or not math.isfinite(err)
            else min(err, FORCE_ERROR_REL_WORST),
            "diverged": diverged,
            "max_contact_force": self._max_force,
            "base_acc_rms": math.sqrt(float(np.mean(self._acc_sq))) if self._acc_sq else 0.0,
            "saturation": float(np.mean(self._sat)) if self._sat else 0.0,
            "contact_lost_steps": self._lost,
        }
        out.update({f"ep_{t}": v for t, v in self._terms.items()})
        return out
