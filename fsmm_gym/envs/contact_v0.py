"""FSMMContact-v0: the 2-DOF lab rig of report Table 4.1 against a wall."""

from __future__ import annotations

from math import cos, sin

import numpy as np

from fsmm_gym.controller import RigSpec
from fsmm_gym.envs.base import FSMMContactEnv
from fsmm_gym.envs.docstring import COMMON_SECTIONS
from fsmm_gym.kinematics import PlanarArm
from fsmm_gym.observation import ObservationLayout
from fsmm_gym.physics import RigPhysics
from fsmm_gym.rig import CONTACT_JOINT_ANGLES_RAD, LAB_ARM

TORQUE_LIMITS_NM = LAB_ARM.torque_limits_nm


class FSMMContactRigEnv(FSMMContactEnv):
    __doc__ = """A two-link arm on a platform that vibrates in the plane, pressing on a wall.

    Platform 11.97 kg on two horizontal springs (first mode 7 Hz nominal with the arm held
    rigid, ``k_b = (m_platform + m_arm1 + m_arm2)(2π f)²``), arms of Table 4.1 on hinges, joint
    armature and torque limits from Table A.2 (``fsmm_gym.rig``), F/T sensor at the tip of arm 2,
    2-axis accelerometer under the platform, 1000-ppr encoders. The wall's surface normal is -X;
    the contact pose is q = (-45°, 90°), where the tip's task-space inertia M~ is about 8.75 kg
    along X (Y held) and the wall sees 1 / (M~^-1)_xx = 3.85 kg (tip free along the wall);
    ``wall_damping_ratio`` refers to the latter.

    ## Action Space
    ``Box(-1, 1, (2,))``: a force (X, Y) at the tip in the base axes, mapped to joint torques
    by ``tau = J(q_measured)^T f`` and clipped to the motors' peak torques (271.8, 14.05 N·m).
    Without a controller it is scaled by ``max_command_force`` (N); with ``controller=`` it is a
    residual scaled by ``residual_scale`` (N) added to the controller's command.

    ## Observation Space
    ``Box(-inf, inf, (9,))``: encoder angles (rad, from the contact pose, / 0.05 rad), encoder
    velocities (/ 0.5 rad/s), F/T force X, Y (/ 50 N), base acceleration X, Y (/ 1.7 g), target
    force (/ 50 N); ``privileged_observation=True`` appends 5 true parameters
    (``fsmm_gym.observation``).
    """ + COMMON_SECTIONS

    randomization_file = "fsmm_contact_v0.yaml"
    arm = PlanarArm(LAB_ARM)

    def _make_physics(self, timestep_s: float) -> RigPhysics:
        return RigPhysics(timestep_s)

    @property
    def _encoder_resolutions(self) -> tuple[float, ...]:
        return LAB_ARM.encoder_resolutions_rad

    def _make_rig_spec(self) -> RigSpec:
        tip_mass = float(self.arm.task_space_inertia(*CONTACT_JOINT_ANGLES_RAD)[0, 0])
        contact = self.arm.tip_position(*CONTACT_JOINT_ANGLES_RAD)
        return RigSpec("2dof", self.control_dt, 2, tip_mass, RigPhysics.nominal_wall_x, contact,
                       self._observation_layout(), self.dt, self.max_command_force, self.arm)

    def _observation_layout(self) -> ObservationLayout:
        return ObservationLayout(2, 2, CONTACT_JOINT_ANGLES_RAD, 0.05, 0.5)

    def _initial_arm_positions(self, gap_m: float) -> tuple[float, ...]:
        x, y = self.arm.tip_position(*CONTACT_JOINT_ANGLES_RAD)
        return self.arm.inverse_kinematics(x - gap_m, y)

    def _wall_reference_mass(self) -> float:
        # on the frictionless wall the tip is free along Y: 1 / (J M^-1 J^T)_xx, about 3.85 kg
        inverse = np.linalg.inv(self.arm.task_space_inertia(*CONTACT_JOINT_ANGLES_RAD))
        return float(1.0 / inverse[0, 0])

    def _carried_mass(self, base_mass: float) -> float:
        return base_mass + LAB_ARM.total_mass_kg

    def _joint_torques(self, force: list[float], q: tuple[float, ...]) -> tuple[tuple[float, ...], bool]:
        l1, l2 = self.arm.l1, self.arm.l2
        q1, q12 = q[0], q[0] + q[1]
        s12, c12 = l2 * sin(q12), l2 * cos(q12)
        fx, fy = force
        t2 = c12 * fy - s12 * fx  # tau = J^T f
        t1 = t2 + l1 * (cos(q1) * fy - sin(q1) * fx)
        lim1, lim2 = TORQUE_LIMITS_NM
        saturated = abs(t1) > lim1 or abs(t2) > lim2
        if saturated:
            t1, t2 = max(-lim1, min(lim1, t1)), max(-lim2, min(lim2, t2))
        return (t1, t2), saturated
