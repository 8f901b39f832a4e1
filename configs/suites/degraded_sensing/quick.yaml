name: quick
env_id: FSMMDegradedSensing-v0
description: >-
  FSMMDegradedSensing-v0 (the force step of FSMMContact-v0 with a delayed, low-passed, drifting
  F/T sensor; 3 s), CI-sized: 6 randomized episodes and a 4-point wall-stiffness sweep 1e3-1e6
  N/m at the nominal rig. Seeds 60,000,000+ (task index 6 in docs/suite.md: 60,000,000 + the
  seed of the same part of FSMMContact-v0's suite), disjoint from every other suite of every
  task.
parts:
  randomized: {episodes: 6, seed: 60000100}
  stiffness_sweep:
    seed: 60000200
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 4}}
