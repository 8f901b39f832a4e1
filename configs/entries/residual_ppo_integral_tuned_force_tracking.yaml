# Issue 19's learned row on FSMMForceTracking-v0 with its hyperparameters searched: residual PPO (configs/agents/ppo_integral_tuned_force_tracking.yaml,
# chosen by configs/sweeps/ppo_integral_force_tracking.yaml on the validation suite; 3 seeds) on the task's tuned law. Written by scripts/sweep_choice.py.
name: residual_ppo_integral_tuned_force_tracking
kind: sb3
algo: ppo
baseline: robust_force_tuned_force_tracking
models:
- models/ppo_integral_tuned_force_tracking/seed0/model.zip
- models/ppo_integral_tuned_force_tracking/seed1/model.zip
- models/ppo_integral_tuned_force_tracking/seed2/model.zip
env_kwargs:
  residual_scale: 4.0
  force_error_integral_observation: true
description: Residual PPO on FSMMForceTracking-v0's tuned law, hyperparameters searched
  (env_kwargs.residual_scale 4, hyperparams.learning_rate 0.003; 3 seeds, 300k steps
  each)
