# SAC residual agent trained on 8 episodes stepped together in one batched core
# (fsmm_gym.envs.sb3.FSMMVecEnv); the update-to-data ratio of sac.yaml (0.5) is kept.
algo: sac                       # must equal --algo
env_id: FSMMContact-v0          # the 2-DOF rig; the eval suite runs the same env
env_kwargs:                     # passed to the env; a leaderboard entry of this model needs the same
  residual_scale: 20.0          # N per axis at the tip: |residual| <= 20 N, about half the largest target (40 N)
n_envs: 8                       # episodes per batched step
n_timesteps: 300000             # default budget: 1000 episodes of 3 s, ~35 min at 150 steps/s
eval_suite: quick               # 10 fixed-seed episodes (~5 s); test/standard stay held out
eval_freq: 10000                # ~33 training episodes between evaluations, ~3% of the time
checkpoint_freq: 10000          # at most ~1 min of work lost on an interruption
keep_checkpoints: 2             # model + replay buffer (~20 MB each at 200k transitions): keep two
torch_threads: 1                # one thread is faster than two for 64-unit nets on 2 cores
env_threads: 2                  # threads stepping the sub-envs (at most the CPUs): same numbers, faster
policy: MlpPolicy               # the observation is a flat 9-vector
policy_kwargs:                  # SB3 policy network options
  net_arch: [64, 64]            # small actor and critics: fast updates, model.zip ~200 kB
  activation_fn: relu           # SB3's SAC default
hyperparams:                    # keyword arguments of the SB3 class (checked against its signature)
  learning_rate: 3.0e-4         # SB3/SAC paper default, stable for small nets
  buffer_size: 200000           # holds 2/3 of the default budget: old, worse-policy data ages out
  learning_starts: 1500         # 5 episodes of uniform residuals before the first update
  batch_size: 256               # SAC default; cheap with 64-unit nets
  tau: 0.005                    # SAC default target smoothing
  gamma: 0.98                   # horizon ~50 steps = 0.5 s: spans the 5-10 Hz base modes and the settle
  train_freq: 4                 # collect 4 steps of each of the 8 envs (32 transitions) ...
  gradient_steps: 16            # ... then 16 updates: 0.5 updates per transition, as sac.yaml
  ent_coef: auto_0.1            # learned entropy weight, started at 0.1 (not 1) so random residuals shrink fast
  target_entropy: auto          # -dim(action) = -2
  use_sde: false                # plain Gaussian exploration; the residual is already bounded
