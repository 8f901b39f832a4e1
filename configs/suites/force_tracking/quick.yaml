name: quick
env_id: FSMMForceTracking-v0
description: >-
  FSMMForceTracking-v0 (ramps, sines, chirps or multi-steps of the normal force; 6 s), CI-sized:
  6 randomized episodes and a 4-point wall-stiffness sweep 1e3-1e6 N/m at the nominal rig. Seeds
  10,000,000+ (task index 1 in docs/suite.md: 10,000,000 + the seed of the same part of
  FSMMContact-v0's suite), disjoint from every other suite of every task.
parts:
  randomized: {episodes: 6, seed: 10000100}
  stiffness_sweep:
    seed: 10000200
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 4}}
