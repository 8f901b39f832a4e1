# Ablation row of issue 12 (README "Learned controllers that keep stability"): the 8 N residual PPO
# with the integrated measured force error as an extra observation (configs/agents/ppo_integral.yaml).
name: ablation_ppo_integral
kind: sb3
algo: ppo
baseline: robust_force_fig4_7
models:
  - models/ppo_integral_robust_force/seed0/model.zip
  - models/ppo_integral_robust_force/seed1/model.zip
  - models/ppo_integral_robust_force/seed2/model.zip
env_kwargs: {residual_scale: 8.0, force_error_integral_observation: true}
description: Residual PPO, 8 N residual, with the integrated force error observed (3 seeds, 272k steps each, selected on validation)
