# Learning rate of residual SAC on robust force-based control (fsmm sweep --config this file).
# 3 learning rates x 2 seeds = 6 trials of 40k steps (~7 min each on one core: ~20 min on 2 cores).
name: sac_residual_lr           # experiment folder <--out>/sac_residual_lr; a plain name
algo: sac                       # sac or ppo
base: robust_force              # robust_force, robust_position or none (fsmm train --base)
agent_config: sac               # configs/agents name or YAML path: every setting the search leaves alone
timesteps: 40000                # env steps per trial, as the shipped residual SAC agents
seeds: [0, 1]                   # training seeds (< 100000), each crossed with every point of the space
eval_suite: validation          # objective: the leaderboard's model-selection suite, ranked by its rule
eval_freq: 10000                # evaluations per trial: 4; the best is the trial's model and score
search: grid                    # grid: every combination of the listed values; random: `samples` draws
search_seed: 0                  # seed of the random draws (random search)
max_concurrent_trials: 2        # one trial per core on this project's 2-core machine
space:                          # dotted keys into the agent config; grid: a list; random: {loguniform|uniform: [lo, hi]} or {choice: [...]}
  hyperparams.learning_rate: [1.0e-4, 3.0e-4, 1.0e-3]
