# Written by scripts/tune_rival.py from results/rivals/robust_position_search.json: the search's choice on FSMMDegradedSensing-v0
# (kd3947.8-bw0.7: best of its 20 settings on the 40 training episodes, stability rate 0.950,
# IQM relative force error 0.224). Not in the report.
controller: robust_position_based
description: robust position-based law tuned for FSMMDegradedSensing-v0 (kd3947.8-bw0.7; scripts/tune_rival.py)
parameters: {m_d: 51.020408163265316, b_d: 628.3142857142857, k_d: 3947.8, b_s: 560.3, k_s: 25148.0, tau1: 0.01, tau2: 0.1, q_enable_time_s: 0.0, task_dim: 2}
