"""The simulator against the theory of report chapter 3 (and where the two part ways).

1-D env ``FSMMContact1D-v0`` at the report's example base (m = 10 kg, m_b = 15 kg,
k_b = 37500 N/m, b_b = 150 N·s/m: the env's nominal), noise off, not randomized, wall
damping pinned to 0, wall at its nominal place.

(a) Step responses: the simulated contact force (start on the wall with zero force, target
    10 N then 25 N from t = 1 s) against ``forced_response`` of the linear closed loop derived
    independently in ``fsmm_gym.validation`` (continuous time).
(b) Unstable wall-stiffness ranges: the sign of the simulated growth rate of a small
    perturbation about the contact equilibrium (``simulated_growth_rate``) at 5 % either side
    of each predicted edge.

What the continuous theory does not capture is the 1 kHz sampling (command held over the
period, Tustin filters, backward-difference encoder velocity: about half a period of delay)
and the env's semi-implicit Euler physics (0.5 ms: about a quarter period of lead). Where
that matters (stiff walls, and ranges so weakly unstable that a fraction of a millisecond
removes them) the tests check the simulator against the *sampled* linear loop
(``sampled_closed_loop(..., integrator="euler")``) and that the sampled loop tends to the
continuous theory as the period goes to zero. ``bench/theory_vs_sim.py`` writes the full
tables.
"""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import fsmm_gym  # noqa: F401  (registers the envs)
from fsmm_gym import analysis
from fsmm_gym import validation as S
from fsmm_gym.baselines import load_baseline
from fsmm_gym.evaluation.prediction import nominal_one_dof_model

ENV_1D, ENV_2DOF = "FSMMContact1D-v0", "FSMMContact-v0"
M, M_B, B_B, K_B = 10.0, 15.0, 150.0, 37500.0
G_B = analysis.base_transfer_function(M_B, B_B, K_B)
SPAN = (1e2, 1e7)
PRELOAD, TARGET, STEP_S = 10.0, 25.0, 1.0

warnings.filterwarnings("ignore", message=".*Unused output.*")


def controller(name: str):
    return S.example_controller(name) if name in S.FINITE_RANGE_EXAMPLES else load_baseline(name)


def plant(k_w: float) -> S.OneDofContact:
    return S.OneDofContact(m=M, m_b=M_B, b_b=B_B, k_b=K_B, k_w=k_w, b_w=0.0)


def simulate_step(ctrl, k_w: float, control_hz: float = 1000.0, physics_dt: float = 5e-4,
                  duration_s: float = 3.0) -> tuple[np.ndarray, np.ndarray]:
    """Contact force of a 1-D episode: on the wall with zero force at t = 0, target step at 1 s."""
    env = gym.make(ENV_1D, controller=ctrl, sensor_noise=False, randomize=False, record_trace=True,
                   initial_gap_m=0.0, control_frequency_hz=control_hz, physics_timestep_s=physics_dt,
                   agent_frequency_hz=10.0, force_step_time_s=STEP_S, max_episode_steps=int(round(10 * duration_s)))
    _, info = env.reset(options=dict(wall_stiffness=k_w, wall_damping=0.0, wall_position_offset=0.0,
                                     preload_force=PRELOAD, target_force=TARGET))
    assert info["params"]["base_stiffness"] == pytest.approx(K_B) and info["params"]["base_damping"] == pytest.approx(B_B)
    forces, terminated = S.zero_action_force_trace(env)
    env.close()
    assert not terminated, "the physics diverged"
    return np.arange(1, len(forces) + 1) / control_hz, forces


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


# -- the independent linear model agrees with the analysis module ---------------------------
@pytest.mark.parametrize("name", ["force_1d", "robust_force_1d", "accel_feedback_1d", "position_1d",
                                  "robust_position_1d"])
