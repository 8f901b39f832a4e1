name: ablation_ppo_small_residual
kind: sb3
algo: ppo
baseline: robust_force_fig4_7
models:
  - models/ppo_small_residual_robust_force/seed0/model.zip
env_kwargs: {residual_scale: 8.0}
description: "Ablation (issue 12): residual PPO trained with configs/agents/ppo_small_residual.yaml (residual_scale 8 N), 1 seed, 272k steps, selected on validation"
