"""FSMMContact-v0: the 2-DOF lab rig of report Table 4.1 against a wall."""

from __future__ import annotations

from fsmm_gym.envs.docstring import COMMON_SECTIONS
from fsmm_gym.envs.typed import TypedContactEnv
from fsmm_gym.envs.vector import FSMMContactVectorEnv
from fsmm_gym.tasks.models import RigModel


class FSMMContactRigEnv(TypedContactEnv):
    __doc__ = """A two-link arm on a platform that vibrates in the plane, pressing on a wall.

    Platform 11.97 kg on two horizontal springs (first mode 7 Hz nominal with the arm held
    rigid, ``k_b = (m_platform + m_arm1 + m_arm2)(2π f)²``), arms of Table 4.1 on hinges, joint
    armature and torque limits from Table A.2 (``fsmm_gym.sim.rig``), F/T sensor at the tip of arm 2,
    2-axis accelerometer under the platform, 1000-ppr encoders. The wall's surface normal is -X;
    the contact pose is q = (-45°, 90°), where the tip's task-space inertia M~ is about 8.75 kg
    along X (Y held) and the wall sees 1 / (M~^-1)_xx = 3.85 kg (tip free along the wall);
    ``wall_damping_ratio`` refers to the latter.

    ## Action Space
    ``Box(-1, 1, (2,))``: a force (X, Y) at the tip in the base axes, mapped to joint torques
    by ``tau = J(q_measured)^T f`` and clipped to the motors' peak torques (271.8, 14.05 N·m).
    Without a controller it is scaled by ``max_command_force`` (N); with ``controller=`` it is a
    residual scaled by ``residual_scale`` (N) added to the controller's command (with
    ``action_mode="variable_impedance"``: the law's damping and stiffness, see below).

    ## Observation Space
    ``Box(-inf, inf, (9,))``: encoder angles (rad, from the contact pose, / 0.05 rad), encoder
    velocities (/ 0.5 rad/s), F/T force X, Y (/ 50 N), base acceleration X, Y (/ 1.7 g), target
    force (/ 50 N); then, in this order and only where enabled: 5 true parameters
    (``privileged_observation=True``, ``fsmm_gym.control.observation``), the applied impedance (2, the
    variable-impedance mode) or the energy-tank level (1), the integrated force error (1).
    """ + COMMON_SECTIONS

    contact_model = RigModel()


class FSMMContactRigVectorEnv(FSMMContactVectorEnv):
    """``num_envs`` episodes of ``FSMMContact-v0`` in one batched core (``fsmm_gym.envs.vector``)."""

    env_class = FSMMContactRigEnv