@pytest.mark.parametrize("k_w", [5e3, 5e4, 1e6])
def test_closed_loop_poles_are_the_contact_poles_of_the_admittance(name, k_w):
    """Derived from the blocks (plant + law + wall), the loop's poles include every root of
    den T + k_w num T of ``controller.admittance`` (the realization may hold extra, cancelled
    copies of a filter's pole), and the hand-derived closed form has the same F_c/F*."""
    c = controller(name)
    poles = np.linalg.eigvals(S.closed_loop(c, plant(k_w)).A)
    for z in analysis.contact_poles(c.admittance(M, G_B), k_w):
        assert np.min(np.abs(poles - z)) <= 1e-6 * max(1.0, abs(z))
    cl = S.closed_loop(c, plant(k_w))
    dc = float(np.squeeze(cl.dcgain())[0])
    closed_form = S.closed_form_force_tf(c, plant(k_w))
    for w in (1.0, 10.0, 50.0, 300.0):
        assert complex(np.asarray(cl(1j * w)).ravel()[0]) == pytest.approx(complex(closed_form(1j * w)), rel=1e-7)
    # steady force: F* k_w / (k_w + k_d + k_w k_d / k_b) for every law here (relative measurement)
    assert dc == pytest.approx(k_w / (k_w + c.k_d + k_w * c.k_d / K_B), rel=1e-9)


# -- (a) step responses ---------------------------------------------------------------------
STEP_CASES = [("force_1d", 2e4), ("robust_force_1d", 2e4), ("accel_feedback_1d", 2e4),
              ("position_1d", 5e3), ("robust_position_1d", 2e4)]


@pytest.mark.parametrize("name,k_w", STEP_CASES)
def test_step_response_matches_linear_closed_loop(name, k_w):
    """Simulated contact force = forced_response of the continuous linear loop within 2 % RMS.

    The whole 3 s episode is compared (the start from zero force and the step at 1 s); the
    tip never leaves the wall (the position-based kick of k_s F*/k_d = 64 N bounces the tip off
    walls of 1e4 N/m and stiffer, so that law is compared at 5e3 N/m). Measured at 1 kHz:
    0.12-0.68 % of the RMS force; after the step 0.02-0.11 N RMS.
    """
    t, F = simulate_step(controller(name), k_w)
    lin = S.step_response(controller(name), plant(k_w), t, PRELOAD, TARGET, STEP_S)["F_c"]
    assert np.all(F[t > 0.005] > 0.0) and np.all(lin[t > 0.005] > 0.0), "contact was lost"
    assert rms(F - lin) / rms(lin) < 0.02
    post = t >= STEP_S
    assert rms(F[post] - lin[post]) < 0.02 * (TARGET - PRELOAD)


@pytest.mark.parametrize("name,k_w", [("force_1d", 2e4), ("position_1d", 5e3)])
def test_step_response_residual_is_sampling(name, k_w):
    """The residual of the test above is the discretization, nothing else:

    * it shrinks with the control period (2 kHz: less than 0.6 of the 1 kHz residual);
    * the linear loop sampled as the env runs it (ZOH, Tustin, backward-difference velocity,
      semi-implicit Euler at 0.5 ms) reproduces the simulation to < 0.15 % RMS.
    """
    t1, F1 = simulate_step(controller(name), k_w, 1000.0)
    t2, F2 = simulate_step(controller(name), k_w, 2000.0)
    e1 = rms(F1 - S.step_response(controller(name), plant(k_w), t1, PRELOAD, TARGET)["F_c"])
    e2 = rms(F2 - S.step_response(controller(name), plant(k_w), t2, PRELOAD, TARGET)["F_c"])
    assert e2 < 0.6 * e1
    sys, x0 = S.sampled_closed_loop(controller(name), plant(k_w), 1e-3, 5e-4, integrator="euler")
    tk = 1e-3 * np.arange(len(F1) + 1)
    u = S.target_profile(tk + 1e-9, PRELOAD, TARGET, STEP_S)
    import control

    model = np.asarray(control.forced_response(sys, T=tk, U=u, X0=x0 * u[0]).outputs)[0][1:]
    assert rms(F1 - model) / rms(model) < 0.0015


# -- (b) unstable stiffness ranges ----------------------------------------------------------
def sim_sigma(ctrl, k_w: float, env_id: str = ENV_1D) -> float:
    g = S.simulated_growth_rate(ctrl, k_w, env_id=env_id)
    return math.inf if g.diverged else g.sigma


def assert_edge(name: str, k_edge: float, unstable_above: bool) -> None:
    lo, hi = sim_sigma(controller(name), 0.95 * k_edge), sim_sigma(controller(name), 1.05 * k_edge)
    if unstable_above:
        assert lo < 0.0 < hi, (name, k_edge, lo, hi)
    else:
        assert hi < 0.0 < lo, (name, k_edge, lo, hi)


