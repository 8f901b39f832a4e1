"""The simulation layer: the only code that touches ``mujoco.MjData``.

The wall law (``fsmm_gym.sim.wall``: the normal force of a layered, tilted, wavy, moving wall and
the regularised Coulomb friction of its patches) is applied at every physics step by the compiled
``contact_update``, which also adds the external forces (a shaker on the base, a push on the tip)
to the generalized forces through the same Jacobian. ``advance`` holds the actuator commands for a
number of physics steps and is what both ``ContactPhysics.step`` (one slot, from Python) and the
batched core (every slot of a batch, compiled) call. A slot's numbers live in three small arrays
(``ContactPhysics.pointers``, ``.wall``, ``.state``) that the batched core may own as rows of its
own tables.
"""

from __future__ import annotations

import copy
from abc import ABC, abstractmethod
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
import mujoco
import numpy as np
from numba import njit

from fsmm_gym.sim.kinematics import PlanarArm, point_jacobian, tip_position
from fsmm_gym.sim.native import (
    N_POINTERS, P_BADQACC, P_CTRL, P_DATA, P_MODEL, P_QFRC, P_QPOS, P_QVEL, call_at, f64_view, i32_at, slot_pointers,
)
from fsmm_gym.sim.rig import CONTACT_JOINT_ANGLES_RAD, LAB_ARM
from fsmm_gym.sim.wall import (
    EXPLICIT_STABILITY_LIMIT, FRICTION_BREAKAWAY_SPEED_M_S, N_PATCHES, N_STATE, N_WALL, S_BROKEN, S_DIVERGED, S_FORCE,
    S_PENETRATION, S_TANGENTIAL, S_TIP_X, S_TIP_Y, W_BASE_FX, W_BASE_FY, W_BASE_INTEGRABLE, W_DAMPING,
    W_FRICTION_SLOPE_CAP, W_FRICTION_VEPS, W_HAS_EXTERNAL, W_HAS_FRICTION, W_INTEGRABLE, W_LAYER_BREAKS,
    W_LAYER_DEPTH, W_LAYER_STIFFNESS, W_MASS, W_PATCH_K, W_PATCH_MU, W_PATCH_WIDTH, W_PATCH_Y0, W_STIFFNESS,
    W_TILT_SLOPE, W_TIMESTEP, W_TIP_FX, W_TIP_FY, W_VX, W_WAVE_AMPLITUDE, W_WAVE_NUMBER, W_X, W_X_NOMINAL,
    normal_force, surface_patch, surface_x, wall_stability_index,
)

# A state faster than this (m/s or rad/s; any DOF, or the tip) is treated as a diverged simulation,
# and so is a base displaced by more than RUNAWAY_BASE_DISPLACEMENT (m; the springs hold it to mm).
RUNAWAY_VELOCITY = 50.0
RUNAWAY_BASE_DISPLACEMENT = 0.5
MODEL_1D, MODEL_RIG = 0, 1  # the ``kind`` of compiled code
_L1, _L2 = LAB_ARM.link_lengths_m
_X_1D = 0.05  # tip X of the 1-DOF model at ee_x = 0, m


@njit(cache=True, inline="always")
def _runaway(kind, qpos, qvel):
    """Whether any DOF moves faster than RUNAWAY_VELOCITY or the base left its springs (or NaN)."""
    n_base = 1 if kind == MODEL_1D else 2
    for i in range(qvel.shape[0]):
        if not -RUNAWAY_VELOCITY < qvel[i] < RUNAWAY_VELOCITY:
            return True
    for i in range(n_base):
        if not -RUNAWAY_BASE_DISPLACEMENT < qpos[i] < RUNAWAY_BASE_DISPLACEMENT:
            return True
    return False


