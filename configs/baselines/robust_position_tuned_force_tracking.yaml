# Written by scripts/tune_rival.py from results/rivals/robust_position_search.json: the search's choice on FSMMForceTracking-v0
# (kd3947.8-bw1.4: best of its 20 settings on the 40 training episodes, stability rate 0.700,
# IQM relative force error 0.270). Not in the report.
controller: robust_position_based
description: robust position-based law tuned for FSMMForceTracking-v0 (kd3947.8-bw1.4; scripts/tune_rival.py)
parameters: {m_d: 12.755102040816329, b_d: 314.15714285714284, k_d: 3947.8, b_s: 560.3, k_s: 25148.0, tau1: 0.01, tau2: 0.1, q_enable_time_s: 0.0, task_dim: 2}
