name: quick
env_id: FSMMLayeredWall-v0
description: >-
  FSMMLayeredWall-v0 (a force step on a punctured skin or a soft layer on a plate; 4 s),
  CI-sized: 6 randomized episodes and a 4-point wall-stiffness sweep 1e3-1e6 N/m at the nominal
  rig. Seeds 40,000,000+ (task index 4 in docs/suite.md: 40,000,000 + the seed of the same part
  of FSMMContact-v0's suite), disjoint from every other suite of every task.
parts:
  randomized: {episodes: 6, seed: 40000100}
  stiffness_sweep:
    seed: 40000200
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 4}}
