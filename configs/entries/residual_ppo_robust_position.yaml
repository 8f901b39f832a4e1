name: residual_ppo_robust_position
kind: sb3
algo: ppo
baseline: robust_position_fig4_9
models:
  - models/ppo_robust_position/seed0/model.zip
  - models/ppo_robust_position/seed1/model.zip
  - models/ppo_robust_position/seed2/model.zip
env_kwargs: {residual_scale: 20.0}
description: Residual PPO on robust position-based impedance control (3 training seeds, 100k steps each)
