# Written by scripts/tune_rival.py from results/rivals/accel_feedback_search.json: the search's choice on FSMMContact-v0
# (kd10-bw1: best of its 20 settings on the 40 training episodes, stability rate 1.000,
# IQM relative force error 0.020). Not in the report.
controller: acceleration_feedback
description: force-based law with base-acceleration feedback D(s) tuned for FSMMContact-v0 (kd10-bw1; scripts/tune_rival.py)
parameters: {m_d: 50.0, b_d: 439.8, k_d: 10.0, a: 2.0, task_dim: 2}
