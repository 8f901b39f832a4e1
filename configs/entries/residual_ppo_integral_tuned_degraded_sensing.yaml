# Issue 19's learned row on FSMMDegradedSensing-v0 with its hyperparameters searched: residual PPO (configs/agents/ppo_integral_tuned_degraded_sensing.yaml,
# chosen by configs/sweeps/ppo_integral_degraded_sensing.yaml on the validation suite; 3 seeds) on the task's tuned law. Written by scripts/sweep_choice.py.
name: residual_ppo_integral_tuned_degraded_sensing
kind: sb3
algo: ppo
baseline: robust_force_tuned_degraded_sensing
models:
- models/ppo_integral_tuned_degraded_sensing/seed0/model.zip
- models/ppo_integral_tuned_degraded_sensing/seed1/model.zip
- models/ppo_integral_tuned_degraded_sensing/seed2/model.zip
env_kwargs:
  residual_scale: 4.0
  force_error_integral_observation: true
description: Residual PPO on FSMMDegradedSensing-v0's tuned law, hyperparameters searched
  (env_kwargs.residual_scale 4, hyperparams.learning_rate 0.003; 3 seeds, 300k steps
  each)
