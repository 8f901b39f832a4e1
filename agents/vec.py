"""Episode statistics for the SB3 VecEnv of the batched core (needs the train extra)."""

from __future__ import annotations

from stable_baselines3.common.vec_env import VecEnvWrapper

from .stats import EpisodeStats


class VecEpisodeStats(VecEnvWrapper):
    """``EpisodeStatsWrapper`` for every sub-env of an ``FSMMVecEnv`` (SB3 resets a sub-env at once)."""

    def reset(self):
        step_time = self.venv.core.task.force_step_time_s
        self._stats = [EpisodeStats(step_time) for _ in range(self.num_envs)]
        return self.venv.reset()

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for i, info in enumerate(infos):
            self._stats[i].update(info)
            if dones[i]:
                info.update(self._stats[i].summary(info))
                self._stats[i] = EpisodeStats(self._stats[i].step_time_s)
        return obs, rewards, dones, infos
