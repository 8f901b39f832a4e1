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
(``fsmm_gym.control.impedance``; ``configs/agents/sac_variable_impedance.yaml``). No wrapper changes
the actions.

Observations. The env already scales every block to order one
(``fsmm_gym.control.observation``: encoder angles / 0.05 rad, velocities / 0.5 rad/s, forces / 50
N, base acceleration / 1.7 g), so no ``VecNormalize`` is used and a saved model needs no
statistics file: ``fsmm_gym.evaluation`` runs it on the plain env.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
from gymnasium.envs.registration import load_env_creator

from fsmm_gym.batch.core import available_threads

from .stats import EPISODE_KEYS, INFO_KEYWORDS, EpisodeStats  # noqa: F401  (EPISODE_KEYS: public here too)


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

    env = gym.make(env_id, controller=make_controller(baseline), **dict(env_kwargs or {}))
    env = EpisodeStatsWrapper(env)
    return Monitor(env, filename=None if monitor_path is None else str(monitor_path),
                   info_keywords=INFO_KEYWORDS, override_existing=not append_monitor)


def make_vec_env(env_id: str, baseline: str | None, env_kwargs: dict[str, Any] | None, n_envs: int,
                 monitor_path: str | Path | None = None, append_monitor: bool = False, num_threads: int = 1):
    """The training env with ``n_envs`` episodes in one batched core (``fsmm_gym.envs.sb3.FSMMVecEnv``,
    stepped by ``num_threads`` threads, or as many as this machine has if fewer: the numbers are the
    same at any count), with the same episode statistics and Monitor CSV as ``make_env``."""
    from stable_baselines3.common.monitor import ResultsWriter
    from stable_baselines3.common.vec_env import VecMonitor

    from fsmm_gym.envs.sb3 import FSMMVecEnv

    from .vec import VecEpisodeStats  # the train extra (stable-baselines3)

    threads = min(num_threads, available_threads())
    venv = VecEpisodeStats(FSMMVecEnv(env_id, n_envs, controller=make_controller(baseline), num_threads=threads,
                                      **dict(env_kwargs or {})))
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
