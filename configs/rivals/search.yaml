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
# Law searches (base: a configs/baselines law; grid: fsmm_gym.baselines.retune axes), on FSMMContact-v0 and
# every task of the suite: each setting must be predicted stable on the walls of stability_check's band by the
# sampled model of the nominal rig (the gate's check); one that is not is not run and ranks last. The grids were
# laid out from that analysis alone (no episode): the position-based law's stable bandwidths lie about 0.5-1.4x
# the Fig 4.9 tuning's (2x is unstable from 6.5e5 N/m, 0.25x from 2e4 N/m), D(s)'s about 0.25-1.4x Fig 4.5's
# (2x is unstable below 6e3 N/m).
robust_position_tuned:
  out: results/rivals/robust_position_search.json
  base: robust_position_fig4_9       # Q(s) and the PD servo kept as in Fig 4.9
  stability_check: {env_id: FSMMContact-v0, walls_n_per_m: [1.0e+3, 1.0e+6]}   # as configs/gap/grid.yaml's
  grid:
    k_d: [10.0, 100.0, 1000.0, 3947.8]                 # N/m; 3947.8 is Fig 4.9's
    bandwidth_scale: [0.5, 0.7, 1.0, 1.2, 1.4]
accel_feedback_tuned:
  out: results/rivals/accel_feedback_search.json
  base: accel_feedback_fig4_5        # D(s)'s corner a = 2 rad/s kept
  stability_check: {env_id: FSMMContact-v0, walls_n_per_m: [1.0e+3, 1.0e+6]}   # as configs/gap/grid.yaml's
  grid:
    k_d: [10.0, 100.0, 1000.0, 1974.0]                 # N/m; 1974 is Fig 4.5's
    bandwidth_scale: [0.25, 0.5, 0.7, 1.0, 1.4]
