name: ablation_ppo_lowpass
kind: sb3
algo: ppo
baseline: robust_force_fig4_7
models:
  - models/ppo_lowpass_robust_force/seed0/model.zip
  - models/ppo_lowpass_robust_force/seed1/model.zip
  - models/ppo_lowpass_robust_force/seed2/model.zip
env_kwargs: {residual_scale: 8.0, residual_lowpass_hz: 2.0}
description: "Ablation (issue 12): residual PPO with the residual low-passed at 2 Hz, below the contact band (configs/agents/ppo_lowpass.yaml), 3 seeds, 272k steps each, selected on validation"
