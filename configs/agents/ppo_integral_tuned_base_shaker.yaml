# Issue 19: the choice of the hyperparameter search configs/sweeps/ppo_integral_base_shaker.yaml (20 settings, seed 0,
# 300000 steps each, selected on the task's validation suite): p010-seed0, hyperparams.learning_rate 0.001, env_kwargs.residual_scale 2;
# validation stability 0.962, IQM rel. error 0.1394 (results/rivals/sweeps/ppo_integral_base_shaker.json). Written by scripts/sweep_choice.py.
algo: ppo
env_id: FSMMBaseShaker-v0
env_kwargs:
  residual_scale: 2.0
  force_error_integral_observation: true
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
