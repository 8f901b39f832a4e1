# Issue 19's learned row on FSMMBaseShaker-v0 with its hyperparameters searched: variable-impedance SAC (the agent sets b_d and k_d of robust_force_fig4_7)
# (configs/agents/sac_variable_impedance_tuned_base_shaker.yaml, chosen by configs/sweeps/sac_variable_impedance_base_shaker.yaml on the validation suite; 3 seeds). Written by scripts/sweep_choice.py.
name: sac_variable_impedance_tuned_base_shaker
kind: sb3
algo: sac
baseline: robust_force_fig4_7
models:
- models/sac_variable_impedance_tuned_base_shaker/seed0/model.zip
- models/sac_variable_impedance_tuned_base_shaker/seed1/model.zip
- models/sac_variable_impedance_tuned_base_shaker/seed2/model.zip
env_kwargs:
  action_mode: variable_impedance
  effort_weight: 0.0
  impedance_bounds:
    max_damping_rate: 1000.0
description: Variable-impedance SAC (the agent sets b_d and k_d of robust_force_fig4_7)
  on FSMMBaseShaker-v0, hyperparameters searched (env_kwargs.impedance_bounds max_damping_rate
  1000, hyperparams.learning_rate 0.0003; 3 seeds, 100k steps each)
