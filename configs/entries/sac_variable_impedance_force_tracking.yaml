# Issue 19's variable-impedance SAC trained on FSMMForceTracking-v0 (configs/agents/sac_variable_impedance_force_tracking.yaml,
# 100k steps, one seed in this round; selected on the task's validation suite).
name: sac_variable_impedance_force_tracking
kind: sb3
algo: sac
baseline: robust_force_fig4_7
models:
  - models/sac_variable_impedance_force_tracking/seed0/model.zip
env_kwargs: {action_mode: variable_impedance, effort_weight: 0.0}
description: SAC setting the robust force-based law's b_d and k_d, trained on FSMMForceTracking-v0 (1 seed, 100k steps)
