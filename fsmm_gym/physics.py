"""The simulation layer: the only code that touches ``mujoco.MjData``.

The wall is a unilateral spring-damper in SI units, applied each physics step from
the current state (MuJoCo's soft contacts do not give a wall of ``k`` N/m, see
NOTES.md). With penetration ``d = x_tip - x_wall`` (the wall's surface normal is -X)
the normal force is ``F = max(0, k_w d + b_w d')`` for ``d > 0`` and zero otherwise,
and it acts on the tip along -X (frictionless wall).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from importlib import resources
from math import cos, sin

import mujoco
import numpy as np

from fsmm_gym.kinematics import PlanarArm
from fsmm_gym.rig import CONTACT_JOINT_ANGLES_RAD, LAB_ARM

# A state faster than this (m/s or rad/s) is treated as a diverged simulation.
RUNAWAY_VELOCITY = 50.0
# The wall spring-damper is integrated explicitly (semi-implicit Euler): a mass m on it is
# stable only while (w h)^2 + 2 (b/m) h < 4, w^2 = k/m, h the physics timestep.
EXPLICIT_STABILITY_LIMIT = 4.0


@dataclass(frozen=True)
class PhysicsParameters:
    """What the physics needs for one episode (SI units)."""

    wall_stiffness: float  # N/m
    wall_damping: float  # N·s/m
    wall_position_offset: float  # m, along +X from the nominal wall
    base_mass: float  # kg (platform only)
    base_stiffness: float  # N/m, per horizontal axis
    base_damping: float  # N·s/m, per horizontal axis
    ee_mass: float | None = None  # kg, 1-DOF model only


def load_model(asset: str, timestep_s: float) -> mujoco.MjModel:
    """Compile ``fsmm_gym/assets/<asset>`` with the given physics timestep."""
    xml = resources.files("fsmm_gym").joinpath("assets", asset).read_text()
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.timestep = timestep_s
    return model


class ContactPhysics(ABC):
    """Common part of the 1-DOF and 2-DOF models: parameters, stepping, readouts."""

    asset: str = ""
    base_joints: tuple[str, ...] = ()
    arm_joints: tuple[str, ...] = ()
    nominal_wall_x: float = 0.0  # m, tip X at the nominal contact configuration

    def __init__(self, timestep_s: float = 0.0005) -> None:
        self.model = load_model(self.asset, timestep_s)
        self.data = mujoco.MjData(self.model)
        self._cache_views()
        self.wall_x = self.nominal_wall_x
        self._k_wall = 0.0
        self._b_wall = 0.0
        self._wall_integrable = True
        self.wall_stability_index = 0.0  # (w h)^2 + 2 (b/m) h of the wall at reset
        self.contact_force = 0.0  # N, normal force at the current state
        self.penetration = 0.0  # m, x_tip - x_wall at the current state
        self.diverged = False

    _base_body_name = "base"
    _views = ("_qpos", "_qvel", "_qacc", "_qfrc", "_ctrl", "_bad_qacc")

    def _cache_views(self) -> None:
        m, d = self.model, self.data
        self._base_dofs = [int(m.joint(n).dofadr[0]) for n in self.base_joints]
        self._arm_dofs = [int(m.joint(n).dofadr[0]) for n in self.arm_joints]
        self._base_body = m.body(self._base_body_name).id
        self._wall_body = m.body("wall").id
        self._qpos, self._qvel, self._qacc = d.qpos, d.qvel, d.qacc
        self._qfrc, self._ctrl = d.qfrc_applied, d.ctrl
        self._bad_qacc = d.warning[mujoco.mjtWarning.mjWARN_BADQACC]
        self._n_base = len(self._base_dofs)
        # the readouts slice qpos/qacc: base DOFs first, then the arm's, one qpos per DOF
        assert self._base_dofs + self._arm_dofs == list(range(m.nv)) and m.nq == m.nv

    def __getstate__(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if k not in self._views}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._cache_views()

    # -- parameters ---------------------------------------------------------------
    def set_parameters(self, p: PhysicsParameters) -> None:
        m = self.model
        m.body_mass[self._base_body] = p.base_mass
        for dof in self._base_dofs:
            m.jnt_stiffness[m.dof_jntid[dof]] = p.base_stiffness
            m.dof_damping[dof] = p.base_damping
        self._k_wall = p.wall_stiffness
        self._b_wall = p.wall_damping
        self.wall_x = self.nominal_wall_x + p.wall_position_offset
        m.body_pos[self._wall_body][0] = self.wall_x

    def reset(self, arm_positions: tuple[float, ...]) -> None:
        """Base at rest at its spring's origin, arm at ``arm_positions``, all at rest."""
        mujoco.mj_resetData(self.model, self.data)
        for dof, q in zip(self._arm_dofs, arm_positions):
            self._qpos[self.model.jnt_qposadr[self.model.dof_jntid[dof]]] = q
        self.diverged = False
        self._update_contact()
        mujoco.mj_forward(self.model, self.data)
        m_wall = self.wall_effective_mass()
        h = self.model.opt.timestep
        self.wall_stability_index = (self._k_wall / m_wall) * h * h + 2.0 * (self._b_wall / m_wall) * h
        self._wall_integrable = self.wall_stability_index < EXPLICIT_STABILITY_LIMIT

    def wall_effective_mass(self) -> float:
        """Mass the wall sees at the current pose, 1 / (J M^-1 J^T) along X, kg."""
        jac = np.zeros(self.model.nv)
        self._tip_x_jacobian(jac)
        x = np.zeros(self.model.nv)
        mujoco.mj_solveM(self.model, self.data, x.reshape(1, -1), jac.reshape(1, -1))
        return float(1.0 / (jac @ x))

    # -- stepping -----------------------------------------------------------------
    def step(self, torques: tuple[float, ...], n_substeps: int) -> None:
        """Hold the actuator torques (N or N·m) for ``n_substeps`` physics steps."""
        ctrl = self._ctrl
        for i, tau in enumerate(torques):
            ctrl[i] = tau
        model, data, update = self.model, self.data, self._update_contact
        for _ in range(n_substeps):
            mujoco.mj_step(model, data)
            if not update():
                self.diverged = True
                return
        if self._bad_qacc.number:
            self.diverged = True

    def _wall_force(self, x_tip: float, v_tip: float) -> float:
        """Set ``penetration`` and ``contact_force`` for the tip state; return the force (N)."""
        d = x_tip - self.wall_x
        self.penetration = d
        f = 0.0
        if d > 0.0:
            f = self._k_wall * d + self._b_wall * v_tip
            if f < 0.0:
                f = 0.0
        self.contact_force = f
        return f

    @abstractmethod
    def _tip_x_jacobian(self, out: np.ndarray) -> None:
        """Write d(x_tip)/d(qpos) into ``out`` (each model has its closed form)."""

    @abstractmethod
    def _update_contact(self) -> bool:
        """Set qfrc_applied to the wall force at the current state; False if diverged."""

    # -- readouts -----------------------------------------------------------------
    @property
    def time_s(self) -> float:
        return float(self.data.time)

    @property
    def in_contact(self) -> bool:
        return self.contact_force > 0.0

    def base_acceleration(self) -> tuple[float, ...]:
        """Platform acceleration along the base axes, m/s² (what the accelerometer sees)."""
        return tuple(self._qacc.tolist()[: self._n_base])

    def base_position(self) -> tuple[float, ...]:
        return tuple(self._qpos.tolist()[: self._n_base])

    def arm_positions(self) -> tuple[float, ...]:
        """Joint coordinates relative to the base (m for the 1-DOF slide, rad for hinges)."""
        return tuple(self._qpos.tolist()[self._n_base :])

    def contact_force_vector(self) -> tuple[float, ...]:
        """Force of the wall on the tip in the base axes, N (X component <= 0)."""
        return (-self.contact_force, 0.0) if self._n_base == 2 else (-self.contact_force,)


