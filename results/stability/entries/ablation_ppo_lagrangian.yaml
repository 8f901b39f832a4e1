name: ablation_ppo_lagrangian
kind: sb3
algo: ppo
baseline: robust_force_fig4_7
models:
  - models/ppo_lagrangian_robust_force/seed0/model.zip
env_kwargs: {residual_scale: 20.0}
description: "Ablation (issue 12): residual PPO trained with configs/agents/ppo_lagrangian.yaml, 1 seed, 309k steps (stopped at 307k), selected on validation"
