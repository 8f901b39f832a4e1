name: quick
env_id: FSMMBaseShaker-v0
description: >-
  FSMMBaseShaker-v0 (hold 20-30 N while a shaker drives the base near its mode; 6 s), CI-sized:
  6 randomized episodes and a 4-point wall-stiffness sweep 1e3-1e6 N/m at the nominal rig. Seeds
  30,000,000+ (task index 3 in docs/suite.md: 30,000,000 + the seed of the same part of
  FSMMContact-v0's suite), disjoint from every other suite of every task.
parts:
  randomized: {episodes: 6, seed: 30000100}
  stiffness_sweep:
    seed: 30000200
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 4}}
