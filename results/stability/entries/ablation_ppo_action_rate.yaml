name: ablation_ppo_action_rate
kind: sb3
algo: ppo
baseline: robust_force_fig4_7
models:
  - models/ppo_action_rate_robust_force/seed0/model.zip
env_kwargs: {residual_scale: 20.0}
description: "Ablation (issue 12): residual PPO trained with configs/agents/ppo_action_rate.yaml, 1 seed, 270k steps, selected on validation"
