# Issue 19's variable-impedance SAC (round five) trained on FSMMBaseShaker-v0 (configs/agents/sac_variable_impedance_base_shaker.yaml,
# 100k steps, 3 seeds; each selected on the task's validation suite).
name: sac_variable_impedance_base_shaker
kind: sb3
algo: sac
baseline: robust_force_fig4_7
models:
  - models/sac_variable_impedance_base_shaker/seed0/model.zip
  - models/sac_variable_impedance_base_shaker/seed1/model.zip
  - models/sac_variable_impedance_base_shaker/seed2/model.zip
env_kwargs: {action_mode: variable_impedance, effort_weight: 0.0}
description: SAC setting the robust force-based law's b_d and k_d, trained on FSMMBaseShaker-v0 (3 seeds, 100k steps each)
