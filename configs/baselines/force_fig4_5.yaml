# Report Fig 4.5: force-based impedance control (eq. 3.6), no Q(s): m_d = 50 kg, b_d = 439.8 N·s/m,
# k_d = 1974.0 N/m (1 Hz, damping ratio 0.7). On the 2-DOF rig M~ along X is ~8.75 kg (m/m_d ~ 0.175).
# In this sim (noise off, nominal rig) it is unstable on walls of 17.9-84 kN/m (rig; lightly damped above) and 52.8-905 kN/m (1-D env); see results/theory/.
controller: force_based
description: Fig 4.5 force-based impedance control without Q (unstable contact on stiff walls)
parameters: {m_d: 50.0, b_d: 439.8, k_d: 1974.0, task_dim: 2}
