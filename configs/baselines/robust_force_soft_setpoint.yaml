# Not in the report: the Fig 4.7 robust force-based law with the set-point stiffness k_d lowered
# from 1974 to 10 N/m, the softest corner of the variable-impedance box (fsmm_gym.control.impedance),
# whose every frozen impedance keeps walls 1e3-1e6 N/m stable on the nominal rig
# (results/variable_impedance/bounds.md). At rest on a wall k_w the force is
# F*/(1 + k_d/k_w + k_d/k_b): k_d = 1974 costs 66% of the target on a 1e3 N/m wall, 10 N/m costs 1%.
# The fixed analytical reference for what a learned impedance schedule adds.
controller: robust_force_based
description: Fig 4.7 robust force-based impedance control with a soft set-point (k_d = 10 N/m; not in the report)
parameters: {m_d: 50.0, b_d: 439.8, k_d: 10.0, tau1: 0.01, tau2: 0.1, q_enable_time_s: 0.0, task_dim: 2}
