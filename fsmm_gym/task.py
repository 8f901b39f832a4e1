"""The contact task, apart from the physics (as in dm_control): parameters, target, reward, end.

``ContactTask`` owns what an episode *asks*: the parameter space it draws from at every reset
(``configs/randomization``), the target-force profile, the command disturbance (none), the
reward terms and the termination rule. The batched core (``fsmm_gym.core``) owns how the
model *answers*; it evaluates the task on arrays of ``B`` episodes at once. A new task (a
force ramp, a kick, a moving target) is a subclass that overrides ``target_forces`` or
``command_disturbance``, not an edit of the env.

Reward of an agent step (the sum of four terms, each averaged over the step's control ticks):
``-force_weight · mean(min(((F - F*)/F*)², 1))``, ``-vibration_weight · mean(min(|a_b|²/(1 m/s²)², 1))``,
``-effort_weight · mean(action²)``, ``-contact_loss_weight · (fraction of ticks out of contact
after contact_grace_s)``; a diverged step takes the worst value (1) of every per-tick cost.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from fsmm_gym.models import ContactModel
from fsmm_gym.observation import privileged_features
from fsmm_gym.parameters import DERIVED_FROM, resolve_derived, validate_options
from fsmm_gym.physics import PhysicsParameters
from fsmm_gym.randomization import ParameterSpace

VIBRATION_REFERENCE_M_S2 = 1.0  # base acceleration that costs as much as a 100% force error
REWARD_TERMS = ("reward_force_tracking", "reward_vibration", "reward_residual_effort", "reward_contact_loss")


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the four reward terms (each >= 0)."""

    force: float = 1.0
    vibration: float = 1.0
    effort: float = 0.01
    contact_loss: float = 1.0


class ContactTask:
    """Press on the wall; the target steps from ``preload_force`` to ``target_force`` at ``force_step_time_s``.

    Args:
        model: The contact model (for its parameter file and the masses of derived parameters).
        randomize: Draw parameters at reset (else the nominal values).
        randomization: Overrides of the model's randomization entries.
        force_step_time_s: Time of the target step, s.
        weights: Reward weights.
        contact_grace_s: Time after reset before losing contact costs, s.
        initial_gap_m: Gap between the tip and the nominal wall at reset, m.
    """

    def __init__(self, model: ContactModel, *, randomize: bool = True,
                 randomization: Mapping[str, Mapping[str, Any]] | None = None, force_step_time_s: float = 1.0,
                 weights: RewardWeights = RewardWeights(), contact_grace_s: float = 0.5,
                 initial_gap_m: float = 1e-3) -> None:
        self.model = model
        self.space = ParameterSpace.shipped(model.randomization_file, randomization)
        self.randomize = bool(randomize)
        self.force_step_time_s = float(force_step_time_s)
        self.weights = weights
        self.contact_grace_s = float(contact_grace_s)
        self.initial_gap_m = float(initial_gap_m)
        self.allowed_options = set(self.space.ranges) | set(DERIVED_FROM)

    # -- reset ------------------------------------------------------------------------------
    def episode_parameters(self, rng: np.random.Generator, options: Mapping[str, Any] | None) -> dict[str, float]:
        """Every parameter of one episode: drawn from ``rng`` (or nominal), pinned by ``options``."""
        pinned = validate_options(dict(options or {}), self.allowed_options)
        values = self.space.draw(rng, self.randomize, pinned)
        carried = self.model.carried_mass(values["base_mass"])
        return resolve_derived(values, pinned, self.model.wall_reference_mass(self.space), carried)

    @staticmethod
    def physics_parameters(p: Mapping[str, float]) -> PhysicsParameters:
        return PhysicsParameters(
            wall_stiffness=p["wall_stiffness"], wall_damping=p["wall_damping"],
            wall_position_offset=p["wall_position_offset"], base_mass=p["base_mass"],
            base_stiffness=p["base_stiffness"], base_damping=p["base_damping"], ee_mass=p.get("ee_mass"))

    def initial_arm_positions(self) -> tuple[float, ...]:
        return self.model.initial_arm_positions(self.initial_gap_m)

    def privileged(self, p: Mapping[str, float]) -> list[float]:
        """The privileged observation block of an episode (``fsmm_gym.observation``)."""
        return privileged_features(p, self.space.ranges["base_mass"].nominal)

    # -- during an episode --------------------------------------------------------------------
    def target_forces(self, profile: np.ndarray, times_s: np.ndarray) -> np.ndarray:
        """Target normal force (N) at ``times_s`` (B, T) for episodes with ``profile`` (B, 2)
        = (preload_force, target_force)."""
        return np.where(times_s < self.force_step_time_s, profile[:, :1], profile[:, 1:2])

    @staticmethod
    def profile(p: Mapping[str, float]) -> tuple[float, float]:
        """The per-episode numbers of the target profile."""
        return (p["preload_force"], p["target_force"])

    def command_disturbance(self, times_s: np.ndarray, task_dim: int) -> np.ndarray | None:
        """A force (N, base axes, (B, T, task_dim)) added to the inner controller's command during
        the control ticks that start at ``times_s`` (B, T); None: no disturbance."""
        return None

    def step_costs(self, force: np.ndarray, target: np.ndarray, accel: np.ndarray, ticks: np.ndarray,
                   valid: np.ndarray, control_dt_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Sums over a step's recorded ticks of the per-tick costs (force, vibration, contact loss).

        Args:
            force, target: True normal force and target after each tick, N, (B, T).
            accel: Base acceleration after each tick, m/s², (B, T, axes).
            ticks: Episode tick count after each tick, (B, T).
            valid: Which ticks were recorded (not past a divergence), (B, T).
        """
        err = (force - target) / np.where(valid, target, 1.0)
        force_cost = np.minimum(err * err, 1.0)
        vib_cost = np.minimum((accel * accel).sum(axis=-1) / VIBRATION_REFERENCE_M_S2**2, 1.0)
        lost = ((force <= 0.0) & (ticks > self.contact_grace_s / control_dt_s)).astype(np.float64)
        # sequential sums (cumsum), tick by tick as an episode runs them
        out = [np.cumsum(np.where(valid, c, 0.0), axis=1)[:, -1] for c in (force_cost, vib_cost, lost)]
        return out[0], out[1], out[2]

    def reward(self, force_cost: np.ndarray, vib_cost: np.ndarray, effort: np.ndarray, lost: np.ndarray,
               diverged: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """Reward and its terms, per episode, from per-tick mean costs of one step."""
        w = self.weights
        worst = np.ones_like(force_cost)
        force_cost, vib_cost, lost = (np.where(diverged, worst, c) for c in (force_cost, vib_cost, lost))
        terms = (-w.force * force_cost, -w.vibration * vib_cost, -w.effort * effort, -w.contact_loss * lost)
        return terms[0] + terms[1] + terms[2] + terms[3], dict(zip(REWARD_TERMS, terms))

    @staticmethod
    def terminated(diverged: np.ndarray) -> np.ndarray:
        """An episode ends when its simulation diverges (the time limit truncates it)."""
        return diverged.copy()
