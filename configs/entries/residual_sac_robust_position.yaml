name: residual_sac_robust_position
kind: sb3
algo: sac
baseline: robust_position_fig4_9
models:
  - models/sac_robust_position/seed0/model.zip
  - models/sac_robust_position/seed1/model.zip
  - models/sac_robust_position/seed2/model.zip
env_kwargs: {residual_scale: 20.0}
description: Residual SAC on robust position-based impedance control (3 training seeds, 40k steps each)
