"""Training envs: the benchmark env with an optional inner controller, episode statistics, Monitor.

The residual. With an inner controller (``--base robust_force`` or ``robust_position``)
the env itself adds the agent's action to the controller's command: at every control tick
(1 kHz) the commanded tip force is ``controller.command(measurement) + a * residual_scale``
(N, base axes), where ``a`` in ``[-1, 1]^d`` is the agent's action, clipped by the env and
held over the agent step (10 ms). ``residual_scale`` (env kwarg, 20 N by default; the
targets are 15-40 N) therefore bounds the residual to ``±residual_scale`` N per axis.
Without a controller (``--base none``) the action is the whole command, scaled by
``max_command_force`` (100 N). With ``action_mode: variable_impedance`` in the config's
``env_kwargs`` the action instead sets the force-based controller's damping and stiffness
(``fsmm_gym.impedance``; ``configs/agents/sac_variable_impedance.yaml``). No wrapper changes
the actions.

Observations. The env already scales every block to order one
(``fsmm_gym.observation``: encoder angles / 0.05 rad, velocities / 0.5 rad/s, forces / 50
N, base acceleration / 1.7 g), so no ``VecNormalize`` is used and a saved model needs no
statistics file: ``fsmm_gym.evaluation`` runs it on the plain env.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.envs.registration import load_env_creator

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
        for term in self._terms:
            self._terms[term] += float(info[term])
        self._sat.append(float(info["actuator_saturation_fraction"]))
        if math.isfinite(force):
            self._max_force = max(self._max_force, force)
        if t >= self.step_time_s:
            self._acc_sq.append(float(np.sum(np.square(info["base_acceleration"]))))
            self._lost += int(force <= 0.0)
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


class EpisodeStatsWrapper(gym.Wrapper):
    """Add ``EPISODE_KEYS`` to the info of each episode's last step.

    Wrap it around the env made by ``gym.make`` (outside the TimeLimit, so that it sees
    truncations) and inside ``Monitor``.
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._stats = EpisodeStats(self.env.unwrapped.force_step_time_s)

    def reset(self, **kwargs: Any):
        self._stats = EpisodeStats(self.env.unwrapped.force_step_time_s)
        return self.env.reset(**kwargs)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._stats.update(info)
        if terminated or truncated:
            info.update(self._stats.summary(info))
        return obs, reward, terminated, truncated, info


def make_controller(baseline: str | None):
    """A fresh inner controller from a ``configs/baselines`` name or YAML path (None: none)."""
    if baseline is None:
        return None
    from fsmm_gym.baselines import load_baseline

    return load_baseline(baseline)


def make_env(env_id: str, baseline: str | None, env_kwargs: dict[str, Any] | None = None,
             monitor_path: str | Path | None = None, append_monitor: bool = False) -> gym.Env:
    """The training env: ``gym.make`` with the controller, episode statistics and a Monitor.

    Args:
        env_id: Registered env id (``FSMMContact-v0``).
        baseline: Inner controller config (None: plain RL).
        env_kwargs: Further env kwargs (``residual_scale`` ...).
        monitor_path: Monitor CSV file (``.monitor.csv`` is not appended); None: no file.
        append_monitor: Append to an existing CSV (a resumed run) instead of replacing it.
    """
    from stable_baselines3.common.monitor import Monitor

    import fsmm_gym  # noqa: F401  (registers the envs)

    env = gym.make(env_id, controller=make_controller(baseline), **dict(env_kwargs or {}))
    env = EpisodeStatsWrapper(env)
    return Monitor(env, filename=None if monitor_path is None else str(monitor_path),
                   info_keywords=INFO_KEYWORDS, override_existing=not append_monitor)


def make_vec_env(env_id: str, baseline: str | None, env_kwargs: dict[str, Any] | None, n_envs: int,
                 monitor_path: str | Path | None = None, append_monitor: bool = False):
    """The training env with ``n_envs`` episodes in one batched core (``fsmm_gym.envs.sb3.FSMMVecEnv``),
    with the same episode statistics and Monitor CSV as ``make_env``."""
    from stable_baselines3.common.monitor import ResultsWriter
    from stable_baselines3.common.vec_env import VecMonitor

    from fsmm_gym.envs.sb3 import FSMMVecEnv

    from .vec import VecEpisodeStats

    venv = VecEpisodeStats(FSMMVecEnv(env_id, n_envs, controller=make_controller(baseline), **dict(env_kwargs or {})))
    monitor = VecMonitor(venv, info_keywords=INFO_KEYWORDS)
    if monitor_path is not None:
        monitor.results_writer = ResultsWriter(str(monitor_path), header={"t_start": monitor.t_start,
                                                                          "env_id": env_id},
                                               extra_keys=INFO_KEYWORDS, override_existing=not append_monitor)
    return monitor


def make_residual_env(baseline: str | None = "robust_force_fig4_7", base_env_id: str = "FSMMContact-v0",
                      **kwargs: Any) -> gym.Env:
    """Entry point of ``FSMMContactResidual-v0`` (registered by ``import fsmm_gym``): a benchmark env
    with a controller.

    Lets tools that pass only plain data as env kwargs (rl-zoo3's ``env_kwargs``) train a
    residual on a named baseline.

    Args:
        baseline: ``configs/baselines`` name or YAML path of the inner controller (what
            ``controller=`` takes); None for no controller.
        base_env_id: The registered benchmark env to build.
        **kwargs: Its other constructor kwargs (``residual_scale`` ...).

    Raises:
        ControllerMismatchError: For a baseline pinned to the other task dimension than
            ``base_env_id``'s, naming the shipped config that fits.
    """
    creator = load_env_creator(gym.spec(base_env_id).entry_point)
    return creator(controller=baseline, **kwargs)
