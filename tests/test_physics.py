"""Physics of the two FSMM models against closed-form results.

Every expected value here is computed independently of the simulator: F/k_w for a static
press, sqrt(k/m) for a free mode, MuJoCo's own Jacobian and mass matrix for the closed-form
kinematics. Where a test drives the physics classes directly it does so to isolate one claim
(a known tip force, a locked base, a locked arm); the env-level tests use the public API.
"""

from __future__ import annotations

import math

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import fsmm_gym
from fsmm_gym.sim.kinematics import PlanarArm
from fsmm_gym.sim.physics import Contact1DPhysics, PhysicsParameters, RigPhysics, load_model
from fsmm_gym.sim.rig import CONTACT_JOINT_ANGLES_RAD, LAB_ARM, LAB_BASE_MASS_KG

ARM = PlanarArm(LAB_ARM)
WALL_STIFFNESSES = (1e2, 1e3, 1e4, 1e5, 1e6)  # N/m
EE_MASS = 7.5  # kg, 1-DOF end-effector (not the asset's 10 kg: set_parameters must apply it)
PLATFORM_MASS = LAB_BASE_MASS_KG  # kg, 2-DOF platform only
CARRIED_MASS = PLATFORM_MASS + sum(LAB_ARM.link_masses_kg)  # kg, what the 2-DOF base springs carry
RIG_BASE_STIFFNESS = CARRIED_MASS * (2.0 * math.pi * 7.0) ** 2  # N/m, 7 Hz with the arm rigid
CONTACT_TIP = ARM.tip_position(*CONTACT_JOINT_ANGLES_RAD)  # m, base frame
# A base that does not move: its mass makes its mobility ~1e-6 of the tip's and its own mode
# (sqrt(1e12 / 1e6) = 1000 rad/s, w*dt = 0.5) stays well inside the integrator's stable range.
LOCKED_BASE = dict(base_mass=1e6, base_stiffness=1e12, base_damping=0.0)


def press_force(k_w: float) -> float:
    """A press force that keeps the penetration <= 2 cm (the 2-DOF arm's reach allows ~10 cm)."""
    return min(20.0, 0.02 * k_w)


def zero_crossing_frequency(x: np.ndarray, dt: float) -> float:
    """Frequency (Hz) of a zero-mean oscillation from its linearly interpolated zero crossings."""
    s = np.signbit(x)
    i = np.nonzero(s[:-1] != s[1:])[0]
    assert len(i) >= 11, f"only {len(i)} zero crossings: the signal does not oscillate"
    t = (i - x[i] / (x[i + 1] - x[i])) * dt
    return (len(t) - 1) / (2.0 * (t[-1] - t[0]))


def tip_effective_mass_on_frictionless_wall(q: tuple[float, float]) -> float:
    """1 / (J M^-1 J^T)_xx of the rigid-base arm from MuJoCo's own J and M (not fsmm_gym's).

    With a frictionless wall the tip is free along Y, so the mass the wall spring sees along
    its normal is the inverse of the tip's X-X mobility (not the X-X entry of the task-space
    inertia, which holds Y fixed).
    """
    m = load_model("fsmm_2dof.xml", 0.0005)
    d = mujoco.MjData(m)
    d.qpos[2:4] = q
    mujoco.mj_forward(m, d)
    jac, mass = _site_jacobian(m, d), np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, mass)
    j = jac[:2, 2:4]
    mobility = j @ np.linalg.solve(mass[2:4, 2:4], j.T)
    return 1.0 / mobility[0, 0]


def _site_jacobian(m: mujoco.MjModel, d: mujoco.MjData) -> np.ndarray:
    """MuJoCo's translational Jacobian of the F/T site at the current qpos.

    After mj_step, MjData's kinematics still describe the state *before* the integration, so
    they are recomputed first (this changes nothing the next mj_step uses).
    """
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    jac = np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jac, None, m.site("ft_sensor").id)
    return jac


