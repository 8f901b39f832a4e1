# Written by scripts/tune_rival.py from results/rivals/accel_feedback_search.json: the search's choice on FSMMForceTracking-v0
# (kd1000-bw0.25: best of its 20 settings on the 40 training episodes, stability rate 0.850,
# IQM relative force error 0.346). Not in the report.
controller: acceleration_feedback
description: force-based law with base-acceleration feedback D(s) tuned for FSMMForceTracking-v0 (kd1000-bw0.25; scripts/tune_rival.py)
parameters: {m_d: 800.0, b_d: 1759.2, k_d: 1000.0, a: 2.0, task_dim: 2}
