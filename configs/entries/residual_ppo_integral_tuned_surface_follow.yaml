# Issue 19's learned row on FSMMSurfaceFollow-v0 with its hyperparameters searched: residual PPO on robust_force_tuned_surface_follow
# (configs/agents/ppo_integral_tuned_surface_follow.yaml, chosen by configs/sweeps/ppo_integral_surface_follow.yaml on the validation suite; 3 seeds). Written by scripts/sweep_choice.py.
name: residual_ppo_integral_tuned_surface_follow
kind: sb3
algo: ppo
baseline: robust_force_tuned_surface_follow
models:
- models/ppo_integral_tuned_surface_follow/seed0/model.zip
- models/ppo_integral_tuned_surface_follow/seed1/model.zip
- models/ppo_integral_tuned_surface_follow/seed2/model.zip
env_kwargs:
  residual_scale: 4.0
  force_error_integral_observation: true
description: Residual PPO on robust_force_tuned_surface_follow on FSMMSurfaceFollow-v0,
  hyperparameters searched (env_kwargs.residual_scale 4, hyperparams.learning_rate
  0.001; 3 seeds, 300k steps each)
