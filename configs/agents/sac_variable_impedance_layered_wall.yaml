# Issue 19's variable-impedance SAC on FSMMLayeredWall-v0: sac_variable_impedance.yaml (the agent sets b_d and
# k_d of the robust force-based law inside the analysed box under the Kronander-Billard rate bound)
# trained on the task itself, selected on the task's validation suite.
algo: sac                       # must equal --algo
env_id: FSMMLayeredWall-v0   # the task (issue 19); eval_suite is its own validation suite
env_kwargs:                     # passed to the env; a leaderboard entry of this model needs the same
  action_mode: variable_impedance  # action = (b_d, k_d) targets in [-1, 1]^2 over the default box
  effort_weight: 0.0            # the effort term is mean(action^2): no meaning when the action selects an impedance
n_envs: 8                       # episodes per batched step
n_timesteps: 100000             # issue 19's budget: ~5-6 CPU-minutes per seed here (limit 15)
eval_suite: validation          # the task's validation suite, seeds disjoint from its standard/test/stress
eval_freq: 10000                # 10 candidates over the budget
checkpoint_freq: 10000          # at most ~30 s of work lost on an interruption
keep_checkpoints: 2             # model + replay buffer: keep two
torch_threads: 1                # one thread is faster than two for 64-unit nets on 2 cores
env_threads: 2                  # threads stepping the sub-envs (at most the CPUs): same numbers, faster
policy: MlpPolicy               # the observation is a flat 11-vector (9 + the applied impedance)
policy_kwargs:                  # SB3 policy network options
  net_arch: [64, 64]            # small actor and critics: fast updates
  activation_fn: relu           # SB3's SAC default
hyperparams:                    # keyword arguments of the SB3 class (checked against its signature)
  learning_rate: 3.0e-4         # SB3/SAC paper default
  buffer_size: 100000           # the whole budget
  learning_starts: 1500         # 5 episodes of uniform impedance targets before the first update
  batch_size: 256               # SAC default
  tau: 0.005                    # SAC default target smoothing
  gamma: 0.98                   # horizon ~50 steps = 0.5 s
  train_freq: 4                 # collect 4 steps of each of the 8 envs (32 transitions) ...
  gradient_steps: 16            # ... then 16 updates: 0.5 updates per transition
  ent_coef: auto_0.1            # learned entropy weight, started at 0.1
  target_entropy: auto          # -dim(action) = -2
  use_sde: false                # plain Gaussian exploration
