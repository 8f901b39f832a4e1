# Written by scripts/tune_rival.py from results/rivals/accel_feedback_search.json: the search's choice on FSMMLayeredWall-v0
# (kd1000-bw1: best of its 20 settings on the 40 training episodes, stability rate 1.000,
# IQM relative force error 0.259). Not in the report.
controller: acceleration_feedback
description: force-based law with base-acceleration feedback D(s) tuned for FSMMLayeredWall-v0 (kd1000-bw1; scripts/tune_rival.py)
parameters: {m_d: 50.0, b_d: 439.8, k_d: 1000.0, a: 2.0, task_dim: 2}
