# Written by scripts/tune_rival.py from results/rivals/accel_feedback_search.json: the search's choice on FSMMDegradedSensing-v0
# (kd1000-bw1.4: best of its 20 settings on the 40 training episodes, stability rate 0.800,
# IQM relative force error 0.295). Not in the report.
controller: acceleration_feedback
description: force-based law with base-acceleration feedback D(s) tuned for FSMMDegradedSensing-v0 (kd1000-bw1.4; scripts/tune_rival.py)
parameters: {m_d: 25.510204081632658, b_d: 314.14285714285717, k_d: 1000.0, a: 2.0, task_dim: 2}
