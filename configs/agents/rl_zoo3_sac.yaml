# rl-zoo3 hyperparameters (its format: one block per env id) matching configs/agents/sac.yaml:
#   python -m rl_zoo3.train --algo sac --env FSMMContact-v0 --gym-packages fsmm_gym --conf-file configs/agents/rl_zoo3_sac.yaml
#   python -m rl_zoo3.train --algo sac --env FSMMContactResidual-v0 --gym-packages fsmm_gym.agents.zoo --conf-file configs/agents/rl_zoo3_sac.yaml
# rl-zoo3 evaluates with its own EvalCallback (mean return), not the quick suite; score its
# model with fsmm_gym.evaluation (an entry of kind sb3 with the same env_kwargs).
FSMMContact-v0: &sac
  n_timesteps: 300000            # default budget: 1000 episodes of 3 s
  policy: MlpPolicy              # the observation is a flat 9-vector
  learning_rate: 3.0e-4          # SAC default, stable for small nets
  buffer_size: 200000            # holds 2/3 of the budget: old, worse-policy data ages out
  learning_starts: 1500          # 5 episodes of uniform actions before the first update
  batch_size: 256                # SAC default; cheap with 64-unit nets
  tau: 0.005                     # SAC default target smoothing
  gamma: 0.98                    # horizon ~0.5 s: spans the 5-10 Hz base modes and the settle
  train_freq: 8                  # collect 8 steps between update batches ...
  gradient_steps: 4              # ... then 4 updates: 0.5 updates/step, ~2x faster on 2 cores
  ent_coef: auto_0.1             # learned entropy weight started at 0.1 so random actions shrink fast
  policy_kwargs: "dict(net_arch=[64, 64])"   # small actor and critics (rl-zoo3 evaluates this string)
  monitor_kwargs: "dict(info_keywords=('contact_force', 'target_force', 'diverged', 'reward_force_tracking', 'reward_vibration', 'reward_contact_loss', 'actuator_saturation_fraction'))"   # last-step info in the Monitor CSV
FSMMContactResidual-v0:
  <<: *sac                       # the same agent ...
  env_kwargs: {baseline: robust_force_fig4_7, residual_scale: 20.0}   # ... as a residual (N per axis) on Fig 4.7's controller
