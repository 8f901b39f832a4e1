"""Logic shared by the FSMM contact envs; each versioned env file sets the model."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from fsmm_gym.controller import Controller, Measurement, RigSpec
from fsmm_gym.errors import ControllerMismatchError, InvalidActionError, InvalidParameterError
from fsmm_gym.observation import PRIVILEGED_SIZE, ObservationLayout, privileged_features
from fsmm_gym.parameters import DERIVED_FROM, resolve_derived, validate_options
from fsmm_gym.physics import ContactPhysics, PhysicsParameters
from fsmm_gym.randomization import ParameterSpace
from fsmm_gym.rig import SensorSpec
from fsmm_gym.sensors import SensorSuite

VIBRATION_REFERENCE_M_S2 = 1.0  # base acceleration that costs as much as a 100% force error
REWARD_TERMS = ("reward_force_tracking", "reward_vibration", "reward_residual_effort", "reward_contact_loss")


def require(name: str, value: Any, ok: bool, reason: str) -> None:
    """Raise InvalidParameterError(name, value, reason) unless ``ok``."""
    if not ok:
        raise InvalidParameterError(name, value, reason)


def _finite_positive(name: str, value: float) -> float:
    require(name, value, isinstance(value, (int, float)) and math.isfinite(value) and value > 0, "must be a finite number > 0")
    return float(value)


class FSMMContactEnv(gym.Env, ABC):
    """Base class; see ``FSMMContact1DEnv`` / ``FSMMContactRigEnv`` for the documented envs."""

    metadata = {"render_modes": []}
    randomization_file = ""
    sensor_spec = SensorSpec()

    # -- model hooks (set by the versioned env classes) ----------------------------
    @abstractmethod
    def _make_physics(self, timestep_s: float) -> ContactPhysics:
        """The model's physics at the given timestep."""

    @abstractmethod
    def _make_rig_spec(self) -> RigSpec:
        """What an inner controller may know of the nominal rig."""

    @abstractmethod
    def _observation_layout(self) -> ObservationLayout:
        """How measurements become observation vectors."""

    @abstractmethod
    def _initial_arm_positions(self, gap_m: float) -> tuple[float, ...]:
        """Joint positions with the tip ``gap_m`` before the nominal wall."""

    @abstractmethod
    def _carried_mass(self, base_mass: float) -> float:
        """Mass on the base springs, kg (sets base_stiffness from the base frequency)."""

    @abstractmethod
    def _wall_reference_mass(self) -> float:
        """Mass the wall sees at the nominal contact (sets wall_damping from its ratio), kg."""

    @abstractmethod
    def _joint_torques(self, force: list[float], q: tuple[float, ...]) -> tuple[tuple[float, ...], bool]:
        """Actuator commands for a tip force (N) at measured joints q, and whether they saturate."""

    # -- construction ---------------------------------------------------------------
    def __init__(
        self,
        *,
        agent_frequency_hz: float = 100.0,
        control_frequency_hz: float = 1000.0,
        physics_timestep_s: float = 0.0005,
        force_step_time_s: float = 1.0,
        randomize: bool = True,
        randomization: dict[str, dict[str, Any]] | None = None,
        sensor_noise: bool = True,
        privileged_observation: bool = False,
        controller: Controller | None = None,
        residual_scale: float = 20.0,
        max_command_force: float = 100.0,
        force_weight: float = 1.0,
        vibration_weight: float = 1.0,
        effort_weight: float = 0.01,
        contact_loss_weight: float = 1.0,
        contact_grace_s: float = 0.5,
        initial_gap_m: float = 1e-3,
        record_trace: bool = False,
        render_mode: str | None = None,
    ) -> None:
        require("render_mode", render_mode, render_mode is None, "this env has no render modes")
        agent_hz = _finite_positive("agent_frequency_hz", agent_frequency_hz)
        control_hz = _finite_positive("control_frequency_hz", control_frequency_hz)
        dt = _finite_positive("physics_timestep_s", physics_timestep_s)
        ticks = control_hz / agent_hz
        require("agent_frequency_hz", agent_frequency_hz, abs(ticks - round(ticks)) < 1e-9 and ticks >= 1,
                f"control_frequency_hz={control_frequency_hz} must be an integer multiple of it")
        substeps = 1.0 / (control_hz * dt)
        require("physics_timestep_s", physics_timestep_s, abs(substeps - round(substeps)) < 1e-6 and substeps >= 1,
                f"must divide the control period 1/{control_frequency_hz} s")
        require("physics_timestep_s", physics_timestep_s, dt <= 0.0005, "must be <= 0.0005 s (timestep convergence)")
        for name, value in (("force_weight", force_weight), ("vibration_weight", vibration_weight),
                            ("effort_weight", effort_weight), ("contact_loss_weight", contact_loss_weight),
                            ("contact_grace_s", contact_grace_s), ("force_step_time_s", force_step_time_s)):
            require(name, value, isinstance(value, (int, float)) and math.isfinite(value) and value >= 0, "must be finite and >= 0")
        require("initial_gap_m", initial_gap_m, 0.0 <= initial_gap_m <= 0.01, "must lie in [0, 0.01] m")
        self.max_command_force = _finite_positive("max_command_force", max_command_force)
        self.residual_scale = _finite_positive("residual_scale", residual_scale)
        self.ticks_per_step = int(round(ticks))
        self.substeps = int(round(substeps))
        self.control_dt = 1.0 / control_hz
        self.dt = self.ticks_per_step * self.control_dt  # agent step, s
        self.force_step_time_s = float(force_step_time_s)
        self.randomize = bool(randomize)
        self.space = ParameterSpace.shipped(self.randomization_file, randomization)
        self.weights = (float(force_weight), float(vibration_weight), float(effort_weight), float(contact_loss_weight))
        self.contact_grace_s = float(contact_grace_s)
        self.initial_gap_m = float(initial_gap_m)
        self.record_trace = bool(record_trace)
        self.privileged_observation = bool(privileged_observation)
        self.render_mode = render_mode

        self.physics = self._make_physics(dt)
        self.layout = self._observation_layout()
        self.rig_spec = self._make_rig_spec()
        self.sensors = SensorSuite(self.sensor_spec, self._encoder_resolutions, self.rig_spec.task_dim,
                                   self.control_dt, enabled=bool(sensor_noise))
        self.controller = controller
        if controller is not None:
            if not isinstance(controller, Controller):
                raise ControllerMismatchError(
                    f"controller {type(controller).__name__} lacks bind/reset/command of fsmm_gym.controller.Controller")
            controller.bind(self.rig_spec)
        self._action_scale = self.residual_scale if controller is not None else self.max_command_force
        self.allowed_options = set(self.space.ranges) | set(DERIVED_FROM)

        d = self.rig_spec.task_dim
        self.action_space = spaces.Box(-1.0, 1.0, shape=(d,), dtype=np.float32)
        size = self.layout.size + (PRIVILEGED_SIZE if self.privileged_observation else 0)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float32)
        self.params: dict[str, float] = {}
        self._measurement: Measurement | None = None
        self._obs = np.zeros(size, dtype=np.float32)
        self._tick = 0

    # -- episode --------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        pinned = validate_options(dict(options or {}), self.allowed_options)
        values = self.space.draw(self.np_random, self.randomize, pinned)
        carried = self._carried_mass(values["base_mass"])
        self.params = resolve_derived(values, pinned, self._wall_reference_mass(), carried)
        p = self.params
        self.physics.set_parameters(PhysicsParameters(
            wall_stiffness=p["wall_stiffness"], wall_damping=p["wall_damping"],
            wall_position_offset=p["wall_position_offset"], base_mass=p["base_mass"],
            base_stiffness=p["base_stiffness"], base_damping=p["base_damping"], ee_mass=p.get("ee_mass")))
        self.physics.reset(self._initial_arm_positions(self.initial_gap_m))
        self.sensors.set_noise_scale(p["sensor_noise_scale"])
        self.sensors.reset()
        if self.controller is not None:
            self.controller.reset()
        self._tick = 0
        self._privileged = (privileged_features(p, self.space.ranges["base_mass"].nominal)
                            if self.privileged_observation else None)
        self._measurement = self._measure(self._noise_block(1)[0])
        self._obs = self.layout.encode(self._measurement, self._privileged)
        info = {"params": dict(p), "time_s": 0.0, "target_force": self._target_force(0.0)}
        return self._obs.copy(), info

    def _target_force(self, t: float) -> float:
        return self.params["preload_force"] if t < self.force_step_time_s else self.params["target_force"]

    def _noise_block(self, n: int) -> list[list[float] | None]:
        if not self.sensors.enabled:
            return [None] * n
        return self.np_random.standard_normal((n, self.sensors.n_noise_channels)).tolist()

    def _measure(self, noise: list[float] | None, accel: tuple[float, ...] | None = None) -> Measurement:
        ph = self.physics
        return self.sensors.measure(ph.arm_positions(), ph.contact_force_vector(),
                                    ph.base_acceleration() if accel is None else accel,
                                    self._target_force(self._tick * self.control_dt), noise)

    def step(self, action):
        a = np.asarray(action, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise InvalidActionError(f"action has shape {a.shape}, expected {self.action_space.shape}")
        if not np.all(np.isfinite(a)):
            raise InvalidActionError(f"action {a.tolist()} contains NaN or inf")
        n_clipped = int(np.count_nonzero(np.abs(a) > 1.0))
        a = np.clip(a, -1.0, 1.0)
        push = (a * self._action_scale).tolist()
        ph, ctrl = self.physics, self.controller
        noise = self._noise_block(self.ticks_per_step)
        a_ref2 = VIBRATION_REFERENCE_M_S2**2
        force_cost = vib_cost = lost = 0.0
        saturated = ticks = 0
        trace = ({"contact_force": [], "base_acceleration": [], "target_force": [], "actuator_saturated": []}
                 if self.record_trace else None)
        m = self._measurement
        grace_tick = self.contact_grace_s / self.control_dt
        for k in range(self.ticks_per_step):
            if ctrl is not None:
                push_k = [c + r for c, r in zip(ctrl.command(m), push)]
            else:
                push_k = push
            torques, sat = self._joint_torques(push_k, m.joint_positions)
            ph.step(torques, self.substeps)
            self._tick += 1
            ticks += 1
            saturated += sat
            if ph.diverged:
                break
            force = ph.contact_force
            target = self._target_force(self._tick * self.control_dt)
            err = (force - target) / target
            force_cost += min(err * err, 1.0)
            acc = ph.base_acceleration()
            vib_cost += min(sum([x * x for x in acc]) / a_ref2, 1.0)
            if force <= 0.0 and self._tick > grace_tick:
                lost += 1.0
            if trace is not None:
                trace["contact_force"].append(force)
                trace["base_acceleration"].append(acc)
                trace["target_force"].append(target)
                trace["actuator_saturated"].append(sat)
            m = self._measure(noise[k], acc)
        diverged = ph.diverged
        if not diverged:
            self._measurement = m
            self._obs = self.layout.encode(m, self._privileged)
        reward, info = self._get_rew(force_cost / ticks, vib_cost / ticks, float(np.mean(a * a)), lost / ticks, diverged)
        info.update(self._step_info(diverged, n_clipped, saturated / ticks))
        if trace is not None:
            info["trace"] = trace
        return self._obs.copy(), reward, diverged, False, info

    def _get_rew(self, force_cost: float, vib_cost: float, effort: float, lost: float, diverged: bool):
        w_f, w_v, w_e, w_c = self.weights
        if diverged:  # the worst value of every per-tick cost
            force_cost, vib_cost, lost = 1.0, 1.0, 1.0
        terms = (-w_f * force_cost, -w_v * vib_cost, -w_e * effort, -w_c * lost)
        info = dict(zip(REWARD_TERMS, terms))
        return float(sum(terms)), info

    def _step_info(self, diverged: bool, n_clipped: int, saturation: float) -> dict[str, Any]:
        ph, m = self.physics, self._measurement
        t = self._tick * self.control_dt
        return {
            "time_s": t,
            "target_force": self._target_force(t),
            "contact_force": float(ph.contact_force),
            "measured_force": -m.force[0],
            "penetration": float(ph.penetration),
            "base_acceleration": ph.base_acceleration(),
            "in_contact": bool(ph.in_contact),
            "diverged": diverged,
            "action_clipped": n_clipped,
            "actuator_saturation_fraction": saturation,
        }