class TipForceRig:
    """2-DOF physics driven by a known tip force (world X, Y) through tau = J(q)^T f.

    J is MuJoCo's own site Jacobian at the current state, recomputed every physics step, so
    the torques realise exactly the requested force at the tip whatever the pose.
    """

    def __init__(self, params: PhysicsParameters, tip: tuple[float, float]) -> None:
        self.ph = RigPhysics()
        self.ph.set_parameters(params)
        self.ph.reset(ARM.inverse_kinematics(*tip))
        self.m, self.d = self.ph.model, self.ph.data
        self.site = self.m.site("ft_sensor").id
        self.dt = self.m.opt.timestep

    def jacobian(self) -> np.ndarray:
        return _site_jacobian(self.m, self.d)

    def step(self, fx: float, fy: float) -> None:
        j = self.jacobian()[:2, 2:4]
        self.ph.step(tuple(j.T @ np.array([fx, fy])), 1)

    def tip_y(self) -> float:
        mujoco.mj_kinematics(self.m, self.d)
        return float(self.d.site_xpos[self.site][1])

    def tip_vy(self) -> float:
        return float(self.jacobian()[1] @ self.d.qvel)


# ---------------------------------------------------------------------------------------
# Static press: penetration = F / k_w
# ---------------------------------------------------------------------------------------
def _settle(step, readout, dt: float, scale: float, max_time_s: float = 20.0) -> float:
    """Step until ``readout()`` changes by < 1e-6 * scale over 0.25 s; return its value."""
    chunk = int(round(0.25 / dt))
    previous = readout()
    for _ in range(int(max_time_s / 0.25)):
        for _ in range(chunk):
            step()
        value = readout()
        if abs(value - previous) < 1e-6 * scale:
            return value
        previous = value
    raise AssertionError(f"did not settle within {max_time_s} s (last change {abs(value - previous):.3g})")


@pytest.mark.parametrize("k_w", WALL_STIFFNESSES)
def test_static_press_1d_penetration_is_force_over_stiffness(k_w):
    """An actuator force F on the end-effector settles at penetration F/k_w.

    The end-effector's own balance is F - k_w*d = 0 (the actuator is its only other force),
    whatever the base does; the base then carries the wall's reaction: x_b = -F/k_b.
    Wall and base are damped (critically, and at zeta = 0.5) so the press settles.
    """
    f = press_force(k_w)
    k_b, m_b = 37500.0, 15.0
    ph = Contact1DPhysics()
    ph.set_parameters(PhysicsParameters(
        wall_stiffness=k_w, wall_damping=2.0 * math.sqrt(k_w * EE_MASS), wall_position_offset=0.0,
        base_mass=m_b, base_stiffness=k_b, base_damping=2.0 * 0.5 * math.sqrt(k_b * m_b), ee_mass=EE_MASS))
    ph.reset((-1e-3,))  # 1 mm gap, at rest
    d = _settle(lambda: ph.step((f,), 1), lambda: ph.penetration, ph.model.opt.timestep, f / k_w)
    assert d * k_w / f == pytest.approx(1.0, rel=0.01)
    assert ph.contact_force == pytest.approx(f, rel=0.01)
    assert ph.base_position()[0] == pytest.approx(-f / k_b, rel=0.01)


