"""A PI outer loop on the normal-force error, as a residual policy with SB3's batched ``predict``.

The worked example of docs/leaderboard.md ("Your own entry") as a module, so that code can name
it (``policy: fsmm_gym.evaluation.pi_residual:make`` in an entry, the adaptation-gap gate's
reference entry ``configs/gap/pi_soft_setpoint.yaml``). At the agent rate (100 Hz) it adds

    r_x = kp e + ki ∫ e dt,   e = F* - F   (N; F the measured normal force, F/T X reads -F)

to the inner law's command along the wall normal (X), with the integral held within the
residual's range (anti-windup: ``|ki ∫ e| <= residual_scale``), and nothing along Y. Each row of a
batch is one episode; ``episode_start[i]`` clears row ``i``'s integral. The observation is
decoded with the env's own layout (``fsmm_gym.control.observation``), so a task's extra
observation entries after the model's are ignored.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from fsmm_gym.errors import InvalidParameterError

DEFAULT_KP = 0.1  # N of residual per N of force error
DEFAULT_KI = 0.5  # N of residual per N·s of integrated force error


class PIForceResidual:
    """PI on the normal-force error (module docstring).

    Args:
        env: A single env of the task (for its observation layout, agent step and residual scale).
        kp: Proportional gain, N/N, >= 0.
        ki: Integral gain, N/(N·s), >= 0.

    Raises:
        InvalidParameterError: A gain that is negative or not a finite number.
    """

    def __init__(self, env: Any, kp: float = DEFAULT_KP, ki: float = DEFAULT_KI) -> None:
        for name, value in (("kp", kp), ("ki", ki)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value < 0:
                raise InvalidParameterError(name, value, "must be a finite number >= 0")
        u = env.unwrapped
        self.layout, self.dt = u.rig_spec.observation_layout, float(u.dt)
        self.scale = float(u.residual_scale if u.controller is not None else u.max_command_force)
        self.kp, self.ki = float(kp), float(ki)
        self.integral = np.zeros(0)
        self.action_dim = int(env.action_space.shape[0])

    def force_error(self, obs: np.ndarray) -> np.ndarray:
        """``F* - F`` (N) of each row of a batch of observations."""
        m = self.layout.decode_batch(np.atleast_2d(obs))  # SI rows: q, q', f, a, F*
        return m[:, -1] + m[:, 2 * self.layout.n_joints]  # the F/T X axis reads -F when pressing

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        """Residual actions (n, act_dim) in [-1, 1] for a batch (or one observation)."""
        obs = np.asarray(observation)
        error = self.force_error(obs)
        if len(self.integral) != len(error):
            self.integral = np.zeros(len(error))
        if episode_start is not None:
            self.integral[np.broadcast_to(np.asarray(episode_start, bool), error.shape)] = 0.0
        limit = self.scale / max(self.ki, 1e-9)
        self.integral = np.clip(self.integral + error * self.dt, -limit, limit)
        action = np.zeros((len(error), self.action_dim), np.float32)
        action[:, 0] = np.clip((self.kp * error + self.ki * self.integral) / self.scale, -1.0, 1.0)
        return (action[0] if obs.ndim == 1 else action), state


def make(env: Any, kp: float = DEFAULT_KP, ki: float = DEFAULT_KI) -> PIForceResidual:
    """The factory of a ``kind: policy`` entry: ``factory(env, **policy_kwargs)``."""
    return PIForceResidual(env, kp, ki)
