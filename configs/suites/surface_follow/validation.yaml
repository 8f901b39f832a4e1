name: validation
env_id: FSMMSurfaceFollow-v0
description: >-
  Model selection on FSMMSurfaceFollow-v0 during training (disjoint from standard and test): 20
  randomized episodes and a 6-point wall-stiffness sweep 1e3-1e6 N/m at the nominal rig. Seeds
  50,000,000+ (task index 5 in docs/suite.md: 50,000,000 + the seed of the same part of
  FSMMContact-v0's suite), disjoint from every other suite of every task.
parts:
  randomized: {episodes: 20, seed: 50050000}
  stiffness_sweep:
    seed: 50060000
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 6}}
