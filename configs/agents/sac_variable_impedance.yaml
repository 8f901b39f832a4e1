# SAC in the variable-impedance action mode (issue 12): the action sets targets for the robust
# force-based law's damping b_d and stiffness k_d inside the analysed box (fsmm_gym.control.impedance,
# results/variable_impedance/bounds.md), approached under the Kronander-Billard rate bound; no
# force is added to the law's command. Otherwise sac_vec.yaml with a smaller budget.
algo: sac                       # must equal --algo
env_id: FSMMContact-v0          # the 2-DOF rig; the eval suite runs the same env
env_kwargs:                     # passed to the env; a leaderboard entry of this model needs the same
  action_mode: variable_impedance  # action = (b_d, k_d) targets in [-1, 1]^2 over the default box
  effort_weight: 0.0            # the effort term is mean(action^2): no meaning when the action selects an impedance
n_envs: 8                       # episodes per batched step
n_timesteps: 100000             # ~330 episodes of 3 s, ~5 min at ~350 steps/s
eval_suite: validation          # 46 fixed-seed episodes, seeds disjoint from standard/test/stress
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
