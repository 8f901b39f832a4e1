name: sac_variable_impedance_robust_force
kind: sb3
algo: sac
baseline: robust_force_fig4_7
models:
  - models/sac_variable_impedance_robust_force/seed0/model.zip
  - models/sac_variable_impedance_robust_force/seed1/model.zip
  - models/sac_variable_impedance_robust_force/seed2/model.zip
env_kwargs: {action_mode: variable_impedance, effort_weight: 0.0}
description: SAC setting the robust force-based law's damping and stiffness (action_mode variable_impedance, the analysed box and Kronander-Billard rate bound; configs/agents/sac_variable_impedance.yaml; 3 seeds, 100k steps each, selected on validation)
