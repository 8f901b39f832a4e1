# Issue 19's learned row on FSMMLayeredWall-v0 with its hyperparameters searched: residual PPO (configs/agents/ppo_integral_tuned_layered_wall.yaml,
# chosen by configs/sweeps/ppo_integral_layered_wall.yaml on the validation suite; 3 seeds) on the task's tuned law. Written by scripts/sweep_choice.py.
name: residual_ppo_integral_tuned_layered_wall
kind: sb3
algo: ppo
baseline: robust_force_tuned_layered_wall
models:
- models/ppo_integral_tuned_layered_wall/seed0/model.zip
- models/ppo_integral_tuned_layered_wall/seed1/model.zip
- models/ppo_integral_tuned_layered_wall/seed2/model.zip
env_kwargs:
  residual_scale: 2.0
  force_error_integral_observation: true
description: Residual PPO on FSMMLayeredWall-v0's tuned law, hyperparameters searched
  (env_kwargs.residual_scale 2, hyperparams.learning_rate 0.001; 3 seeds, 300k steps
  each)