@pytest.mark.parametrize("k_w", WALL_STIFFNESSES)
def test_static_press_2dof_penetration_is_force_over_stiffness(k_w):
    """Joint torques tau = J^T (F, f_y) press the tip on the wall; it settles at d = F/k_w.

    f_y is a weak PD on the tip's Y (the frictionless wall gives no Y force, so without it
    the tip would drift along the wall after the transient); at rest f_y = 0, so the
    balance J^T((F, 0) - (k_w d, 0)) = 0 gives d = F/k_w exactly. The base springs carry the
    reaction: base_x = -F/k_b, base_y = 0.
    """
    f = press_force(k_w)
    m_tip = tip_effective_mass_on_frictionless_wall(CONTACT_JOINT_ANGLES_RAD)
    rig = TipForceRig(PhysicsParameters(
        wall_stiffness=k_w, wall_damping=2.0 * math.sqrt(k_w * m_tip), wall_position_offset=0.0,
        base_mass=PLATFORM_MASS, base_stiffness=RIG_BASE_STIFFNESS,
        base_damping=2.0 * 0.5 * math.sqrt(RIG_BASE_STIFFNESS * CARRIED_MASS)),
        (CONTACT_TIP[0] - 1e-3, CONTACT_TIP[1]))
    y0, k_y = rig.tip_y(), 2000.0

    def step():
        rig.step(f, -k_y * (rig.tip_y() - y0) - 2.0 * math.sqrt(k_y * m_tip) * rig.tip_vy())

    d = _settle(step, lambda: rig.ph.penetration, rig.dt, f / k_w)
    assert d * k_w / f == pytest.approx(1.0, rel=0.01)
    assert rig.ph.contact_force == pytest.approx(f, rel=0.01)
    bx, by = rig.ph.base_position()
    assert bx == pytest.approx(-f / RIG_BASE_STIFFNESS, rel=0.01)
    assert abs(by) < 0.01 * f / RIG_BASE_STIFFNESS


# ---------------------------------------------------------------------------------------
# Free contact ringing: sqrt(k_w / m)
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("base", ["locked", "flexible"])
@pytest.mark.parametrize("k_w", WALL_STIFFNESSES)
def test_contact_ringing_1d_frequency(k_w, base):
    """Undamped ringing of the pressed end-effector is at sqrt(k_w/m)/2pi.

    Preloaded by F = 20 N and released at rest from half the static penetration, so the
    force swings between F/2 and 3F/2 and contact is never lost. The end-effector rides on a
    force actuator (no stiffness between it and the base), so its absolute motion
    m x'' = F - k_w d does not involve the base: the frequency is the same with the nominal
    flexible base (15 kg, 37500 N/m, 150 N s/m) as with a locked one.
    """
    f = 20.0
    base_params = LOCKED_BASE if base == "locked" else dict(base_mass=15.0, base_stiffness=37500.0, base_damping=150.0)
    ph = Contact1DPhysics()
    ph.set_parameters(PhysicsParameters(wall_stiffness=k_w, wall_damping=0.0, wall_position_offset=0.0,
                                        ee_mass=EE_MASS, **base_params))
    static = f / k_w
    ph.reset((0.5 * static,))
    expected_hz = math.sqrt(k_w / EE_MASS) / (2.0 * math.pi)
    dt = ph.model.opt.timestep
    n = int(round(10.0 / expected_hz / dt))  # ten periods
    pen, force = np.empty(n), np.empty(n)
    for i in range(n):
        ph.step((f,), 1)
        pen[i], force[i] = ph.penetration, ph.contact_force
    assert force.min() > 0.0, "contact was lost: the preload is too small"
    measured = zero_crossing_frequency(pen - static, dt)
    assert measured / expected_hz == pytest.approx(1.0, abs=0.02)


@pytest.mark.parametrize("k_w", (1e4, 1e5, 1e6))
def test_contact_ringing_2dof_frequency(k_w):
    """The 2-DOF tip pressed by a constant Cartesian force rings at sqrt(k_w (J M^-1 J^T)_xx)/2pi.

    Base locked; J and M from MuJoCo at the contact pose. In tip coordinates a constant force
    adds no stiffness, so the only restoring force is the wall's, acting on the tip's X
    mobility (Y is free on the frictionless wall). Amplitude is F/(2 k_w) <= 1 mm, small enough
    for the pose (hence M and J) to stay constant. (k_w <= 1e3 would need > 5 mm swings.)
    """
    f = 10.0
    static = f / k_w
    m_tip = tip_effective_mass_on_frictionless_wall(CONTACT_JOINT_ANGLES_RAD)
    rig = TipForceRig(PhysicsParameters(wall_stiffness=k_w, wall_damping=0.0, wall_position_offset=0.0, **LOCKED_BASE),
                      (CONTACT_TIP[0] + 0.5 * static, CONTACT_TIP[1]))
    expected_hz = math.sqrt(k_w / m_tip) / (2.0 * math.pi)
    n = int(round(10.0 / expected_hz / rig.dt))
    pen, force = np.empty(n), np.empty(n)
    for i in range(n):
        rig.step(f, 0.0)
        pen[i], force[i] = rig.ph.penetration, rig.ph.contact_force
    assert force.min() > 0.0, "contact was lost"
    measured = zero_crossing_frequency(pen - static, rig.dt)
    assert measured / expected_hz == pytest.approx(1.0, abs=0.02)


