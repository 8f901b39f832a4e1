# Report Fig 4.8 (before Q is added at t = 6.2 s): position-based impedance control (eqs. 3.42-3.44),
# m_d = 25 kg (the caption; section 4.2.2 says 20, but only 25 gives the stated 2 Hz and damping
# ratio 0.7 with b_d = 439.82 N·s/m, k_d = 3947.8 N/m), PD servo G_s = 560.3 s + 25148 (given numbers).
controller: position_based
description: Fig 4.8 position-based impedance control without Q (unstable contact on stiff walls)
parameters: {m_d: 25.0, b_d: 439.82, k_d: 3947.8, b_s: 560.3, k_s: 25148.0, task_dim: 2}
