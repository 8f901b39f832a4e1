name: standard
env_id: FSMMContactAcquisition-v0
description: >-
  The leaderboard of FSMMContactAcquisition-v0 (approach from 0.5-5 cm, touch and regulate; 4
  s): 40 episodes with every parameter randomized and a 13-point log-spaced wall-stiffness sweep
  1e3-1e6 N/m at the nominal rig (randomize=False; sensor noise on). 40 randomized episodes
  rather than the 200 of FSMMContact-v0, so that the standard run of every shipped entry on
  every task stays within 10 minutes on 2 cores (docs/suite.md). Seeds 20,000,000+ (task index 2
  in docs/suite.md: 20,000,000 + the seed of the same part of FSMMContact-v0's suite), disjoint
  from every other suite of every task.
parts:
  randomized: {episodes: 40, seed: 20010000}
  stiffness_sweep:
    seed: 20020000
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 13}}
