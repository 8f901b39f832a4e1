name: test
env_id: FSMMLayeredWall-v0
description: >-
  Held-out suite of FSMMLayeredWall-v0: the protocol of standard with seeds that nothing uses
  for tuning or training, and a 13-point sweep 1.5e3-8e5 N/m off the points of standard. Seeds
  40,000,000+ (task index 4 in docs/suite.md: 40,000,000 + the seed of the same part of
  FSMMContact-v0's suite), disjoint from every other suite of every task.
parts:
  randomized: {episodes: 40, seed: 40900000}
  stiffness_sweep:
    seed: 40910000
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.5e+3, stop: 8.0e+5, num: 13}}
