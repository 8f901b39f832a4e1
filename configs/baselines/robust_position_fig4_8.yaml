# Report Fig 4.8 as run: position-based impedance control with Q(s) = (0.01s + 1)/(0.1s + 1)
# switched in at t = 6.2 s (eq. 3.58). Needs an episode longer than the default 3 s
# (e.g. gym.make(..., max_episode_steps=800)).
controller: robust_position_based
description: Fig 4.8 position-based impedance control, Q switched in at t = 6.2 s
parameters: {m_d: 25.0, b_d: 439.82, k_d: 3947.8, b_s: 560.3, k_s: 25148.0, tau1: 0.01, tau2: 0.1, q_enable_time_s: 6.2, task_dim: 2}
