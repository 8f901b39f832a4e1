name: residual_ppo_robust_force
kind: sb3
algo: ppo
baseline: robust_force_fig4_7
models:
  - models/ppo_robust_force/seed0/model.zip
  - models/ppo_robust_force/seed1/model.zip
  - models/ppo_robust_force/seed2/model.zip
env_kwargs: {residual_scale: 20.0}
description: Residual PPO on robust force-based impedance control (3 training seeds, 100k steps each)
