# Issue 19's learned row on FSMMSurfaceFollow-v0: residual PPO with the integrated force error observed, trained on
# the task itself (configs/agents/ppo_integral_surface_follow.yaml, 300k steps per seed, selected on the task's
# validation suite) on top of the task's tuned law; elsewhere it runs as transfer where its spaces fit.
name: residual_ppo_integral_surface_follow
kind: sb3
algo: ppo
baseline: robust_force_tuned_surface_follow
models:
  - models/ppo_integral_surface_follow/seed0/model.zip
  - models/ppo_integral_surface_follow/seed1/model.zip
  - models/ppo_integral_surface_follow/seed2/model.zip
env_kwargs: {residual_scale: 8.0, force_error_integral_observation: true}
description: Residual PPO (integrated force error observed) trained on FSMMSurfaceFollow-v0 over its tuned law (3 seeds, 300k steps each)
