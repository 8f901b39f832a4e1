# Issue 19's variable-impedance SAC (round five) trained on FSMMSurfaceFollow-v0 (configs/agents/sac_variable_impedance_surface_follow.yaml,
# 100k steps, 3 seeds; each selected on the task's validation suite).
name: sac_variable_impedance_surface_follow
kind: sb3
algo: sac
baseline: robust_force_fig4_7
models:
  - models/sac_variable_impedance_surface_follow/seed0/model.zip
  - models/sac_variable_impedance_surface_follow/seed1/model.zip
  - models/sac_variable_impedance_surface_follow/seed2/model.zip
env_kwargs: {action_mode: variable_impedance, effort_weight: 0.0}
description: SAC setting the robust force-based law's b_d and k_d, trained on FSMMSurfaceFollow-v0 (3 seeds, 100k steps each)
