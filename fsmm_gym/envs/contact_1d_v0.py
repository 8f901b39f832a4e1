"""FSMMContact1D-v0: the 1-DOF contact model of report Fig 3.2."""

from __future__ import annotations

from fsmm_gym.controller import RigSpec
from fsmm_gym.envs.base import FSMMContactEnv
from fsmm_gym.envs.docstring import COMMON_SECTIONS
from fsmm_gym.observation import ObservationLayout
from fsmm_gym.physics import Contact1DPhysics

ACTUATOR_LIMIT_N = 500.0


class FSMMContact1DEnv(FSMMContactEnv):
    __doc__ = """An end-effector mass on a prismatic force actuator, on a base held by a spring and damper.

    The actuator's reaction acts on the base (eq. 3.16); the encoder measures the
    end-effector relative to the base (eq. 3.17); the wall (normal -X) is fixed in the world.
    Nominal parameters are the report's example (Figs 3.7-3.16): m = 10 kg, m_b = 15 kg,
    k_b = 37500 N/m, b_b = 150 N·s/m.

    ## Action Space
    ``Box(-1, 1, (1,))``: a force along +X on the end-effector (into the wall). Without a
    controller it is scaled by ``max_command_force`` (N); with ``controller=`` it is a residual
    scaled by ``residual_scale`` (N) and added to the controller's command. The actuator
    saturates at ±500 N.

    ## Observation Space
    ``Box(-inf, inf, (5,))``: encoder position (m, from the nominal contact, / 0.01 m),
    encoder velocity (/ 0.1 m/s), F/T force X (/ 50 N), base acceleration X (/ 1.7 g), target
    force (/ 50 N); ``privileged_observation=True`` appends 5 true parameters
    (``fsmm_gym.observation``).
    """ + COMMON_SECTIONS

    randomization_file = "fsmm_contact_1d_v0.yaml"

    def _make_physics(self, timestep_s: float) -> Contact1DPhysics:
        return Contact1DPhysics(timestep_s)

    @property
    def _encoder_resolutions(self) -> tuple[float, ...]:
        return (self.sensor_spec.linear_encoder_resolution_m,)

    def _make_rig_spec(self) -> RigSpec:
        wall = Contact1DPhysics.nominal_wall_x
        return RigSpec("1d", self.control_dt, 1, self.space.ranges["ee_mass"].nominal, wall, (wall,),
                       self._observation_layout(), self.dt, self.max_command_force)

    def _observation_layout(self) -> ObservationLayout:
        return ObservationLayout(1, 1, (0.0,), 0.01, 0.1)

    def _initial_arm_positions(self, gap_m: float) -> tuple[float, ...]:
        return (-gap_m,)

    def _wall_reference_mass(self) -> float:
        return self.space.ranges["ee_mass"].nominal  # the wall sees the end-effector alone

    def _carried_mass(self, base_mass: float) -> float:
        return base_mass  # the end-effector rides on a force actuator, not on the springs

    def _joint_torques(self, force: list[float], q: tuple[float, ...]) -> tuple[tuple[float, ...], bool]:
        f = force[0]
        if abs(f) > ACTUATOR_LIMIT_N:
            return (ACTUATOR_LIMIT_N if f > 0 else -ACTUATOR_LIMIT_N,), True
        return (f,), False
