# Report Fig 4.6: the Fig 4.5 controller, with Q(s) = (0.01s + 1)/(0.1s + 1) switched in at t = 1 s
# (bumpless: Q^-1 starts from the steady state of its input at the switch). The env's target
# force also steps at t = 1 s by default (force_step_time_s).
controller: robust_force_based
description: Fig 4.6 force-based impedance control, Q switched in at t = 1 s
parameters: {m_d: 50.0, b_d: 439.8, k_d: 1974.0, tau1: 0.01, tau2: 0.1, q_enable_time_s: 1.0, task_dim: 2}
