name: stress
env_id: FSMMForceTracking-v0
description: >-
  Stress test of stability claims on FSMMForceTracking-v0, as the stress suite of
  FSMMContact-v0: 1,000 randomized episodes per wall-stiffness decade (1e3-1e4, 1e4-1e5, 1e5-1e6
  N/m, log-uniform; every other parameter as the task draws it) and 1,000 with wider base
  dynamics (3-14 Hz, damping ratio 0.005-0.15) and walls 1e3-3e6 N/m. Zero failures in 1,000
  episodes of a part bounds its failure rate below about 0.3% (rule of three). Seeds 10,000,000+
  (task index 1 in docs/suite.md: 10,000,000 + the seed of the same part of FSMMContact-v0's
  suite), disjoint from every other suite of every task.
parts:
  walls_1e3_1e4:
    episodes: 1000
    seed: 15000000
    env_kwargs: {randomization: {wall_stiffness: {low: 1.0e+3, high: 1.0e+4}}}
  walls_1e4_1e5:
    episodes: 1000
    seed: 15100000
    env_kwargs: {randomization: {wall_stiffness: {low: 1.0e+4, high: 1.0e+5}}}
  walls_1e5_1e6:
    episodes: 1000
    seed: 15200000
    env_kwargs: {randomization: {wall_stiffness: {low: 1.0e+5, high: 1.0e+6}}}
  wide_base:
    episodes: 1000
    seed: 15300000
    env_kwargs:
      randomization:
        wall_stiffness: {low: 1.0e+3, high: 3.0e+6}
        base_natural_frequency_hz: {low: 3.0, high: 14.0}
        base_damping_ratio: {low: 0.005, high: 0.15}
