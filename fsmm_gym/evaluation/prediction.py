"""Predicted unstable wall-stiffness ranges of analytical entries (1-D theory of the rig).

The 1-D contact model of the rig (report section 3.3): ``m`` the nominal tip mass the
controllers assume (``RigSpec.nominal_tip_mass``: 10 kg in 1-D, the task-space inertia
M~_xx = 8.75 kg at the 2-DOF contact pose) and ``G_b`` the nominal base
(``1/(m_c s^2 + b_b s + k_b)`` with the mass the base springs carry and the nominal
frequency and damping ratio of ``configs/randomization``).
"""

from __future__ import annotations

import gymnasium as gym

from fsmm_gym import analysis
from fsmm_gym.evaluation.entries import Entry

STIFFNESS_SPAN_N_PER_M = (1e2, 1e7)  # where the ranges are searched


def nominal_one_dof_model(env_id: str) -> tuple[float, object]:
    """``(m, G_b)`` of the 1-D approximation of an env's nominal rig."""
    env = gym.make(env_id).unwrapped
    r = env.space.ranges
    carried = env.model.carried_mass(r["base_mass"].nominal)
    G_b = analysis.modal_base_transfer_function(carried, r["base_natural_frequency_hz"].nominal,
                                                r["base_damping_ratio"].nominal)
    m = env.rig_spec.nominal_tip_mass
    env.close()
    return m, G_b


def predicted_unstable_ranges(entry: Entry, env_id: str) -> list[tuple[float, float]] | None:
    """Unstable ranges (N/m) of a baseline entry's 1-D admittance; None for learned entries."""
    from fsmm_gym.baselines import load_baseline

    if entry.kind != "baseline" or not entry.baseline:
        return None
    m, G_b = nominal_one_dof_model(env_id)
    T = load_baseline(entry.baseline).admittance(m, G_b)
    return analysis.unstable_stiffness_ranges(T, *STIFFNESS_SPAN_N_PER_M)
