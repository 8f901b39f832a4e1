# Issue 19's learned row on FSMMSurfaceFollow-v0 with its hyperparameters searched: variable-impedance SAC (the agent sets b_d and k_d of robust_force_fig4_7)
# (configs/agents/sac_variable_impedance_tuned_surface_follow.yaml, chosen by configs/sweeps/sac_variable_impedance_surface_follow.yaml on the validation suite; 3 seeds). Written by scripts/sweep_choice.py.
name: sac_variable_impedance_tuned_surface_follow
kind: sb3
algo: sac
baseline: robust_force_fig4_7
models:
- models/sac_variable_impedance_tuned_surface_follow/seed0/model.zip
- models/sac_variable_impedance_tuned_surface_follow/seed1/model.zip
- models/sac_variable_impedance_tuned_surface_follow/seed2/model.zip
env_kwargs:
  action_mode: variable_impedance
  effort_weight: 0.0
  impedance_bounds:
    max_damping_rate: 1900.0
description: Variable-impedance SAC (the agent sets b_d and k_d of robust_force_fig4_7)
  on FSMMSurfaceFollow-v0, hyperparameters searched (env_kwargs.impedance_bounds max_damping_rate
  1900, hyperparams.learning_rate 0.003; 3 seeds, 100k steps each)
