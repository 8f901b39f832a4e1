# Issue 19's variable-impedance SAC on FSMMForceTracking-v0 scheduling b_d and k_d of the task's tuned law
# (robust_force_tuned_force_tracking) instead of the printed Fig. 4.7 law: configs/agents/sac_variable_impedance_on_tuned_force_tracking.yaml,
# the hyperparameters that configs/sweeps/sac_variable_impedance_force_tracking.yaml chose on the printed law's base; 3 seeds.
name: sac_variable_impedance_on_tuned_force_tracking
kind: sb3
algo: sac
baseline: robust_force_tuned_force_tracking
models:
  - models/sac_variable_impedance_on_tuned_force_tracking/seed0/model.zip
  - models/sac_variable_impedance_on_tuned_force_tracking/seed1/model.zip
  - models/sac_variable_impedance_on_tuned_force_tracking/seed2/model.zip
env_kwargs: {action_mode: variable_impedance, effort_weight: 0.0, impedance_bounds: {max_damping_rate: 1000.0}}
description: SAC setting b_d and k_d of FSMMForceTracking-v0's tuned robust force-based law (learning rate 3e-4, max_damping_rate 1000 from the search on the printed law; 3 seeds, 100k steps each)