@pytest.mark.parametrize("name", ["force_1d", "position_1d", "force_md20_1d"])
def test_lower_edge_matches_continuous_theory(name):
    """The critical stiffness of unstable_stiffness_ranges(admittance) holds within 5 % in the sim.

    force_1d 53.2 kN/m, position_1d 39.4 kN/m, force_md20_1d 44.0 kN/m: oscillations at
    50-57 rad/s, where one period of delay costs 3°; the simulated edges lie within 1.9 %.
    """
    ranges = analysis.unstable_stiffness_ranges(controller(name).admittance(M, G_B), *SPAN)
    assert ranges, name
    assert_edge(name, ranges[0][0], unstable_above=True)


def test_fig3_8_upper_edge_matches_continuous_theory():
    """The report's Fig 3.8 example: the upper edge (2.46 kN/m) holds within 5 % in the sim."""
    (lo, hi), = analysis.unstable_stiffness_ranges(controller("force_fig3_8_1d").admittance(M, G_B), *SPAN)
    assert lo == pytest.approx(1733, rel=1e-3) and hi == pytest.approx(2455, rel=1e-3)
    assert_edge("force_fig3_8_1d", hi, unstable_above=False)


def euler_sampled_edges(name: str) -> list[float]:
    c = controller(name)
    return S.stiffness_edges(lambda k: S.growth_rate(c, plant(k), 1e-3, 5e-4, integrator="euler")[0] > 0, *SPAN)


SAMPLED_EDGES = {  # edges of the sampled loop (1 kHz, Euler 0.5 ms) in [1e2, 1e7] N/m, to 1 %
    "force_1d": [53.3e3, 911e3],
    "position_1d": [40.2e3, 2.74e6],
    "force_md20_1d": [44.2e3, 102e3],
    "force_fig3_8_1d": [1.51e3, 2.56e3, 11.0e3],
    "robust_force_1d": [6.42e6],
    "robust_position_1d": [1.57e6],
    "accel_feedback_1d": [],
}


@pytest.mark.parametrize("name", sorted(SAMPLED_EDGES))
def test_simulated_edges_match_sampled_theory(name):
    """Every edge of the 1 kHz sampled linear loop is an edge of the simulator within 5 %.

    This is where the simulator and the continuous theory part ways: sampling adds damping
    to the stiff-wall contact mode of the laws whose force feedback gain m/m_d − 1 is < 0
    (closing force_1d's range at 0.91 MN/m, position_1d's at 2.7 MN/m, force_md20_1d's at
    102 kN/m instead of 129 kN/m) and removes it where the gain is > 0 (Fig 3.8's m/m_d = 10:
    a new range from 11 kN/m up; the robust laws, whose Q⁻¹ lifts the gain to
    (m/m_d)(τ2/τ1) − 1 = 1 at high frequency: unstable above 6.4 and 1.6 MN/m).
    """
    edges = euler_sampled_edges(name)
    assert len(edges) == len(SAMPLED_EDGES[name])
    for e, ref in zip(edges, SAMPLED_EDGES[name]):
        assert e == pytest.approx(ref, rel=0.01)
    c = controller(name)
    for e in edges:
        above = S.growth_rate(c, plant(e * 1.001), 1e-3, 5e-4, integrator="euler")[0] > 0
        assert_edge(name, e, unstable_above=above)


@pytest.mark.parametrize("name,k_max", [("force_1d", 1e7), ("force_md20_1d", 1e7), ("robust_force_1d", 1e7),
                                        ("accel_feedback_1d", 1e7), ("force_fig3_8_1d", 1e5)])
def test_sampled_theory_tends_to_continuous_theory(name, k_max):
    """As the period shrinks (10 µs, exact integration) the sampled loop's unstable ranges tend
    to those of unstable_stiffness_ranges(admittance) (edges within 2 %).

    For Fig 3.8's m/m_d = 10 the sampling range (from 6.2 kN/m at 1 ms) only moves up like
    1/dt (50 kN/m at 0.1 ms, 0.5 MN/m at 10 µs), so its comparison stops at 1e5 N/m."""
    c = controller(name)
    cont = analysis.unstable_stiffness_ranges(c.admittance(M, G_B), SPAN[0], k_max)
    fine = lambda k: S.growth_rate(c, plant(k), 1e-5, 1e-5)[0] > 0  # noqa: E731
    edges = S.stiffness_edges(fine, SPAN[0], k_max, n_grid=41)
    got = S.edges_to_ranges(edges, fine(SPAN[0]), SPAN[0], k_max)
    assert len(got) == len(cont)
    for (a, b), (c_lo, c_hi) in zip(got, cont):
        assert a == pytest.approx(c_lo, rel=0.02) and b == pytest.approx(c_hi, rel=0.02)
    if name == "force_fig3_8_1d":
        coarse = [S.stiffness_edges(lambda k, dt=dt: S.growth_rate(c, plant(k), dt, dt)[0] > 0, 3e3, 1e6, 31)[-1]
                  for dt in (1e-3, 1e-4)]
        assert coarse[1] > 5 * coarse[0]