# ---------------------------------------------------------------------------------------
# Base natural frequency
# ---------------------------------------------------------------------------------------
def _ring_base(ph, n_periods_hz: float, v0: float = 0.05) -> np.ndarray:
    """Kick the base along X and Y at v0 (m/s), step with zero actuation, return (base_x, base_y)."""
    d = ph.data
    n_base = len(ph.base_joints)
    d.qvel[:n_base] = v0
    if isinstance(ph, Contact1DPhysics):
        d.qvel[1] = -v0  # end-effector at rest in the world: nothing pushes it
    mujoco.mj_forward(ph.model, d)
    n = int(round(10.0 / n_periods_hz / ph.model.opt.timestep))
    x = np.empty((n, n_base))
    zero = (0.0,) * len(ph.arm_joints)
    for i in range(n):
        ph.step(zero, 1)
        assert ph.contact_force == 0.0, "the tip touched the wall"
        x[i] = ph.base_position()
    return x


def _lock_arm(ph: RigPhysics) -> None:
    """Hold the arm rigid on the platform: a huge viscous lock on both hinges.

    MuJoCo's Euler integrator treats joint damping implicitly, so b = 1e6 N m s/rad is stable
    and drives the relative joint velocity to ~(coupling torque)/b ~ 1e-5 rad/s.
    """
    for name in ph.arm_joints:
        ph.model.dof_damping[ph.model.joint(name).dofadr[0]] = 1e6


@pytest.mark.parametrize(("m_b", "k_b"), [(15.0, 37500.0), (12.0, 2.0e4)])
def test_base_frequency_1d(m_b, k_b):
    """With zero actuator force the base alone rings at sqrt(k_b/m_b)/2pi (the end-effector
    on a force actuator adds no mass to the base mode)."""
    ph = Contact1DPhysics()
    ph.set_parameters(PhysicsParameters(wall_stiffness=1e5, wall_damping=0.0, wall_position_offset=1.0,
                                        base_mass=m_b, base_stiffness=k_b, base_damping=0.0, ee_mass=EE_MASS))
    ph.reset((0.0,))
    expected_hz = math.sqrt(k_b / m_b) / (2.0 * math.pi)
    x = _ring_base(ph, expected_hz)
    assert zero_crossing_frequency(x[:, 0], ph.model.opt.timestep) / expected_hz == pytest.approx(1.0, abs=0.02)


