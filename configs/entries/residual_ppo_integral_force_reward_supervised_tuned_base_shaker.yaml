# Issue 19, round eleven: the base shaker's reward-searched residual PPO (residual_ppo_integral_force_reward_tuned_base_shaker,
# its three models unchanged) under a residual supervisor (fsmm_gym.control.supervisor: the residual is switched off for the
# rest of the episode once the high-passed F/T normal force rings above the threshold; the tuned law is the fallback). The
# threshold chosen by scripts/supervisor_choice.py on a design set of the task's stress suite
# (results/rivals/supervisor/base_shaker.json); no training.
name: residual_ppo_integral_force_reward_supervised_tuned_base_shaker
kind: sb3
algo: ppo
baseline: robust_force_tuned_base_shaker
models:
- models/ppo_integral_force_reward_tuned_base_shaker/seed0/model.zip
- models/ppo_integral_force_reward_tuned_base_shaker/seed1/model.zip
- models/ppo_integral_force_reward_tuned_base_shaker/seed2/model.zip
env_kwargs:
  residual_scale: 16.0
  force_error_integral_observation: true
  vibration_weight: 0.0
  residual_supervisor: {threshold_n: 1.2}
description: Residual PPO on robust_force_tuned_base_shaker on FSMMBaseShaker-v0, hyperparameters
  searched (env_kwargs.residual_scale 16, env_kwargs.vibration_weight 0), under a residual supervisor
  (threshold 1.2 N, chosen on a design set of stress episodes; the tuned law is the fallback); 3 seeds,
  300k steps each
