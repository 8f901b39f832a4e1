# Residual PPO with an energy tank on the residual (issue 12 ablation, passivity): ppo_small_residual.yaml
# with a 0.02 J tank (fsmm_gym.control.passivity): the residual's net work on the arm stays below 0.02 J plus
# what it dissipated; a held correction costs nothing. The tank level is observed.
algo: ppo                       # must equal --algo
env_id: FSMMContact-v0          # the 2-DOF rig; the eval suite runs the same env
env_kwargs:                     # passed to the env; a leaderboard entry of this model needs the same
  residual_scale: 8.0           # N per axis: less authority for the residual to add loop gain; still ~3x the base's typical error (14% of 15-40 N)
  residual_energy_tank_j: 0.02  # J: ~60% of an 8 N correction on the softest wall (8^2/(2 * 1e3 N/m) = 0.032 J)
n_envs: 8                       # episodes per batched step; 8 x 256 = the 2048-step rollout of ppo.yaml
n_timesteps: 272000             # as the shipped ppo_small_residual runs (~4 min each)
eval_suite: validation          # 46 fixed-seed episodes, seeds disjoint from standard/test
eval_freq: 20480                # every 10 rollouts
checkpoint_freq: 20480          # at most a few seconds of work lost on an interruption
keep_checkpoints: 2             # PPO checkpoints are just the model (~100 kB)
torch_threads: 1                # one thread is faster than two for 64-unit nets on 2 cores
env_threads: 2                  # threads stepping the sub-envs (at most the CPUs): same numbers, faster
policy: MlpPolicy               # the observation is a flat 9-vector
policy_kwargs:                  # SB3 policy network options
  net_arch: [64, 64]            # SB3's PPO default size; separate actor and critic nets
  activation_fn: tanh           # SB3's PPO default
  log_std_init: -1.0            # initial std 0.37: residual noise ~7 N instead of 20 N, keeps the base stable early
  ortho_init: true              # SB3/PPO default initialization
hyperparams:                    # keyword arguments of the SB3 class (checked against its signature)
  learning_rate: 3.0e-4         # PPO default
  n_steps: 256                  # per env: 8 x 256 = 2048 transitions per rollout, ~7 episodes
  batch_size: 512               # 4 minibatches per epoch (ppo.yaml: 16 of 128)
  n_epochs: 10                  # PPO default reuse of each rollout
  gamma: 0.98                   # horizon ~50 steps = 0.5 s: spans the 5-10 Hz base modes and the settle
  gae_lambda: 0.95              # PPO default bias/variance trade-off
  clip_range: 0.2               # PPO default
  ent_coef: 0.0                 # no entropy bonus: a bounded residual needs little exploration
  vf_coef: 0.5                  # PPO default
  max_grad_norm: 0.5            # PPO default