def test_base_frequency_2dof_arm_rigid():
    """With the arm held rigid the platform rings at sqrt(k_b / (m_platform + m_arm1 + m_arm2))/2pi
    along both axes (Table 4.1 masses; the rigid arm only translates with the platform)."""
    k_b = 3.0e4
    ph = RigPhysics()
    ph.set_parameters(PhysicsParameters(wall_stiffness=1e5, wall_damping=0.0, wall_position_offset=0.01,
                                        base_mass=PLATFORM_MASS, base_stiffness=k_b, base_damping=0.0))
    ph.reset(CONTACT_JOINT_ANGLES_RAD)
    _lock_arm(ph)
    expected_hz = math.sqrt(k_b / CARRIED_MASS) / (2.0 * math.pi)
    x = _ring_base(ph, expected_hz, v0=0.03)
    dt = ph.model.opt.timestep
    for axis in (0, 1):
        assert zero_crossing_frequency(x[:, axis], dt) / expected_hz == pytest.approx(1.0, abs=0.02)


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
@pytest.mark.parametrize("seed", [3, 4])
def test_reported_base_frequency_matches_measured(env_id, seed):
    """info["params"]["base_natural_frequency_hz"] of a randomized episode is the frequency
    the base actually rings at (arm held rigid on the 2-DOF rig, base damping pinned to 0)."""
    env = gym.make(env_id, sensor_noise=False).unwrapped
    _, info = env.reset(seed=seed, options={"base_damping_ratio": 0.0, "wall_position_offset": 0.01})
    ph = env.physics
    reported = info["params"]["base_natural_frequency_hz"]
    # the mass the springs carry, from the MuJoCo model itself (platform subtree, or the base alone)
    if isinstance(ph, RigPhysics):
        _lock_arm(ph)
        carried = sum(ph.model.body(n).mass[0] for n in ("platform", "arm1", "arm2"))
    else:
        carried = float(ph.model.body("base").mass[0])
    expected_hz = math.sqrt(info["params"]["base_stiffness"] / carried) / (2.0 * math.pi)
    assert reported == pytest.approx(expected_hz, rel=1e-9)
    x = _ring_base(ph, reported, v0=0.03)
    assert zero_crossing_frequency(x[:, 0], ph.model.opt.timestep) / reported == pytest.approx(1.0, abs=0.02)


# ---------------------------------------------------------------------------------------
# Kinematics: closed form vs MuJoCo
# ---------------------------------------------------------------------------------------
def test_planar_arm_matches_mujoco():
    """Tip position, Jacobian, mass matrix and task-space inertia of PlanarArm against
    MuJoCo's site position, mj_jacSite and mj_fullM (arm block) at random poses and base
    offsets; and the physics' own tip readout against the site position."""
    rng = np.random.default_rng(0)
    ph = RigPhysics()
    m, d = ph.model, ph.data
    platform = m.body("platform").id
    for _ in range(8):
        q = rng.uniform(-math.pi, math.pi, size=2)
        d.qpos[:] = [*rng.uniform(-0.01, 0.01, size=2), *q]
        mujoco.mj_forward(m, d)
        site = d.site("ft_sensor").xpos
        np.testing.assert_allclose(ARM.tip_position(*q), (site - d.xpos[platform])[:2], atol=1e-12)
        np.testing.assert_allclose(ph.tip_position(), site[:2], atol=1e-12)
        jac = _site_jacobian(m, d)
        np.testing.assert_allclose(ARM.jacobian(*q), jac[:2, 2:4], atol=1e-12)
        np.testing.assert_allclose(jac[:2, :2], np.eye(2), atol=1e-12)  # base slides move the tip 1:1
        mass = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, mass)
        np.testing.assert_allclose(ARM.mass_matrix(*q), mass[2:4, 2:4], rtol=1e-9, atol=1e-12)
        if abs(math.sin(q[1])) > 0.2:  # away from the elbow singularity
            j = jac[:2, 2:4]
            expected = np.linalg.inv(j @ np.linalg.solve(mass[2:4, 2:4], j.T))
            np.testing.assert_allclose(ARM.task_space_inertia(*q), expected, rtol=1e-8)


