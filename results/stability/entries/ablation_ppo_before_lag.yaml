name: ablation_ppo_before_lag
kind: sb3
algo: ppo
baseline: robust_force_fig4_7
models:
  - models/ppo_before_lag_robust_force/seed0/model.zip
env_kwargs: {residual_scale: 8.0, residual_entry: before_lag_inverse}
description: "Ablation (issue 12): residual PPO with the residual in front of the robust law's Q^-1 (configs/agents/ppo_before_lag.yaml), 1 seed, 272k steps, selected on validation"
