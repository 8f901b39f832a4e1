# Issue 19's hyperparameter search of the variable-impedance SAC on FSMMBaseShaker-v0 (fsmm sweep --config this
# file), with the budget of the analytical rows and of the residual PPO's search: 20 settings, one training seed
# each at the shipped per-seed budget (100k steps; ~6 CPU-minutes on a znver3, ~11 on a znver1), selected on the
# task's validation suite by the leaderboard's rule; the chosen setting is then trained with seeds 0-2.
# The axes: the learning rate, and the bound on how fast the impedance may move (ImpedanceBounds.max_damping_rate,
# N*s/m per s; with it the Kronander-Billard bound on the stiffness rate): the action's authority, as the residual
# scale is the residual PPO's. It must stay below 2 x the softest wall the bound is stated for (2000 N*s/m per s).
name: sac_variable_impedance_base_shaker
algo: sac
base: robust_force                        # the variable-impedance mode schedules b_d, k_d of this law
agent_config: sac_variable_impedance_base_shaker  # everything the search leaves alone
timesteps: 100000
seeds: [0]
eval_suite: validation                    # the task's own validation suite (seeds apart from standard/stress)
eval_freq: 10000                          # as the agent config: 10 candidates
search: grid
max_concurrent_trials: 2                  # one trial per core
space:
  hyperparams.learning_rate: [1.0e-4, 3.0e-4, 1.0e-3, 3.0e-3]   # the shipped 3e-4 among them
  env_kwargs.impedance_bounds:                                   # the shipped 100 among them
    - {max_damping_rate: 25.0}
    - {max_damping_rate: 100.0}
    - {max_damping_rate: 300.0}
    - {max_damping_rate: 1000.0}
    - {max_damping_rate: 1900.0}
