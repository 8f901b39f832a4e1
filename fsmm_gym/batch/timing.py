"""The batched core's clocks: agent steps, control ticks and physics steps, nested and validated.

``Timing`` is one of the option groups every env face takes as kwargs (``fsmm_gym.envs.base``);
the core (``fsmm_gym.batch.core``) sizes its per-step buffers from it.
"""

from __future__ import annotations

from dataclasses import dataclass

from fsmm_gym.errors import InvalidParameterError, require_positive_number

MAX_TICKS_PER_STEP = 100_000  # control ticks in one agent step (bounds memory and time per call)
MAX_SUBSTEPS = 1_000  # physics steps per control tick
MAX_PHYSICS_STEPS_PER_STEP = 100_000  # physics steps per agent step (the defaults: 20)


@dataclass(frozen=True)
class Timing:
    """Rates of the three nested loops, validated: agent step ⊇ control ticks ⊇ physics steps.

    Attributes:
        agent_frequency_hz: Agent steps per second (the action is held over a step).
        control_frequency_hz: Control ticks per second (the inner law and sensors, zero-order hold);
            an integer multiple of the agent rate.
        physics_timestep_s: MuJoCo's timestep, s (<= 0.0005 s, the timestep-convergence test's bound);
            it divides the control period.
    """

    agent_frequency_hz: float = 100.0
    control_frequency_hz: float = 1000.0
    physics_timestep_s: float = 0.0005

    def __post_init__(self) -> None:
        for name in ("agent_frequency_hz", "control_frequency_hz", "physics_timestep_s"):
            require_positive_number(name, getattr(self, name))
        ticks = self.control_frequency_hz / self.agent_frequency_hz
        if not (abs(ticks - round(ticks)) < 1e-9 and 1 <= ticks <= MAX_TICKS_PER_STEP):
            raise InvalidParameterError("agent_frequency_hz", self.agent_frequency_hz,
                                        f"control_frequency_hz={self.control_frequency_hz} must be an integer "
                                        f"multiple of it, at most {MAX_TICKS_PER_STEP} times")
        if self.physics_timestep_s > 0.0005:
            raise InvalidParameterError("physics_timestep_s", self.physics_timestep_s,
                                        "must be <= 0.0005 s (timestep convergence)")
        substeps = 1.0 / (self.control_frequency_hz * self.physics_timestep_s)
        if not (abs(substeps - round(substeps)) < 1e-6 and 1 <= substeps <= MAX_SUBSTEPS):
            raise InvalidParameterError("physics_timestep_s", self.physics_timestep_s,
                                        f"must divide the control period 1/{self.control_frequency_hz} s into "
                                        f"at most {MAX_SUBSTEPS} steps")
        if round(ticks) * round(substeps) > MAX_PHYSICS_STEPS_PER_STEP:
            raise InvalidParameterError("agent_frequency_hz", self.agent_frequency_hz,
                                        f"gives {round(ticks) * round(substeps)} physics steps per agent step with "
                                        f"physics_timestep_s={self.physics_timestep_s}; at most "
                                        f"{MAX_PHYSICS_STEPS_PER_STEP} (about 0.2 s of computing per step)")

    @property
    def ticks_per_step(self) -> int:
        return int(round(self.control_frequency_hz / self.agent_frequency_hz))

    @property
    def substeps(self) -> int:
        return int(round(1.0 / (self.control_frequency_hz * self.physics_timestep_s)))

    @property
    def control_dt(self) -> float:
        return 1.0 / self.control_frequency_hz

    @property
    def agent_dt(self) -> float:
        return self.ticks_per_step * self.control_dt
