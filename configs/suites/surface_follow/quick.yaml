name: quick
env_id: FSMMSurfaceFollow-v0
description: >-
  FSMMSurfaceFollow-v0 (slide along a rough, patchy, tilted wall holding the force; 6 s),
  CI-sized: 6 randomized episodes and a 4-point wall-stiffness sweep 1e3-1e6 N/m at the nominal
  rig. Seeds 50,000,000+ (task index 5 in docs/suite.md: 50,000,000 + the seed of the same part
  of FSMMContact-v0's suite), disjoint from every other suite of every task.
parts:
  randomized: {episodes: 6, seed: 50000100}
  stiffness_sweep:
    seed: 50000200
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 4}}
