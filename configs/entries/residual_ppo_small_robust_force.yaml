name: residual_ppo_small_robust_force
kind: sb3
algo: ppo
baseline: robust_force_fig4_7
models:
  - models/ppo_small_residual_robust_force/seed0/model.zip
  - models/ppo_small_residual_robust_force/seed1/model.zip
  - models/ppo_small_residual_robust_force/seed2/model.zip
env_kwargs: {residual_scale: 8.0}
description: Residual PPO on robust force-based impedance control with an 8 N residual bound (configs/agents/ppo_small_residual.yaml; 3 seeds, 272k steps each on the vector env, selected on validation)
