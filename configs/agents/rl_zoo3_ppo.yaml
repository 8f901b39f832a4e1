# rl-zoo3 hyperparameters (its format: one block per env id) matching configs/agents/ppo.yaml:
#   python -m rl_zoo3.train --algo ppo --env FSMMContact-v0 --gym-packages fsmm_gym --conf-file configs/agents/rl_zoo3_ppo.yaml
#   python -m rl_zoo3.train --algo ppo --env FSMMContactResidual-v0 --gym-packages fsmm_gym.agents.zoo --conf-file configs/agents/rl_zoo3_ppo.yaml
FSMMContact-v0: &ppo
  n_timesteps: 1000000           # on-policy needs more samples than SAC
  policy: MlpPolicy              # the observation is a flat 9-vector
  n_envs: 1                      # one env: 2 cores, and the updates cost more than the env
  learning_rate: 3.0e-4          # PPO default
  n_steps: 2048                  # ~7 episodes per rollout
  batch_size: 128                # 16 minibatches per epoch
  n_epochs: 10                   # PPO default reuse of each rollout
  gamma: 0.98                    # horizon ~0.5 s: spans the 5-10 Hz base modes and the settle
  gae_lambda: 0.95               # PPO default
  clip_range: 0.2                # PPO default
  ent_coef: 0.0                  # no entropy bonus: a bounded action needs little exploration
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"   # small nets; initial std 0.37
  monitor_kwargs: "dict(info_keywords=('contact_force', 'target_force', 'diverged', 'reward_force_tracking', 'reward_vibration', 'reward_contact_loss', 'actuator_saturation_fraction'))"   # last-step info in the Monitor CSV
FSMMContactResidual-v0:
  <<: *ppo                       # the same agent ...
  env_kwargs: {baseline: robust_force_fig4_7, residual_scale: 20.0}   # ... as a residual (N per axis) on Fig 4.7's controller
