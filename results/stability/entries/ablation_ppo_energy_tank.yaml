name: ablation_ppo_energy_tank
kind: sb3
algo: ppo
baseline: robust_force_fig4_7
models:
  - models/ppo_energy_tank_robust_force/seed0/model.zip
  - models/ppo_energy_tank_robust_force/seed1/model.zip
  - models/ppo_energy_tank_robust_force/seed2/model.zip
env_kwargs: {residual_scale: 8.0, residual_energy_tank_j: 0.02}
description: "Ablation (issue 12): residual PPO with a 0.02 J energy tank on the residual (configs/agents/ppo_energy_tank.yaml), 3 seeds, 272k steps each, selected on validation"