@njit(cache=True, inline="always")
def contact_update(kind, ptr, wall, state):
    """Set ``qfrc_applied`` to the wall's and the external forces at the current state; False if diverged."""
    n = 2 if kind == MODEL_1D else 4
    qpos, qvel, qfrc = f64_view(ptr[P_QPOS], n), f64_view(ptr[P_QVEL], n), f64_view(ptr[P_QFRC], n)
    if wall[W_BASE_INTEGRABLE] == 0.0 or _runaway(kind, qpos, qvel):
        return False
    integrable = wall[W_INTEGRABLE] != 0.0
    external = wall[W_HAS_EXTERNAL] != 0.0
    if kind == MODEL_1D:
        v = qvel[0] + qvel[1]
        if not -RUNAWAY_VELOCITY < v < RUNAWAY_VELOCITY:
            return False
        x = qpos[0] + qpos[1] + _X_1D
        d = x - wall[W_X]
        state[S_PENETRATION], state[S_TIP_X] = d, x
        f = normal_force(wall, state, d, v - wall[W_VX], wall[W_STIFFNESS])
        state[S_FORCE] = f
        if f != 0.0 and not integrable:
            return False
        fx = -f + wall[W_TIP_FX] if external else -f
        qfrc[0] = fx + wall[W_BASE_FX] if external else fx
        qfrc[1] = fx
        return True
    xb, yb, q1, q2 = qpos[0], qpos[1], qpos[2], qpos[3]
    vb, w1, w2 = qvel[0], qvel[2], qvel[3]
    j00, j01, j10, j11 = point_jacobian(_L1, _L2, q1, q2)
    v = vb + j00 * w1 + j01 * w2
    if not (-RUNAWAY_VELOCITY < v < RUNAWAY_VELOCITY and -RUNAWAY_VELOCITY < w1 + w2 < RUNAWAY_VELOCITY
            and -RUNAWAY_VELOCITY < w1 < RUNAWAY_VELOCITY):
        return False
    x, y = tip_position(xb, yb, _L1, _L2, q1, q2)
    vt = qvel[1] + j10 * w1 + j11 * w2
    xs, slope = surface_x(wall, y)
    d = x - xs
    state[S_PENETRATION], state[S_TIP_X], state[S_TIP_Y] = d, x, y
    patch = surface_patch(wall, y)
    if d > 0.0 and not integrable:
        return False
    f = normal_force(wall, state, d, v - wall[W_VX] - slope * vt, wall[W_STIFFNESS] * wall[W_PATCH_K + patch])
    ft = 0.0
    if f > 0.0 and wall[W_HAS_FRICTION] != 0.0:  # regularised Coulomb friction (module docstring)
        limit = wall[W_PATCH_MU + patch] * f
        ft = -min(limit / wall[W_FRICTION_VEPS], wall[W_FRICTION_SLOPE_CAP]) * vt
        ft = max(-limit, min(limit, ft))
    state[S_FORCE], state[S_TANGENTIAL] = f, ft
    fx, fy = -f, ft  # on the tip, base axes
    if external:
        fx, fy = fx + wall[W_TIP_FX], fy + wall[W_TIP_FY]
        qfrc[0], qfrc[1] = fx + wall[W_BASE_FX], fy + wall[W_BASE_FY]
    else:
        qfrc[0], qfrc[1] = fx, fy
    qfrc[2] = j00 * fx + j10 * fy
    qfrc[3] = j01 * fx + j11 * fy
    return True


@njit(cache=True, inline="always")
def advance(mj_step, kind, ptr, wall, state, torques, n_substeps):
    """Hold ``torques`` (N or N·m) for ``n_substeps`` physics steps; return whether it diverged."""
    ctrl = f64_view(ptr[P_CTRL], torques.shape[0])
    for i in range(torques.shape[0]):
        ctrl[i] = torques[i]
    for _ in range(n_substeps):
        call_at(mj_step, ptr[P_MODEL], ptr[P_DATA])
        if not contact_update(kind, ptr, wall, state):
            state[S_DIVERGED] = 1.0
            return True
    if i32_at(ptr[P_BADQACC]) != 0:
        state[S_DIVERGED] = 1.0
    return state[S_DIVERGED] != 0.0


@njit(cache=True)
def raw_steps(mj_step, model_address, data_address, n):
    """``n`` bare ``mj_step`` calls from compiled code (no wall, no readouts): the fastest the
    physics can go, for timing the overhead of everything else."""
    for _ in range(n):
        call_at(mj_step, model_address, data_address)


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
    friction_coefficient: float = 0.0  # Coulomb μ of every patch (rig only)
    patch_friction: tuple[float, ...] | None = None  # μ per patch (N_PATCHES values), overrides the one above
    patch_stiffness_scale: tuple[float, ...] | None = None  # wall stiffness factor per patch (N_PATCHES values)
    patch_width_m: float = float("inf")  # width of a patch along Y, m
    friction_breakaway_speed_m_s: float = FRICTION_BREAKAWAY_SPEED_M_S  # v_eps, m/s
    layer_depth_m: float = float("inf")  # depth under the surface where its layer starts (inf: none), m
    layer_stiffness: float = 0.0  # the layer's stiffness beyond that depth, N/m
    layer_breaks: bool = False  # the surface breaks at the layer (a punctured skin), else it stays (a backing)
    wall_tilt_rad: float = 0.0  # the surface turned about the vertical: dx/dy = tan(tilt) (rig only)
    wave_amplitude_m: float = 0.0  # waviness of the surface along Y, m (rig only)
    wave_length_m: float = float("inf")  # its wavelength along Y, m


