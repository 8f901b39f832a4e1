# Issue 19's learned row on FSMMBaseShaker-v0: residual PPO with the integrated force error observed, trained on
# the task itself (configs/agents/ppo_integral_base_shaker.yaml, 300k steps per seed, selected on the task's
# validation suite) on top of the task's tuned law; elsewhere it runs as transfer where its spaces fit.
name: residual_ppo_integral_base_shaker
kind: sb3
algo: ppo
baseline: robust_force_tuned_base_shaker
models:
  - models/ppo_integral_base_shaker/seed0/model.zip
  - models/ppo_integral_base_shaker/seed1/model.zip
  - models/ppo_integral_base_shaker/seed2/model.zip
env_kwargs: {residual_scale: 8.0, force_error_integral_observation: true}
description: Residual PPO (integrated force error observed) trained on FSMMBaseShaker-v0 over its tuned law (3 seeds, 300k steps each)
