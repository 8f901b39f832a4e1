"""The two contact models as data for the core: physics, sensors, geometry, actuators.

A ``ContactModel`` says what a task and the batched core need to know of a model beyond its
MJCF: which physics slot to build, the nominal rig an inner controller may know
(``RigSpec``), how measurements become observations, the starting pose, which masses set the
derived parameters, and the actuator limits that the compiled torque map applies
(``torque_constants``: the rig maps a tip force to joint torques with ``tau = J(q_measured)^T f``
and clips each joint to its peak torque; the 1-DOF actuator clips at ±500 N).
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from fsmm_gym.control.controller import RigSpec
from fsmm_gym.sim.kinematics import PlanarArm
from fsmm_gym.control.observation import ObservationLayout
from fsmm_gym.sim.physics import Contact1DPhysics, ContactPhysics, RigPhysics
from fsmm_gym.tasks.randomization import ParameterSpace
from fsmm_gym.sim.rig import CONTACT_JOINT_ANGLES_RAD, LAB_ARM, SensorSpec

ACTUATOR_LIMIT_N = 500.0  # the 1-DOF model's force actuator


class ContactModel(ABC):
    """What the core needs of one model (``RigModel``, ``OneDofModel``)."""

    physics_type: type[ContactPhysics]
    randomization_file: str
    task_dim: int
    sensor_spec = SensorSpec()

    @property
    def kind(self) -> int:
        return self.physics_type.kind

    @property
    @abstractmethod
    def encoder_resolutions(self) -> tuple[float, ...]:
        """Encoder resolution per joint (rad or m)."""

    @abstractmethod
    def layout(self) -> ObservationLayout:
        """How measurements become observation vectors."""

    @abstractmethod
    def rig_spec(self, space: ParameterSpace, control_dt_s: float, agent_dt_s: float,
                 max_command_force: float) -> RigSpec:
        """What an inner controller may know of the nominal rig."""

    @abstractmethod
    def initial_arm_positions(self, gap_m: float) -> tuple[float, ...]:
        """Joint positions with the tip ``gap_m`` before the nominal wall."""

    @abstractmethod
    def carried_mass(self, base_mass: float) -> float:
        """Mass on the base springs, kg (sets base_stiffness from the base frequency)."""

    @abstractmethod
    def wall_reference_mass(self, space: ParameterSpace) -> float:
        """Mass the wall sees at the nominal contact (sets wall_damping from its ratio), kg."""

    @abstractmethod
    def torque_constants(self) -> np.ndarray:
        """Constants of the compiled torque map (see the module docstring)."""


class RigModel(ContactModel):
    """The 2-DOF lab rig of report Table 4.1 on a 2-axis flexible platform."""

    physics_type = RigPhysics
    randomization_file = "fsmm_contact_v0.yaml"
    task_dim = 2
    arm = PlanarArm(LAB_ARM)

    @property
    def encoder_resolutions(self) -> tuple[float, ...]:
        return LAB_ARM.encoder_resolutions_rad

    def layout(self) -> ObservationLayout:
        return ObservationLayout(2, 2, CONTACT_JOINT_ANGLES_RAD, 0.05, 0.5)

    def rig_spec(self, space, control_dt_s, agent_dt_s, max_command_force) -> RigSpec:
        tip_mass = float(self.arm.task_space_inertia(*CONTACT_JOINT_ANGLES_RAD)[0, 0])
        contact = self.arm.tip_position(*CONTACT_JOINT_ANGLES_RAD)
        return RigSpec("2dof", control_dt_s, 2, tip_mass, RigPhysics.nominal_wall_x, contact, self.layout(),
                       agent_dt_s, max_command_force, self.arm)

    def initial_arm_positions(self, gap_m: float) -> tuple[float, ...]:
        x, y = self.arm.tip_position(*CONTACT_JOINT_ANGLES_RAD)
        return self.arm.inverse_kinematics(x - gap_m, y)

    def carried_mass(self, base_mass: float) -> float:
        return base_mass + LAB_ARM.total_mass_kg

    def wall_reference_mass(self, space: ParameterSpace) -> float:
        # on the frictionless wall the tip is free along Y: 1 / (J M^-1 J^T)_xx, about 3.85 kg
        inverse = np.linalg.inv(self.arm.task_space_inertia(*CONTACT_JOINT_ANGLES_RAD))
        return float(1.0 / inverse[0, 0])

    def torque_constants(self) -> np.ndarray:
        return np.array([self.arm.l1, self.arm.l2, *LAB_ARM.torque_limits_nm])


class OneDofModel(ContactModel):
    """The 1-DOF contact model of report Fig 3.2."""

    physics_type = Contact1DPhysics
    randomization_file = "fsmm_contact_1d_v0.yaml"
    task_dim = 1

    @property
    def encoder_resolutions(self) -> tuple[float, ...]:
        return (self.sensor_spec.linear_encoder_resolution_m,)

    def layout(self) -> ObservationLayout:
        return ObservationLayout(1, 1, (0.0,), 0.01, 0.1)

    def rig_spec(self, space, control_dt_s, agent_dt_s, max_command_force) -> RigSpec:
        wall = Contact1DPhysics.nominal_wall_x
        return RigSpec("1d", control_dt_s, 1, space.ranges["ee_mass"].nominal, wall, (wall,), self.layout(),
                       agent_dt_s, max_command_force)

    def initial_arm_positions(self, gap_m: float) -> tuple[float, ...]:
        return (-gap_m,)

    def carried_mass(self, base_mass: float) -> float:
        return base_mass  # the end-effector rides on a force actuator, not on the springs

    def wall_reference_mass(self, space: ParameterSpace) -> float:
        return space.ranges["ee_mass"].nominal  # the wall sees the end-effector alone

    def torque_constants(self) -> np.ndarray:
        return np.array([ACTUATOR_LIMIT_N])

