# Written by scripts/write_tuned_entries.py from results/gap/gap.json (the gate's fixed choice): the search's choice on FSMMSurfaceFollow-v0
# (kd10-bw1-q2: best of its 20 settings on the 40 training episodes, stability rate 1.000,
# IQM relative force error 0.003). Not in the report.
controller: robust_force_based
description: robust force-based law tuned for FSMMSurfaceFollow-v0 (kd10-bw1-q2; scripts/write_tuned_entries.py)
parameters: {m_d: 50.0, b_d: 439.8, k_d: 10.0, tau1: 0.02, tau2: 0.2, q_enable_time_s: 0.0, task_dim: 2}