@pytest.mark.parametrize("physics_cls", [Contact1DPhysics, RigPhysics])
def test_wall_force_acts_at_the_tip_along_minus_x(physics_cls):
    """The wall surface sits at the tip's X in the nominal contact pose plus the offset; the
    readout's penetration is the F/T site's X minus that, and the generalized force applied is
    J_site^T (-F, 0, 0) with F = k_w d + b_w d' (site position, J and d' from MuJoCo)."""
    rng = np.random.default_rng(1)
    ph = physics_cls()
    k_w, b_w, offset = 2.0e4, 30.0, 0.0005
    ph.set_parameters(PhysicsParameters(wall_stiffness=k_w, wall_damping=b_w, wall_position_offset=offset,
                                        base_mass=12.0, base_stiffness=3e4, base_damping=50.0, ee_mass=EE_MASS))
    m, d = ph.model, ph.data
    nominal_pose = (0.0,) if physics_cls is Contact1DPhysics else CONTACT_JOINT_ANGLES_RAD
    ph.reset(nominal_pose)
    wall_x = d.site("ft_sensor").xpos[0] + offset
    assert d.xpos[m.body("wall").id][0] == pytest.approx(wall_x, abs=1e-12)  # the drawn wall agrees
    pressed = (0.004,) if physics_cls is Contact1DPhysics else ARM.inverse_kinematics(CONTACT_TIP[0] + 0.004, CONTACT_TIP[1])
    for _ in range(5):
        ph.reset(pressed)
        d.qvel[:] = rng.uniform(-0.02, 0.02, size=m.nv)
        ph.step((0.0,) * len(ph.arm_joints), 3)  # a few steps so the state is a genuinely simulated one
        mujoco.mj_forward(m, d)
        jac = _site_jacobian(m, d)
        depth = d.site("ft_sensor").xpos[0] - wall_x
        assert depth > 0.0
        assert ph.penetration == pytest.approx(depth, abs=1e-12)
        force = k_w * depth + b_w * float(jac[0] @ d.qvel)
        assert ph.contact_force == pytest.approx(force, rel=1e-9)
        np.testing.assert_allclose(d.qfrc_applied, jac.T @ np.array([-force, 0.0, 0.0]), rtol=1e-9, atol=1e-9)


# ---------------------------------------------------------------------------------------
# Timestep convergence
# ---------------------------------------------------------------------------------------
STEP_RESPONSE_BASELINE = {"FSMMContact-v0": "robust_force_fig4_7", "FSMMContact1D-v0": "robust_force_1d"}


def _step_response_force_trace(env_id: str, timestep_s: float, k_w: float) -> np.ndarray:
    """Contact-force step response as in report Figs 4.7-4.9: the tip starts touching the wall
    (no impact), the robust force-based baseline holds the preload, the target steps at 1 s."""
    from fsmm_gym.baselines import load_baseline

    env = gym.make(env_id, physics_timestep_s=timestep_s, sensor_noise=False, randomize=False,
                   record_trace=True, initial_gap_m=0.0, controller=load_baseline(STEP_RESPONSE_BASELINE[env_id]))
    env.reset(seed=0, options={"wall_stiffness": k_w})
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    forces: list[float] = []
    truncated = False
    while not truncated:
        _, _, terminated, truncated, info = env.step(action)
        assert not terminated
        forces += info["trace"]["contact_force"]
    return np.asarray(forces)


@pytest.mark.parametrize("k_w", (1e3, 1e4, 1e5, 1e6))
@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_timestep_convergence(env_id, k_w):
    """Halving the physics timestep (0.5 -> 0.25 ms) changes the per-tick contact force of a
    closed-loop step response (whole 3 s episode, nominal parameters) by < 2% RMS of the force.

    An open-loop push from a gap is not a fit scenario: at 1e6 N/m it becomes a train of
    near-elastic bounces whose timing no timestep converges (measured 40% -> 6% -> 12% RMS
    change on successive halvings)."""
    coarse = _step_response_force_trace(env_id, 0.0005, k_w)
    fine = _step_response_force_trace(env_id, 0.00025, k_w)
    assert len(coarse) == len(fine) == 3000
    rms = math.sqrt(float(np.mean(fine**2)))
    assert rms > 5.0  # it really pressed on the wall (1e3 N/m in series with k_d takes a third of the target)
    rel = math.sqrt(float(np.mean((coarse - fine) ** 2))) / rms
    assert rel < 0.02, f"RMS change {rel:.4f} of the contact force when halving the timestep"


