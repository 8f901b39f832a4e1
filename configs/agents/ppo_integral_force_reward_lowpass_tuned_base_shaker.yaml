# Issue 19, round nine: the residual PPO of ppo_integral_force_reward_tuned_base_shaker.yaml (the base shaker's reward search's
# choice: vibration weight 0, 16 N residual) with its residual low-passed at 40 Hz (first order, at the 1 kHz control rate,
# between the action held over the 10 ms agent step and the force added to the tuned law). Why: that row's stress
# failures where the tuned law holds are mostly a sustained force ripple at 100 +- f and 200 +- f Hz (the shaker's f) on
# walls stiffer than it trained on (1e6-3e6 N/m): the zero-order hold's images of its 16 N residual (docs/rivals.md,
# round nine; this header was reworded after the seeds trained, so their meta.json's config_sha256 is the first
# wording's). The corner was chosen by
# scripts/lowpass_choice.py from {none, 20, 40, 80} Hz (one seed each, selected on validation as every row) on a design set,
# the stress suite's wide_base part (seeds 35,300,000+, disjoint from the stress screen's): of the corners whose failures
# where the tuned law holds are not significantly more than the other way (exact McNemar p >= 0.05), the lowest IQM
# (results/rivals/lowpass/base_shaker.json). The tuned laws' own search did not see that design set.
algo: ppo
env_id: FSMMBaseShaker-v0
env_kwargs:
  residual_scale: 16.0
  force_error_integral_observation: true
  vibration_weight: 0.0
  residual_lowpass_hz: 40.0
n_envs: 8
n_timesteps: 300000
eval_suite: validation
eval_freq: 20480
checkpoint_freq: 20480
keep_checkpoints: 2
torch_threads: 1
env_threads: 2                  # threads stepping the sub-envs (at most the CPUs): same numbers, faster
policy: MlpPolicy
policy_kwargs:
  net_arch:
  - 64
  - 64
  activation_fn: tanh
  log_std_init: -1.0
  ortho_init: true
hyperparams:
  learning_rate: 0.001
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.98
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
