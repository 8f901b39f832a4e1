name: test
env_id: FSMMDegradedSensing-v0
description: >-
  Held-out suite of FSMMDegradedSensing-v0: the protocol of standard with seeds that nothing
  uses for tuning or training, and a 13-point sweep 1.5e3-8e5 N/m off the points of standard.
  Seeds 60,000,000+ (task index 6 in docs/suite.md: 60,000,000 + the seed of the same part of
  FSMMContact-v0's suite), disjoint from every other suite of every task.
parts:
  randomized: {episodes: 40, seed: 60900000}
  stiffness_sweep:
    seed: 60910000
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.5e+3, stop: 8.0e+5, num: 13}}