# ---------------------------------------------------------------------------------------
# Unilateral wall
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_wall_never_pulls(env_id):
    """Per physics step: force >= 0; force == 0 out of contact; and while the tip leaves the
    wall fast enough that k d + b d' < 0 the force is 0, not a pull. A strongly damped wall
    and a push that alternates in sign make the tip hit and leave the wall repeatedly."""
    env = gym.make(env_id, sensor_noise=False).unwrapped
    env.reset(seed=5, options={"wall_stiffness": 3e4, "wall_damping_ratio": 1.0})
    ph, m, d = env.physics, env.physics.model, env.physics.data
    k_w, b_w = env.params["wall_stiffness"], env.params["wall_damping"]
    n_base = len(ph.base_joints)
    n_out = n_in = n_clipped = 0
    for i in range(1500):
        push = 40.0 if i % 130 < 100 else -40.0
        jac = _site_jacobian(m, d)
        force = np.zeros(n_base)
        force[0] = push
        ph.step(tuple(jac[:n_base, n_base:].T @ force), 1)  # tau = J^T f: a tip force along X
        v = float(_site_jacobian(m, d)[0] @ d.qvel)
        f, pen = ph.contact_force, ph.penetration
        assert f >= 0.0
        if pen <= 0.0:
            assert f == 0.0
            n_out += 1
        elif k_w * pen + b_w * v < 0.0:
            assert f == 0.0
            n_clipped += 1
        else:
            assert f == pytest.approx(k_w * pen + b_w * v, rel=1e-9)
            n_in += 1
        fx_on_tip = float(np.linalg.lstsq(_site_jacobian(m, d).T, d.qfrc_applied, rcond=None)[0][0])
        assert fx_on_tip <= 1e-9  # the applied generalized force is a push on the tip along -X
    assert n_out > 50 and n_in > 50 and n_clipped > 0, (n_out, n_in, n_clipped)


@pytest.mark.parametrize("env_id", fsmm_gym.ENV_IDS)
def test_env_contact_force_unilateral_under_random_actions(env_id):
    env = gym.make(env_id, record_trace=True)
    rng = np.random.default_rng(7)
    for seed in range(3):
        env.reset(seed=seed)
        for _ in range(60):
            _, _, terminated, _, info = env.step(rng.uniform(-1, 1, size=env.action_space.shape).astype(np.float32))
            assert min(info["trace"]["contact_force"]) >= 0.0
            assert info["in_contact"] == (info["contact_force"] > 0.0)
            if info["penetration"] <= 0.0:
                assert info["contact_force"] == 0.0
            assert not terminated


# ---------------------------------------------------------------------------------------
# Divergence
# ---------------------------------------------------------------------------------------
DIVERGING = [
    pytest.param("FSMMContact-v0", {"wall_stiffness": 1e9, "wall_damping": 1e7}, id="2dof-k1e9-b1e7"),
    pytest.param("FSMMContact-v0", {"wall_stiffness": 1e9}, id="2dof-k1e9"),
    pytest.param("FSMMContact1D-v0", {"wall_stiffness": 1e9, "wall_damping": 1e7, "ee_mass": 0.1}, id="1d-k1e9-b1e7-m0.1"),
    pytest.param("FSMMContact1D-v0", {"wall_stiffness": 1e9, "wall_damping": 1e7}, id="1d-k1e9-b1e7"),
    pytest.param("FSMMContact1D-v0", {"wall_stiffness": 1e9}, id="1d-k1e9"),
]


@pytest.mark.parametrize(("env_id", "options"), DIVERGING)
def test_divergence_terminates_cleanly(env_id, options):
    """A wall far beyond the explicit integrator's stability limit (w dt = sqrt(k/m) dt >> 2)
    blows up on contact: the episode must end with diverged=True, finite obs and reward."""
    env = gym.make(env_id)
    obs, _ = env.reset(seed=1, options=options)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    action[0] = 1.0
    for _ in range(300):
        obs, reward, terminated, truncated, info = env.step(action)
        assert np.all(np.isfinite(obs)) and math.isfinite(reward)
        if terminated or truncated:
            break
    assert terminated and not truncated, f"no divergence detected in {info['time_s']} s"
    assert info["diverged"] is True
    assert env.observation_space.contains(obs)
