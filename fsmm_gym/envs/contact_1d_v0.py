"""FSMMContact1D-v0: the 1-DOF contact model of report Fig 3.2."""

from __future__ import annotations

from fsmm_gym.envs.docstring import COMMON_SECTIONS
from fsmm_gym.envs.typed import TypedContactEnv
from fsmm_gym.envs.vector import FSMMContactVectorEnv
from fsmm_gym.tasks.models import OneDofModel


class FSMMContact1DEnv(TypedContactEnv):
    __doc__ = """An end-effector mass on a prismatic force actuator, on a base held by a spring and damper.

    The actuator's reaction acts on the base (eq. 3.16); the encoder measures the
    end-effector relative to the base (eq. 3.17); the wall (normal -X) is fixed in the world.
    Nominal parameters are the report's example (Figs 3.7-3.16): m = 10 kg, m_b = 15 kg,
    k_b = 37500 N/m, b_b = 150 N·s/m.

    ## Action Space
    ``Box(-1, 1, (1,))``: a force along +X on the end-effector (into the wall). Without a
    controller it is scaled by ``max_command_force`` (N); with ``controller=`` it is a residual
    scaled by ``residual_scale`` (N) and added to the controller's command (with
    ``action_mode="variable_impedance"``: ``Box(-1, 1, (2,))``, the law's damping and stiffness,
    see below). The actuator saturates at ±500 N.

    ## Observation Space
    ``Box(-inf, inf, (5,))``: encoder position (m, from the nominal contact, / 0.01 m),
    encoder velocity (/ 0.1 m/s), F/T force X (/ 50 N), base acceleration X (/ 1.7 g), target
    force (/ 50 N); then, in this order and only where enabled: 5 true parameters
    (``privileged_observation=True``, ``fsmm_gym.control.observation``), the applied impedance (2, the
    variable-impedance mode) or the energy-tank level (1), the integrated force error (1).
    """ + COMMON_SECTIONS

    contact_model = OneDofModel()


class FSMMContact1DVectorEnv(FSMMContactVectorEnv):
    """``num_envs`` episodes of ``FSMMContact1D-v0`` in one batched core (``fsmm_gym.envs.vector``)."""

    env_class = FSMMContact1DEnv
