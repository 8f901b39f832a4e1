# Issue 19, round nine: the base shaker's reward-searched residual PPO (residual_ppo_integral_force_reward_tuned_base_shaker)
# with its residual low-passed at 40 Hz (configs/agents/ppo_integral_force_reward_lowpass_tuned_base_shaker.yaml; the corner
# chosen by scripts/lowpass_choice.py on a design set of the task's stress suite, results/rivals/lowpass/base_shaker.json; 3 seeds).
name: residual_ppo_integral_force_reward_lowpass_tuned_base_shaker
kind: sb3
algo: ppo
baseline: robust_force_tuned_base_shaker
models:
- models/ppo_integral_force_reward_lowpass_tuned_base_shaker/seed0/model.zip
- models/ppo_integral_force_reward_lowpass_tuned_base_shaker/seed1/model.zip
- models/ppo_integral_force_reward_lowpass_tuned_base_shaker/seed2/model.zip
env_kwargs:
  residual_scale: 16.0
  force_error_integral_observation: true
  vibration_weight: 0.0
  residual_lowpass_hz: 40.0
description: Residual PPO on robust_force_tuned_base_shaker on FSMMBaseShaker-v0, hyperparameters
  searched (env_kwargs.residual_scale 16, env_kwargs.vibration_weight 0), its residual low-passed
  at 40 Hz (chosen on a design set of stress episodes); 3 seeds, 300k steps each
