# Issue 19's residual PPO on FSMMDegradedSensing-v0: ppo_integral.yaml (8 N residual, the integrated force error
# observed) on the task itself, its residual added to the task's tuned law (fsmm train --base
# robust_force_tuned_degraded_sensing), evaluated on the task's validation suite for model selection.
algo: ppo                       # must equal --algo
env_id: FSMMDegradedSensing-v0   # the task (issue 19); eval_suite is its own validation suite
env_kwargs:                     # passed to the env; a leaderboard entry of this model needs the same
  residual_scale: 8.0           # N per axis: less authority for the residual to add loop gain; still ~3x the base's typical error (14% of 15-40 N)
  force_error_integral_observation: true  # + the integral of (F* - F measured)/50 N over the episode, s: the state of integral action
n_envs: 8                       # episodes per batched step; 8 x 256 = the 2048-step rollout of ppo.yaml
n_timesteps: 300000             # issue 19's budget per seed: ~2 CPU-minutes here (limit 15)
eval_suite: validation          # the task's validation suite, seeds disjoint from its standard/test/stress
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
