name: residual_sac_robust_force
kind: sb3
algo: sac
baseline: robust_force_fig4_7
models:
  - models/sac_robust_force/seed0/model.zip
  - models/sac_robust_force/seed1/model.zip
  - models/sac_robust_force/seed2/model.zip
env_kwargs: {residual_scale: 20.0}
description: Residual SAC on robust force-based impedance control (3 training seeds, 40k steps each)
