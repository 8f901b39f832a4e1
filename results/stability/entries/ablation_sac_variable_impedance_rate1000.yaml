name: ablation_sac_variable_impedance_rate1000
kind: sb3
algo: sac
baseline: robust_force_fig4_7
models:
  - models/sac_variable_impedance_rate1000_robust_force/seed0/model.zip
  - models/sac_variable_impedance_rate1000_robust_force/seed1/model.zip
  - models/sac_variable_impedance_rate1000_robust_force/seed2/model.zip
env_kwargs: {action_mode: variable_impedance, effort_weight: 0.0, impedance_bounds: {max_damping_rate: 1000.0}}
description: "Ablation (issue 12): the first variable-impedance SAC, trained and run with a 10x faster damping rate bound (1000 N·s/m/s; configs/agents/sac_variable_impedance.yaml before the default became 100), 3 seeds, 100k steps each"
