# Report Fig 4.9: robust position-based impedance control (eq. 3.58) with
# Q(s) = (0.01s + 1)/(0.1s + 1) from the start; impedance and servo as in Fig 4.8.
controller: robust_position_based
description: Fig 4.9 robust position-based impedance control, Q from the start
parameters: {m_d: 25.0, b_d: 439.82, k_d: 3947.8, b_s: 560.3, k_s: 25148.0, tau1: 0.01, tau2: 0.1, q_enable_time_s: 0.0, task_dim: 2}
