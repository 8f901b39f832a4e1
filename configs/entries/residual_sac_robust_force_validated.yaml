name: residual_sac_robust_force_validated
kind: sb3
algo: sac
baseline: robust_force_fig4_7
models:
  - models/sac_robust_force_validated/seed0/model.zip
  - models/sac_robust_force_validated/seed1/model.zip
  - models/sac_robust_force_validated/seed2/model.zip
env_kwargs: {residual_scale: 20.0}
description: >-
  Residual SAC on robust force-based impedance control, as residual_sac_robust_force but with
  the best checkpoint chosen on the 46-episode validation suite every 5k steps
  (configs/agents/sac_validated.yaml; 3 seeds, 40k steps each).