@lru_cache(maxsize=8)
def _compiled(asset: str, timestep_s: float) -> mujoco.MjModel:
    xml = resources.files("fsmm_gym").joinpath("assets", asset).read_text()
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.timestep = timestep_s
    return model


def load_model(asset: str, timestep_s: float) -> mujoco.MjModel:
    """``fsmm_gym/assets/<asset>`` with the given physics timestep: a copy of it compiled once."""
    return copy.deepcopy(_compiled(asset, float(timestep_s)))


class ContactPhysics(ABC):
    """One simulation slot of the 1-DOF or 2-DOF model: parameters, stepping, readouts.

    Args:
        timestep_s: Physics timestep, s.
        rows: ``(pointers, wall, state)`` arrays to keep this slot's numbers in (rows of a
            batched core's tables); fresh arrays if omitted.
    """

    asset: str = ""
    kind: int = MODEL_1D
    base_joints: tuple[str, ...] = ()
    arm_joints: tuple[str, ...] = ()
    nominal_wall_x: float = 0.0  # m, tip X at the nominal contact configuration
    _base_body_name = "base"

    def __init__(self, timestep_s: float = 0.0005, rows: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None) -> None:
        self.model = load_model(self.asset, timestep_s)
        self.data = mujoco.MjData(self.model)
        if rows is None:
            rows = (np.zeros(N_POINTERS, np.int64), np.zeros(N_WALL), np.zeros(N_STATE))
        self.pointers, self.wall, self.state = rows
        self._cache_views()
        self.wall[W_X] = self.nominal_wall_x
        self.wall[W_INTEGRABLE] = self.wall[W_BASE_INTEGRABLE] = 1.0
        self.wall_stability_index = 0.0  # (w h)^2 + 2 (b/m) h of the wall at reset
        self.base_stability_index = 0.0  # (w h)^2 of the stiffest base mode at reset

    def _cache_views(self) -> None:
        m = self.model
        self._base_dofs = [int(m.joint(n).dofadr[0]) for n in self.base_joints]
        self._arm_dofs = [int(m.joint(n).dofadr[0]) for n in self.arm_joints]
        self._base_body = m.body(self._base_body_name).id
        self._wall_body = m.body("wall").id
        self._n_base = len(self._base_dofs)
        # compiled code reads qpos/qvel as (base DOFs, then the arm's), one qpos per DOF
        assert self._base_dofs + self._arm_dofs == list(range(m.nv)) and m.nq == m.nv
        slot_pointers(self.model, self.data, self.pointers)

    def attach(self, rows: tuple[np.ndarray, np.ndarray, np.ndarray]) -> None:
        """Move this slot's numbers into ``rows`` (a batched core's tables)."""
        for new, old in zip(rows, (self.pointers, self.wall, self.state)):
            new[:] = old
        self.pointers, self.wall, self.state = rows
        slot_pointers(self.model, self.data, self.pointers)

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self.pointers = self.pointers.copy()  # a fresh MjData lives elsewhere
        slot_pointers(self.model, self.data, self.pointers)

    def model_xml(self) -> str:
        """The MJCF this slot's model is compiled from (``fsmm_gym/assets/<asset>``)."""
        return resources.files("fsmm_gym").joinpath("assets", self.asset).read_text()

    # -- parameters ---------------------------------------------------------------
    def set_parameters(self, p: PhysicsParameters) -> None:
        m = self.model
        m.body_mass[self._base_body] = p.base_mass
        for dof in self._base_dofs:
            m.jnt_stiffness[m.dof_jntid[dof]] = p.base_stiffness
            m.dof_damping[dof] = p.base_damping
        self.wall[W_STIFFNESS] = p.wall_stiffness
        self.wall[W_DAMPING] = p.wall_damping
        self.wall[W_X_NOMINAL] = self.nominal_wall_x
        self.wall[W_X] = self.nominal_wall_x + p.wall_position_offset
        self.wall[W_VX] = 0.0
        m.body_pos[self._wall_body][0] = self.wall[W_X]
        mu = p.patch_friction if p.patch_friction is not None else (p.friction_coefficient,) * N_PATCHES
        scale = p.patch_stiffness_scale if p.patch_stiffness_scale is not None else (1.0,) * N_PATCHES
        if len(mu) != N_PATCHES or len(scale) != N_PATCHES:
            raise ValueError(f"patch_friction and patch_stiffness_scale take {N_PATCHES} values each")
        self.wall[W_PATCH_MU:W_PATCH_MU + N_PATCHES] = mu
        self.wall[W_PATCH_K:W_PATCH_K + N_PATCHES] = scale
        self.wall[W_HAS_FRICTION] = float(any(x != 0.0 for x in mu))
        self.wall[W_PATCH_WIDTH] = p.patch_width_m
        self.wall[W_FRICTION_VEPS] = p.friction_breakaway_speed_m_s
        self.wall[W_HAS_EXTERNAL] = 0.0
        self.wall[W_BASE_FX:W_TIP_FY + 1] = 0.0
        if not (p.layer_depth_m > 0.0 and p.layer_stiffness >= 0.0 and p.wave_length_m > 0.0):
            raise ValueError("layer_depth_m and wave_length_m must be > 0, layer_stiffness >= 0")
        self.wall[W_LAYER_DEPTH], self.wall[W_LAYER_STIFFNESS] = p.layer_depth_m, p.layer_stiffness
        self.wall[W_LAYER_BREAKS] = float(p.layer_breaks)
        self.wall[W_TILT_SLOPE] = np.tan(p.wall_tilt_rad)
        self.wall[W_WAVE_AMPLITUDE] = p.wave_amplitude_m
        self.wall[W_WAVE_NUMBER] = 2.0 * np.pi / p.wave_length_m

    def reset(self, arm_positions: tuple[float, ...]) -> None:
        """Base at rest at its spring's origin, arm at ``arm_positions``, all at rest."""
        mujoco.mj_resetData(self.model, self.data)
        for dof, q in zip(self._arm_dofs, arm_positions):
            self.data.qpos[self.model.jnt_qposadr[self.model.dof_jntid[dof]]] = q
        self.state[S_DIVERGED] = self.state[S_BROKEN] = 0.0
        # everything the first wall force reads is this episode's (a slot's row still holds the last one's)
        self.wall[W_PATCH_Y0] = self.tip_y()  # the patches' and waves' origin
        mujoco.mj_forward(self.model, self.data)  # the mass matrix at these joints, for the masses below
        self.wall[W_MASS] = self.wall_effective_mass()
        self.wall[W_TIMESTEP] = h = self.model.opt.timestep
        # the largest friction slope the explicit step holds: the tangential mass over h
        self.wall[W_FRICTION_SLOPE_CAP] = self.tangential_effective_mass() / h
        self.wall_stability_index = float(wall_stability_index(self.wall))
        self.wall[W_INTEGRABLE] = float(self.wall_stability_index < EXPLICIT_STABILITY_LIMIT)
        self.base_stability_index = self._base_stability_index()
        self.wall[W_BASE_INTEGRABLE] = float(self.base_stability_index < EXPLICIT_STABILITY_LIMIT)
        contact_update(self.kind, self.pointers, self.wall, self.state)
        mujoco.mj_forward(self.model, self.data)  # with the wall's force on the tip

    def _base_stability_index(self) -> float:
        """``(w h)^2`` of each base spring with the mass it sees, ``1/(M^-1)_dd`` (arm free), largest.

        MuJoCo's Euler integrator treats joint damping implicitly but springs explicitly, so a
        base mode with ``(w h)^2 >= 4`` cannot be integrated: the episode then ends as diverged
        at its first step, as for a wall the timestep cannot hold.
        """
        m, d, h = self.model, self.data, self.model.opt.timestep
        worst = 0.0
        for dof in self._base_dofs:
            unit, x = np.zeros(m.nv), np.zeros(m.nv)
            unit[dof] = 1.0
            mujoco.mj_solveM(m, d, x.reshape(1, -1), unit.reshape(1, -1))
            k = float(m.jnt_stiffness[m.dof_jntid[dof]])
            worst = max(worst, k * x[dof] * h * h)
        return worst

    def wall_effective_mass(self) -> float:
        """Mass the wall sees at the current pose, 1 / (J M^-1 J^T) along X, kg."""
        return self._effective_mass(self._tip_x_jacobian)

    def tangential_effective_mass(self) -> float:
        """Mass the tip has along the wall surface (Y) at the current pose, kg (inf: no such axis)."""
        return float("inf")

    def _effective_mass(self, jacobian) -> float:
        jac = np.zeros(self.model.nv)
        jacobian(jac)
        x = np.zeros(self.model.nv)
        mujoco.mj_solveM(self.model, self.data, x.reshape(1, -1), jac.reshape(1, -1))
        return float(1.0 / (jac @ x))

    def tip_y(self) -> float:
        """Tip Y in the world, m (0 for the 1-DOF model)."""
        return 0.0

    # -- stepping -----------------------------------------------------------------
    def step(self, torques: tuple[float, ...], n_substeps: int) -> None:
        """Hold the actuator torques (N or N·m) for ``n_substeps`` physics steps."""
        from fsmm_gym.sim.native import MJ_STEP, MujocoTimersPaused

        with MujocoTimersPaused():
            advance(MJ_STEP, self.kind, self.pointers, self.wall, self.state, np.asarray(torques, dtype=np.float64),
                    int(n_substeps))

    @abstractmethod
    def _tip_x_jacobian(self, out: np.ndarray) -> None:
        """Write d(x_tip)/d(qpos) into ``out`` (each model has its closed form)."""

    # -- readouts -----------------------------------------------------------------
    @property
    def wall_x(self) -> float:
        """X of the wall surface this episode, m."""
        return float(self.wall[W_X])

    @property
    def contact_force(self) -> float:
        """Normal force of the wall on the tip at the current state, N (>= 0)."""
        return float(self.state[S_FORCE])

    @property
    def penetration(self) -> float:
        """``x_tip - x_wall`` at the current state, m (> 0 in contact)."""
        return float(self.state[S_PENETRATION])

    @property
    def diverged(self) -> bool:
        return bool(self.state[S_DIVERGED])

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    @property
    def in_contact(self) -> bool:
        return self.contact_force > 0.0

    def base_acceleration(self) -> tuple[float, ...]:
        """Platform acceleration along the base axes, m/s² (what the accelerometer sees)."""
        return tuple(self.data.qacc.tolist()[: self._n_base])

    def base_position(self) -> tuple[float, ...]:
        return tuple(self.data.qpos.tolist()[: self._n_base])

    def arm_positions(self) -> tuple[float, ...]:
        """Joint coordinates relative to the base (m for the 1-DOF slide, rad for hinges)."""
        return tuple(self.data.qpos.tolist()[self._n_base :])

    @property
    def tangential_force(self) -> float:
        """Friction force of the wall on the tip along +Y at the current state, N."""
        return float(self.state[S_TANGENTIAL])

    def contact_force_vector(self) -> tuple[float, ...]:
        """Force of the wall on the tip in the base axes, N (X component <= 0; Y: friction)."""
        return (-self.contact_force, self.tangential_force) if self._n_base == 2 else (-self.contact_force,)