class Contact1DPhysics(ContactPhysics):
    """Fig 3.2: qpos = (base_x, ee_x); tip X = base_x + ee_x + 0.05 m."""

    asset = "fsmm_1d.xml"
    base_joints = ("base_x",)
    arm_joints = ("ee_x",)
    nominal_wall_x = 0.05

    def set_parameters(self, p: PhysicsParameters) -> None:
        super().set_parameters(p)
        if p.ee_mass is None:
            raise ValueError("the 1-DOF model needs ee_mass")
        self.model.body_mass[self.model.body("end_effector").id] = p.ee_mass

    def _tip_x_jacobian(self, out: np.ndarray) -> None:
        out[:] = (1.0, 1.0)

    def _update_contact(self) -> bool:
        xb, xe = self._qpos.tolist()
        vb, ve = self._qvel.tolist()
        v = vb + ve
        if not -RUNAWAY_VELOCITY < v < RUNAWAY_VELOCITY:
            return False
        f = self._wall_force(xb + xe + self.nominal_wall_x, v)
        if f and not self._wall_integrable:
            return False
        qfrc = self._qfrc
        qfrc[0] = qfrc[1] = -f
        return True


class RigPhysics(ContactPhysics):
    """Table 4.1 rig: qpos = (base_x, base_y, joint1, joint2)."""

    asset = "fsmm_2dof.xml"
    base_joints = ("base_x", "base_y")
    arm_joints = ("joint1", "joint2")
    _base_body_name = "platform"
    arm = PlanarArm(LAB_ARM)
    nominal_wall_x = arm.tip_position(*CONTACT_JOINT_ANGLES_RAD)[0]

    def __init__(self, timestep_s: float = 0.0005) -> None:
        super().__init__(timestep_s)
        self._l1, self._l2 = LAB_ARM.link_lengths_m

    def _tip_x_jacobian(self, out: np.ndarray) -> None:
        _, _, q1, q2 = self._qpos.tolist()
        s12 = self._l2 * sin(q1 + q2)
        out[:] = (1.0, 0.0, -self._l1 * sin(q1) - s12, -s12)

    def _update_contact(self) -> bool:
        # _wall_force inlined: this runs at every physics step
        xb, _, q1, q2 = self._qpos.tolist()
        vb, _, w1, w2 = self._qvel.tolist()
        q12 = q1 + q2
        l1, l2 = self._l1, self._l2
        s12 = l2 * sin(q12)
        dx_dq1 = -l1 * sin(q1) - s12  # dx_tip/dq1; dx_tip/dq2 = -s12
        v = vb + dx_dq1 * w1 - s12 * w2
        if not (-RUNAWAY_VELOCITY < v < RUNAWAY_VELOCITY and -RUNAWAY_VELOCITY < w1 + w2 < RUNAWAY_VELOCITY
                and -RUNAWAY_VELOCITY < w1 < RUNAWAY_VELOCITY):
            return False
        d = xb + l1 * cos(q1) + l2 * cos(q12) - self.wall_x
        self.penetration = d
        f = 0.0
        if d > 0.0:
            if not self._wall_integrable:
                return False
            f = self._k_wall * d + self._b_wall * v
            if f < 0.0:
                f = 0.0
        self.contact_force = f
        qfrc = self._qfrc
        qfrc[0] = -f
        qfrc[2] = -f * dx_dq1
        qfrc[3] = f * s12
        return True

    def tip_position(self) -> tuple[float, float]:
        """Tip position in the world's horizontal axes, m."""
        x, y = self.arm.tip_position(float(self._qpos[2]), float(self._qpos[3]))
        return float(self._qpos[0]) + x, float(self._qpos[1]) + y
