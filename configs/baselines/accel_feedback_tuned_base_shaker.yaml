# Written by scripts/tune_rival.py from results/rivals/accel_feedback_search.json: the search's choice on FSMMBaseShaker-v0
# (kd10-bw1.4: best of its 20 settings on the 40 training episodes, stability rate 0.650,
# IQM relative force error 0.293). Not in the report.
controller: acceleration_feedback
description: force-based law with base-acceleration feedback D(s) tuned for FSMMBaseShaker-v0 (kd10-bw1.4; scripts/tune_rival.py)
parameters: {m_d: 25.510204081632658, b_d: 314.14285714285717, k_d: 10.0, a: 2.0, task_dim: 2}