class Contact1DPhysics(ContactPhysics):
    """Fig 3.2: qpos = (base_x, ee_x); tip X = base_x + ee_x + 0.05 m."""

    asset = "fsmm_1d.xml"
    kind = MODEL_1D
    base_joints = ("base_x",)
    arm_joints = ("ee_x",)
    nominal_wall_x = _X_1D

    def set_parameters(self, p: PhysicsParameters) -> None:
        super().set_parameters(p)
        if p.ee_mass is None:
            raise ValueError("the 1-DOF model needs ee_mass")
        self.model.body_mass[self.model.body("end_effector").id] = p.ee_mass

    def _tip_x_jacobian(self, out: np.ndarray) -> None:
        out[:] = (1.0, 1.0)


class RigPhysics(ContactPhysics):
    """Table 4.1 rig: qpos = (base_x, base_y, joint1, joint2)."""

    asset = "fsmm_2dof.xml"
    kind = MODEL_RIG
    base_joints = ("base_x", "base_y")
    arm_joints = ("joint1", "joint2")
    _base_body_name = "platform"
    arm = PlanarArm(LAB_ARM)
    nominal_wall_x = arm.tip_position(*CONTACT_JOINT_ANGLES_RAD)[0]

    def _tip_x_jacobian(self, out: np.ndarray) -> None:
        _, _, q1, q2 = self.data.qpos.tolist()
        out[:] = (1.0, 0.0, *point_jacobian(_L1, _L2, q1, q2)[:2])

    def _tip_y_jacobian(self, out: np.ndarray) -> None:
        _, _, q1, q2 = self.data.qpos.tolist()
        out[:] = (0.0, 1.0, *point_jacobian(_L1, _L2, q1, q2)[2:])

    def tangential_effective_mass(self) -> float:
        return self._effective_mass(self._tip_y_jacobian)

    def tip_y(self) -> float:
        return self.tip_position()[1]

    def tip_position(self) -> tuple[float, float]:
        """Tip position in the world's horizontal axes, m."""
        qpos = self.data.qpos
        x, y = self.arm.tip_position(float(qpos[2]), float(qpos[3]))
        return float(qpos[0]) + x, float(qpos[1]) + y
