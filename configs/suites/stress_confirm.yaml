name: stress_confirm
env_id: FSMMContact-v0
description: >-
  A second, independent draw of the stress suite (issue 12): the same 4,000 episodes' design
  (1,000 per wall-stiffness decade 1e3-1e6 N/m, 1,000 with wider base dynamics and walls to
  3e6 N/m), seeds 6,000,000+, disjoint from every other suite. For confirming a stability claim
  after a design change that was made while looking at stress failures.
parts:
  walls_1e3_1e4:
    episodes: 1000
    seed: 6000000
    env_kwargs: {randomization: {wall_stiffness: {low: 1.0e+3, high: 1.0e+4}}}
  walls_1e4_1e5:
    episodes: 1000
    seed: 6100000
    env_kwargs: {randomization: {wall_stiffness: {low: 1.0e+4, high: 1.0e+5}}}
  walls_1e5_1e6:
    episodes: 1000
    seed: 6200000
    env_kwargs: {randomization: {wall_stiffness: {low: 1.0e+5, high: 1.0e+6}}}
  wide_base:
    episodes: 1000
    seed: 6300000
    env_kwargs:
      randomization:
        wall_stiffness: {low: 1.0e+3, high: 3.0e+6}
        base_natural_frequency_hz: {low: 3.0, high: 14.0}
        base_damping_ratio: {low: 0.005, high: 0.15}
