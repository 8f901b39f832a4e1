# Issue 19's second search of the residual PPO on FSMMBaseShaker-v0 (fsmm sweep --config this file): the training
# reward's vibration weight x the residual's authority, from the first search's choice (ppo_integral_tuned_base_shaker:
# learning rate 1e-3). The env's default reward charges base acceleration (vibration_weight 1: |a_b|^2 per (1 m/s^2)^2,
# as much as a 100% force error); the shaker drives the base, so that term pulls against the force error the
# leaderboard scores. A probe (scripts/history_probe.py, one seed each) found that without it the same PPO halves
# its validation error. The same budget as every row: 20 settings, one training seed each at the shipped 300k steps,
# selected on the task's validation suite by the leaderboard's rule (stability first); the choice trained with seeds 0-2.
name: ppo_integral_force_reward_base_shaker
algo: ppo
base: robust_force_tuned_base_shaker   # the task's tuned law, as every residual PPO of the task
agent_config: ppo_integral_tuned_base_shaker  # everything the search leaves alone (the first search's choice)
timesteps: 300000
seeds: [0]
eval_suite: validation
eval_freq: 20480
search: grid
max_concurrent_trials: 2        # one trial per core
space:
  env_kwargs.vibration_weight: [0.0, 0.01, 0.03, 0.1, 0.3]   # the training reward's base-acceleration weight (env default 1)
  env_kwargs.residual_scale: [2.0, 4.0, 8.0, 16.0]            # N per axis of residual; the first search's 2 among them
