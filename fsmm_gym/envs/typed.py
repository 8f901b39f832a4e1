"""The ``gym.make`` kwargs of the contact envs as one typed, explicit signature.

``FSMMContactEnv.__init__`` takes ``**kwargs`` and ``make_core`` checks them; this class spells
them out with their types and defaults so that ``help()``, ``inspect.signature`` and editors
show them. Every value is forwarded unchanged, so behaviour is that of ``make_core``; a kwarg
not listed here still reaches it and is refused there with ``UnknownParameterError``.
``tests/test_docs.py`` holds these defaults equal to ``make_core``'s.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from fsmm_gym.envs.base import FSMMContactEnv
from fsmm_gym.sim.rendering import DEFAULT_SIZE
from fsmm_gym.tasks.force_step import COST_ACCEL_LIMIT_M_S2, COST_FORCE_LIMIT_N, ContactTask


class TypedContactEnv(FSMMContactEnv):
    """``FSMMContactEnv`` with its kwargs as explicit keyword parameters (see the env docstrings)."""

    def __init__(self, *, agent_frequency_hz: float = 100.0, control_frequency_hz: float = 1000.0,
                 physics_timestep_s: float = 0.0005, force_step_time_s: float = 1.0, randomize: bool = True,
                 randomization: Mapping[str, Mapping[str, Any]] | None = None, sensor_noise: bool = True,
                 privileged_observation: bool = False, controller: Any = None, residual_scale: float = 20.0,
                 max_command_force: float = 100.0, force_weight: float = 1.0, vibration_weight: float = 1.0,
                 effort_weight: float = 0.01, contact_loss_weight: float = 1.0, contact_grace_s: float = 0.5,
                 initial_gap_m: float = 1e-3, cost_force_limit_n: float = COST_FORCE_LIMIT_N,
                 cost_accel_limit_m_s2: float = COST_ACCEL_LIMIT_M_S2, residual_lowpass_hz: float | None = None,
                 force_error_integral_observation: bool = False, action_mode: str = "residual",
                 impedance_bounds: Mapping[str, Any] | None = None, residual_entry: str = "after_law",
                 residual_energy_tank_j: float | None = None, task: Callable[..., ContactTask] | None = None,
                 record_trace: bool = False, render_mode: str | None = None, width: int = DEFAULT_SIZE,
                 height: int = DEFAULT_SIZE, camera_name: str | None = None, **unknown: Any) -> None:
        super().__init__(
            agent_frequency_hz=agent_frequency_hz, control_frequency_hz=control_frequency_hz,
            physics_timestep_s=physics_timestep_s, force_step_time_s=force_step_time_s, randomize=randomize,
            randomization=randomization, sensor_noise=sensor_noise, privileged_observation=privileged_observation,
            controller=controller, residual_scale=residual_scale, max_command_force=max_command_force,
            force_weight=force_weight, vibration_weight=vibration_weight, effort_weight=effort_weight,
            contact_loss_weight=contact_loss_weight, contact_grace_s=contact_grace_s, initial_gap_m=initial_gap_m,
            cost_force_limit_n=cost_force_limit_n, cost_accel_limit_m_s2=cost_accel_limit_m_s2,
            residual_lowpass_hz=residual_lowpass_hz, force_error_integral_observation=force_error_integral_observation,
            action_mode=action_mode, impedance_bounds=impedance_bounds, residual_entry=residual_entry,
            residual_energy_tank_j=residual_energy_tank_j, task=task, record_trace=record_trace,
            render_mode=render_mode, width=width, height=height, camera_name=camera_name, **unknown)
