name: stress_screen
env_id: FSMMSurfaceFollow-v0
description: >-
  A one-part screen of the stress suite of FSMMSurfaceFollow-v0 for issue 19's rival tables (docs/rivals.md):
  1,000 randomized episodes with the stress suite's widest part (walls 1e3-3e6 N/m, base
  3-14 Hz with damping ratio 0.005-0.15; every other parameter as the task draws it). Zero extra
  failures in 1,000 episodes bounds the extra failure rate below about 0.3% (rule of three).
  Seeds 55,400,000+ (task index 5 in docs/suite.md), disjoint from every other suite of every task.
parts:
  wide_base:
    episodes: 1000
    seed: 55400000
    env_kwargs:
      randomization:
        wall_stiffness: {low: 1.0e+3, high: 3.0e+6}
        base_natural_frequency_hz: {low: 3.0, high: 14.0}
        base_damping_ratio: {low: 0.005, high: 0.15}
