# The searches of issue 19's analytical rivals (scripts/tune_rival.py --entry NAME): per entry, a grid
# of its policy_kwargs, each setting run on the adaptation-gap gate's 40 training episodes of a task
# (configs/gap/grid.yaml's protocol) and ranked by the leaderboard's rule. Every grid has 20 settings:
# the budget of the gate's fixed law (20 tunings of the robust force-based law on the same episodes).
adaptive_robust_force:
  out: results/rivals/adaptive_search.json
  grid:                              # damping_ratio 0.7, forgetting_s 0.2 s: the entry's own
    stiffness_n_per_m: [10.0, 100.0, 1000.0, 2000.0]   # k_d, N/m
    bandwidth_hz: [0.5, 1.0, 2.0, 4.0, 8.0]            # the force loop's crossover, Hz
pi_robust_force_tuned:
  out: results/rivals/pi_search.json
  grid:                              # the PI loop on the task's tuned law (robust_force_tuned_<task>)
    kp: [0.0, 0.05, 0.1, 0.2]                          # N of residual per N of force error
    # N of residual per N·s of integrated error; the first grid, {0.25, 0.5, 1, 2, 4}, chose its lowest
    # value on tracking and layered wall at stability 0.75 and 0.85 (results/rivals/pi_search_first_grid.json)
    ki: [0.03, 0.1, 0.3, 1.0, 3.0]
