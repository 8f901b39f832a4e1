name: quick
env_id: FSMMContact-v0
description: >-
  CI-sized check (under a minute for one entry): 6 randomized episodes and a 4-point
  wall-stiffness sweep 1e3-1e6 N/m at the nominal rig. Also the periodic evaluation of training.
parts:
  randomized: {episodes: 6, seed: 100}
  stiffness_sweep:
    seed: 200
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.0e+3, stop: 1.0e+6, num: 4}}
