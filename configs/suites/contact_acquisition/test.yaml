name: test
env_id: FSMMContactAcquisition-v0
description: >-
  Held-out suite of FSMMContactAcquisition-v0: the protocol of standard with seeds that nothing
  uses for tuning or training, and a 13-point sweep 1.5e3-8e5 N/m off the points of standard.
  Seeds 20,000,000+ (task index 2 in docs/suite.md: 20,000,000 + the seed of the same part of
  FSMMContact-v0's suite), disjoint from every other suite of every task.
parts:
  randomized: {episodes: 40, seed: 20900000}
  stiffness_sweep:
    seed: 20910000
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.5e+3, stop: 8.0e+5, num: 13}}
