# Issue 19: the variable-impedance SAC scheduling b_d and k_d of the task's tuned law (robust_force_tuned_force_tracking,
# train with --base robust_force_tuned_force_tracking) instead of the printed Fig. 4.7 law. Everything else is
# sac_variable_impedance_tuned_force_tracking.yaml: the choice of the search configs/sweeps/sac_variable_impedance_force_tracking.yaml
# (learning rate 3e-4, max_damping_rate 1000 N*s/m per s), made on the printed law's base and not searched again here.
# The default box (b_d 100-1000 N*s/m, k_d 10-2000 N/m) holds the tuned law's (879.6, 100), and every frozen impedance
# of it is stable on the nominal rig at walls 1e3-1e6 N/m (fsmm_gym.evaluation.impedance_bounds, 7 x 7 grid).
algo: sac
env_id: FSMMForceTracking-v0
env_kwargs:
  action_mode: variable_impedance
  effort_weight: 0.0
  impedance_bounds:
    max_damping_rate: 1000.0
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
  learning_rate: 0.0003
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