def test_accel_feedback_range_is_too_weak_to_survive_sampling():
    """accel_feedback_1d: the theory's range 117-141 kN/m is unstable by at most 0.15 1/s, which
    a quarter of a millisecond of delay removes: the simulator is stable at its centre, as the
    sampled loop predicts, while the loop sampled at 1 µs is still (barely) unstable."""
    c = controller("accel_feedback_1d")
    (lo, hi), = analysis.unstable_stiffness_ranges(c.admittance(M, G_B), *SPAN)
    k = math.sqrt(lo * hi)
    assert 0.0 < S.growth_rate(c, plant(k))[0] < 0.2
    assert S.growth_rate(c, plant(k), 1e-6, 1e-6)[0] > 0.1
    assert S.growth_rate(c, plant(k), 1e-3, 5e-4, integrator="euler", omega_min=5.0)[0] < -0.2
    assert sim_sigma(c, k) < -0.2


@pytest.mark.parametrize("name", ["robust_force_1d", "robust_position_1d"])
def test_robust_laws_stable_below_the_sampling_limit(name):
    """No unstable range in theory; the simulator agrees at every decade 1e2-1e6 N/m (above,
    see test_simulated_edges_match_sampled_theory)."""
    assert analysis.unstable_stiffness_ranges(controller(name).admittance(M, G_B), *SPAN) == []
    for k in (1e2, 1e3, 1e4, 1e5, 1e6):
        assert sim_sigma(controller(name), k) < 0.0, k


# -- the 2-DOF rig: why the 1-D prediction is off -------------------------------------------
def test_rig_mass_matrix_matches_mujoco():
    env = gym.make(ENV_2DOF, randomize=False, initial_gap_m=0.0).unwrapped
    env.reset()
    ph = env.physics
    mujoco.mj_forward(ph.model, ph.data)
    full = np.zeros((4, 4))
    mujoco.mj_fullM(ph.model, ph.data, full)
    q = tuple(ph.data.qpos[2:4])
    assert np.allclose(full, S.rig_mass_matrix(q, env.params["base_mass"]), atol=1e-9)


def test_rig_linear_model_explains_force_fig4_5():
    """force_fig4_5 on the rig: 1-D theory unstable above 23.6 kN/m; the linearized rig above
    16.7 kN/m (its base Y mode, coupled through the arm, costs the difference: with the base
    locked in Y it is 23.6 kN/m again); sampled at 1 kHz with the env's integrator the stiff
    walls are stable again, so that at 1e5 N/m the contact rings with a decay of only ~0.4 1/s
    (the ±0.5 N the lead saw with sensor noise) and at 1e6 N/m it is plainly stable. The
    sampled rig model gives the simulated growth rates to 0.05 1/s."""
    c = load_baseline("force_fig4_5")
    m, G_b = nominal_one_dof_model(ENV_2DOF)
    assert analysis.unstable_stiffness_ranges(c.admittance(m, G_b), *SPAN)[0][0] == pytest.approx(23557, rel=1e-3)
    full = analysis.unstable_stiffness_ranges(S.rig_admittance(c, S.RigContact()), *SPAN)
    assert full[0][0] == pytest.approx(16707, rel=1e-3) and full[0][1] == SPAN[1]
    locked = analysis.unstable_stiffness_ranges(S.rig_admittance(c, S.RigContact(base_stiffness_y=1e12)), *SPAN)
    assert locked[0][0] == pytest.approx(23640, rel=1e-3)
    for k, sign in ((3e4, +1), (1e5, -1), (1e6, -1)):
        sim = sim_sigma(load_baseline("force_fig4_5"), k, ENV_2DOF)
        model = S.rig_growth_rate(c, S.RigContact(k_w=k), 1e-3, 5e-4, omega_min=5.0, integrator="euler")[0]
        assert sign * sim > 0.3 and sim == pytest.approx(model, abs=0.05), (k, sim, model)
        assert S.rig_growth_rate(c, S.RigContact(k_w=k), omega_min=5.0)[0] > 0.5  # continuous: unstable
