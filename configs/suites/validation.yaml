name: validation
env_id: FSMMContact-v0
description: >-
  Model selection during training (larger than quick, disjoint from standard and test):
  40 randomized episodes and a 6-point wall-stiffness sweep 1e3-1e6 N/m at the nominal rig.
parts:
  randomized: {episodes: 40, seed: 50000}
  stiffness_sweep:
    seed: 60000
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 6}}
