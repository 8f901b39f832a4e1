# Issue 19's hyperparameter search of the residual PPO on FSMMContactAcquisition-v0 (fsmm sweep --config this file),
# with the budget of the analytical rows: 20 settings (the tuned laws' 20 gain settings), one training seed each
# at the shipped per-seed budget (300k steps, ~1.3 CPU-minutes), selected on the task's validation suite by the
# leaderboard's rule; the chosen setting is then trained with seeds 0-2 (agents/models/ppo_integral_tuned_<task>).
name: ppo_integral_contact_acquisition
algo: ppo
base: robust_force_tuned_contact_acquisition   # the task's tuned law, as the shipped residual PPO
agent_config: ppo_integral_contact_acquisition # everything the search leaves alone
timesteps: 300000
seeds: [0]
eval_suite: validation          # the task's own validation suite (seeds apart from standard/stress)
eval_freq: 20480                # as the agent config: every 10 rollouts
search: grid
max_concurrent_trials: 2        # one trial per core
space:
  hyperparams.learning_rate: [1.0e-4, 3.0e-4, 1.0e-3, 3.0e-3]   # the shipped 3e-4 among them
  env_kwargs.residual_scale: [2.0, 4.0, 8.0, 16.0, 32.0]       # N per axis of residual; the shipped 8
