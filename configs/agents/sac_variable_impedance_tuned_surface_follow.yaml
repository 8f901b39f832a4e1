# Issue 19: the choice of the hyperparameter search configs/sweeps/sac_variable_impedance_surface_follow.yaml (20 settings, seed 0,
# 100000 steps each, selected on the task's validation suite): p019-seed0, hyperparams.learning_rate 0.003, env_kwargs.impedance_bounds max_damping_rate 1900;
# validation stability 1.000, IQM rel. error 0.0070 (results/rivals/sweeps/sac_variable_impedance_surface_follow.json). Written by scripts/sweep_choice.py.
algo: sac
env_id: FSMMSurfaceFollow-v0
env_kwargs:
  action_mode: variable_impedance
  effort_weight: 0.0
  impedance_bounds:
    max_damping_rate: 1900.0
n_envs: 8
n_timesteps: 100000
eval_suite: validation
eval_freq: 10000
checkpoint_freq: 10000
keep_checkpoints: 2
torch_threads: 1
env_threads: 2                  # threads stepping the sub-envs (at most the CPUs): same numbers, faster
policy: MlpPolicy
policy_kwargs:
  net_arch:
  - 64
  - 64
  activation_fn: relu
hyperparams:
  learning_rate: 0.003
  buffer_size: 100000
  learning_starts: 1500
  batch_size: 256
  tau: 0.005
  gamma: 0.98
  train_freq: 4
  gradient_steps: 16
  ent_coef: auto_0.1
  target_entropy: auto
  use_sde: false
