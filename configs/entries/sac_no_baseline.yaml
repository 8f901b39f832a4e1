name: sac_no_baseline
kind: sb3
algo: sac
models:
  - models/sac_none/seed0/model.zip
  - models/sac_none/seed1/model.zip
  - models/sac_none/seed2/model.zip
env_kwargs: {residual_scale: 20.0}
description: Plain SAC commanding the tip force alone, no inner controller (reference row; 3 seeds, 40k steps)
