# Report Fig 4.7: the Fig 4.5 impedance with the lag filter Q(s) = (0.01s + 1)/(0.1s + 1) from the
# start (eq. 3.35). Q is the lag form of the figure captions and of the theory (tau1 < tau2); the
# text of section 4.2.1 prints it inverted (see NOTES.md).
controller: robust_force_based
description: Fig 4.7 robust force-based impedance control, Q from the start
parameters: {m_d: 50.0, b_d: 439.8, k_d: 1974.0, tau1: 0.01, tau2: 0.1, q_enable_time_s: 0.0, task_dim: 2}
