name: test
env_id: FSMMContact-v0
description: >-
  Held-out suite: the same protocol as `standard` with seeds (900000+) that nothing uses for
  tuning or training (training seeds are < 100000, evaluation during training uses `quick`).
parts:
  randomized: {episodes: 200, seed: 900000}
  stiffness_sweep:
    seed: 910000
    env_kwargs: {randomize: false}
    sweep: {wall_stiffness: {start: 1.5e+3, stop: 8.0e+5, num: 13}}
