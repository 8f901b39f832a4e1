# 1-D example for FSMMContact1D-v0 (report Fig 3.2 model, m = 10 kg, G_b = 1/(15s^2 + 150s + 37500)).
# The report illustrates chapter 3 with normalized gains (m_d = 1, b_d = 1.4, k_d = 1, i.e. m/m_d = 10,
# 1 rad/s, damping ratio 0.7); at the 1 kHz sampled loop those chatter on a 1e6 N/m wall with or
# without Q, so the 1-D sets reuse the rig experiments' physical gains instead (1 Hz / 2 Hz,
# damping ratio 0.7; m/m_d = 0.2 / 0.4 with m = 10 kg). task_dim: 1 pins them to the 1-D env.
controller: robust_position_based
description: 1-D robust position-based impedance control (Fig 4.9 gains), Q from the start
parameters: {m_d: 25.0, b_d: 439.82, k_d: 3947.8, b_s: 560.3, k_s: 25148.0, tau1: 0.01, tau2: 0.1, q_enable_time_s: 0.0, task_dim: 1}
