"""Predicted unstable wall-stiffness ranges of analytical entries, from two linear models.

* **Sampled model of the rig** (the leaderboard's main prediction): the env's own nominal
  model linearized about its contact pose (2-DOF: base X, Y and both joints,
  ``fsmm_gym.validation.rig``; 1-D: the Fig 3.2 plant, ``fsmm_gym.validation.sampled``), closed
  with the law as the env runs it (held command, Tustin filters, 1 kHz, explicit wall at the
  physics step) and the nominal wall damping; a stiffness is unstable when a closed-loop
  eigenvalue leaves the unit circle (growth rate ``sigma > 0``). With an elastic wall its edges
  matched the simulated ones to about 1 % (``bench/theory_vs_sim.py``). The leaderboard's
  ``stable`` metric is stricter near an edge: it also counts a ringing that decays with a time
  constant above about 1.4 s as sustained (``fsmm_gym.evaluation.metrics``), so a sweep point
  just inside a predicted-stable range can be measured unstable.
* **The report's 1-D approximation** (section 3.3): ``T(s)`` of the law with ``m`` the nominal
  tip mass the controllers assume (``RigSpec.nominal_tip_mass``: 10 kg in 1-D, the task-space
  inertia M~_xx = 8.75 kg at the 2-DOF contact pose) and ``G_b`` the nominal base
  (``1/(m_c s^2 + b_b s + k_b)``), continuous time; on the rig it misplaces the critical
  stiffness by tens of percent (the tip is free along the wall, the base's Y mode couples in).
"""

from __future__ import annotations

import math

import gymnasium as gym

from fsmm_gym import analysis
from fsmm_gym.evaluation.entries import Entry

STIFFNESS_SPAN_N_PER_M = (1e2, 1e7)  # where the ranges are searched
Ranges = list[tuple[float, float]]


def nominal_one_dof_model(env_id: str) -> tuple[float, object]:
    """``(m, G_b)`` of the 1-D approximation of an env's nominal rig."""
    env = gym.make(env_id).unwrapped
    r = env.space.ranges
    carried = env.contact_model.carried_mass(r["base_mass"].nominal)
    G_b = analysis.modal_base_transfer_function(carried, r["base_natural_frequency_hz"].nominal,
                                                r["base_damping_ratio"].nominal)
    m = env.rig_spec.nominal_tip_mass
    env.close()
    return m, G_b


def sampled_model_ranges(controller: object, env_id: str) -> Ranges:
    """Unstable ranges (N/m) of the sampled linear model of an env's nominal rig under ``controller``."""
    from fsmm_gym import validation as V

    env = gym.make(env_id, randomize=False, sensor_noise=False).unwrapped
    p = env.reset(seed=0)[1]["params"]
    m_wall, dt, physics_dt = env.contact_model.wall_reference_mass(env.space), env.control_dt, env.model.opt.timestep
    env.close()

    def unstable(k: float) -> bool:
        b_w = 2.0 * p["wall_damping_ratio"] * math.sqrt(k * m_wall)
        if env_id == "FSMMContact1D-v0":
            plant = V.OneDofContact(m=p["ee_mass"], m_b=p["base_mass"], b_b=p["base_damping"],
                                    k_b=p["base_stiffness"], k_w=k, b_w=b_w)
            return V.growth_rate(controller, plant, dt, physics_dt, integrator="euler")[0] > 0.0
        rig = V.RigContact(k_w=k, b_w=b_w, base_mass=p["base_mass"], base_stiffness=p["base_stiffness"],
                           base_damping=p["base_damping"])
        return V.rig_growth_rate(controller, rig, dt, physics_dt, integrator="euler")[0] > 0.0

    lo, hi = STIFFNESS_SPAN_N_PER_M
    edges = V.stiffness_edges(unstable, lo, hi, n_grid=41, rtol=1e-3)
    return V.edges_to_ranges(edges, unstable(lo), lo, hi)


def predicted_unstable_ranges(entry: Entry, env_id: str) -> tuple[Ranges | None, Ranges | None]:
    """``(sampled rig model, report 1-D approximation)`` unstable ranges (N/m) of a baseline entry;
    ``(None, None)`` for learned entries (no linear model)."""
    from fsmm_gym.baselines import load_baseline

    if entry.kind != "baseline" or not entry.baseline:
        return None, None
    controller = load_baseline(entry.baseline)
    m, G_b = nominal_one_dof_model(env_id)
    one_dof = analysis.unstable_stiffness_ranges(controller.admittance(m, G_b), *STIFFNESS_SPAN_N_PER_M)
    return sampled_model_ranges(controller, env_id), one_dof
