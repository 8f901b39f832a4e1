# Issue 19's learned row on FSMMBaseShaker-v0 with its hyperparameters searched: residual PPO on robust_force_tuned_base_shaker
# (configs/agents/ppo_integral_force_reward_tuned_base_shaker.yaml, chosen by configs/sweeps/ppo_integral_force_reward_base_shaker.yaml on the validation suite; 3 seeds). Written by scripts/sweep_choice.py.
name: residual_ppo_integral_force_reward_tuned_base_shaker
kind: sb3
algo: ppo
baseline: robust_force_tuned_base_shaker
models:
- models/ppo_integral_force_reward_tuned_base_shaker/seed0/model.zip
- models/ppo_integral_force_reward_tuned_base_shaker/seed1/model.zip
- models/ppo_integral_force_reward_tuned_base_shaker/seed2/model.zip
env_kwargs:
  residual_scale: 16.0
  force_error_integral_observation: true
  vibration_weight: 0.0
description: Residual PPO on robust_force_tuned_base_shaker on FSMMBaseShaker-v0,
  hyperparameters searched (env_kwargs.residual_scale 16, env_kwargs.vibration_weight
  0; 3 seeds, 300k steps each)
