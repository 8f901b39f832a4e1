"""The two-link kinematics, written once in compiled code (fsmm_gym.sim.kinematics), against
independent calculations, and the law's quasi-static task-space model evaluated by it inside
the compiled law (no round trip to Python) on the documented schedule (``REFRESH_RAD``)."""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from fsmm_gym.baselines import load_baseline
from fsmm_gym.batch.kernel import torque_map
from fsmm_gym.sim.kinematics import A_L1, A_L2, arm_constants, mass_matrix, point_jacobian, task_space_inertia, tip_position
from fsmm_gym.control.law import REFRESH_RAD, T_INERTIA, T_JAC, T_QREF, LawRuntime
from fsmm_gym.sim.physics import MODEL_RIG, RigPhysics
from fsmm_gym.sim.rig import LAB_ARM

ARM = arm_constants(LAB_ARM)
L1, L2 = ARM[A_L1], ARM[A_L2]
# poses away from the elbow singularity (sin q2 = 0), where M~ is finite
POSES = [(0.3, 1.2), (-1.0, 2.5), (2.0, -0.7), (-2.8, -1.9), (0.9, 0.4)]


def _mujoco_at(q: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's tip Jacobian (mj_jacSite, arm columns) and arm mass block (mj_fullM) of the rig model at ``q``."""
    ph = RigPhysics()
    m, d = ph.model, ph.data
    d.qpos[:] = [0.003, -0.002, *q]
    mujoco.mj_forward(m, d)
    jac, mass = np.zeros((3, m.nv)), np.zeros((m.nv, m.nv))
    mujoco.mj_jacSite(m, d, jac, None, m.site("ft_sensor").id)
    mujoco.mj_fullM(m, d, mass)
    return jac[:2, 2:4], mass[2:4, 2:4]


def _relative(value: np.ndarray, expected: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(value) - expected)) / np.max(np.abs(expected)))


@pytest.mark.parametrize("q", POSES)
def test_jacobian_is_the_derivative_of_the_tip_position(q):
    """Central differences of ``tip_position`` (step 1e-6 rad) give ``point_jacobian`` with r2 = l2."""
    h = 1e-6
    fd = np.zeros((2, 2))
    for j in range(2):
        dq = np.zeros(2)
        dq[j] = h
        plus = tip_position(0.0, 0.0, L1, L2, q[0] + dq[0], q[1] + dq[1])
        minus = tip_position(0.0, 0.0, L1, L2, q[0] - dq[0], q[1] - dq[1])
        fd[:, j] = (np.array(plus) - np.array(minus)) / (2.0 * h)
    assert _relative(np.reshape(point_jacobian(L1, L2, *q), (2, 2)), fd) < 1e-8


@pytest.mark.parametrize("q", POSES)
def test_jacobian_mass_matrix_and_task_space_inertia_match_mujoco(q):
    """J, M and M~ = (J M^-1 J^T)^-1 of the compiled closed forms against MuJoCo's mj_jacSite and
    mj_fullM on the rig model, within 1e-9 relative."""
    jac, mass = _mujoco_at(q)
    assert _relative(np.reshape(point_jacobian(L1, L2, *q), (2, 2)), jac) < 1e-9
    m11, m12, m22 = mass_matrix(ARM, q[1])
    assert _relative([[m11, m12], [m12, m22]], mass) < 1e-9
    t11, t12, t22 = task_space_inertia(ARM, *q)
    assert _relative([[t11, t12], [t12, t22]], np.linalg.inv(jac @ np.linalg.solve(mass, jac.T))) < 1e-9


def test_task_space_inertia_is_not_finite_at_the_elbow_singularity():
    """A stretched arm (q2 = 0) has no finite M~ (det J = l1 l2 sin q2 = 0): NaN or inf, not an exception."""
    assert not np.isfinite(task_space_inertia(ARM, 0.4, 0.0)).all()


@pytest.mark.parametrize("q", POSES[:3])
def test_torque_map_is_the_transpose_of_mujocos_jacobian(q):
    """The compiled torque map gives tau = J^T f with J from MuJoCo (below the torque limits)."""
    jac, _ = _mujoco_at(q)
    force, tau = np.array([3.0, -2.0]), np.zeros(2)
    consts = np.array([L1, L2, *LAB_ARM.torque_limits_nm])
    assert not torque_map(MODEL_RIG, force, np.array(q), consts, tau)
    np.testing.assert_allclose(tau, jac.T @ force, rtol=1e-9, atol=1e-12)


def _rig_law():
    core = gym.make("FSMMContact-v0", controller=load_baseline("robust_force_fig4_7")).unwrapped.core
    return core.law, core.rig_spec, core.meas.shape[1]


def test_the_law_reevaluates_its_task_model_only_after_a_joint_moved_past_refresh_rad():
    """The compiled law evaluates J and M~ at the measured joints on its first command, keeps them
    while every joint stays within REFRESH_RAD of that evaluation, and re-evaluates past it."""
    law, spec, width = _rig_law()
    runtime = LawRuntime(law, spec)
    meas = np.zeros((1, width))
    q0 = np.array(POSES[0])
    meas[0, :2] = q0
    runtime.commands(meas)
    row = runtime.task_model[0]
    np.testing.assert_array_equal(row[T_QREF:T_QREF + 2], q0)
    np.testing.assert_array_equal(row[T_JAC:T_JAC + 4], point_jacobian(L1, L2, *q0))
    t11, t12, t22 = task_space_inertia(ARM, *q0)
    np.testing.assert_array_equal(row[T_INERTIA:T_INERTIA + 4], [t11, t12, t12, t22])
    meas[0, 1] = q0[1] + 0.9 * REFRESH_RAD
    runtime.commands(meas)
    np.testing.assert_array_equal(row[T_QREF:T_QREF + 2], q0)  # within REFRESH_RAD: kept
    meas[0, 1] = q0[1] + 1.1 * REFRESH_RAD
    runtime.commands(meas)
    np.testing.assert_array_equal(row[T_QREF:T_QREF + 2], meas[0, :2])  # past it: re-evaluated here
    t11, t12, t22 = task_space_inertia(ARM, *meas[0, :2])
    np.testing.assert_array_equal(row[T_INERTIA:T_INERTIA + 4], [t11, t12, t12, t22])


def test_the_batched_core_reevaluates_the_task_model_in_place_as_the_arm_moves():
    """Over steps with random residuals (the arm moves), every slot's task model holds J and M~
    of the compiled kinematics at the joints of its last evaluation, and it was re-evaluated
    many times: the kernel refreshed it in place, without returning to Python."""
    env = gym.make_vec("FSMMContact-v0", num_envs=3, vectorization_mode="vector_entry_point",
                       controller=load_baseline("robust_force_fig4_7"))
    env.reset(seed=3)
    rng = np.random.default_rng(3)
    core = env.unwrapped.core
    evaluations = set()
    for _ in range(20):
        env.step(rng.uniform(-1, 1, (3, core.action_size)).astype(np.float32))
        for b in range(3):
            qref = core.task_model[b, T_QREF:T_QREF + 2]
            t11, t12, t22 = task_space_inertia(ARM, *qref)
            np.testing.assert_array_equal(core.task_model[b, T_INERTIA:T_INERTIA + 4], [t11, t12, t12, t22])
            evaluations.add((b, *qref.tolist()))
    assert len(evaluations) > 3 * 10  # re-evaluated as the arm moved (over 10 times per slot on average)
