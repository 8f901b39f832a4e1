name: standard
env_id: FSMMContact-v0
description: >-
  The leaderboard: 200 episodes with every parameter randomized (configs/randomization/
  fsmm_contact_v0.yaml) and a 13-point log-spaced wall-stiffness sweep 1e3-1e6 N/m at the
  nominal base (randomize=False; sensor noise on).
parts:
  randomized: {episodes: 200, seed: 10000}
  stiffness_sweep:
    seed: 20000
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 13}}
