name: stress
env_id: FSMMContact-v0
description: >-
  Stress test of stability claims (issue 12): 3,000 randomized episodes, 1,000 per
  wall-stiffness decade (1e3-1e4, 1e4-1e5, 1e5-1e6 N/m, log-uniform; every other parameter
  as configs/randomization/fsmm_contact_v0.yaml), plus 1,000 with wider base dynamics
  (3-14 Hz, damping ratio 0.005-0.15) and walls 1e3-3e6 N/m. Zero failures in 1,000
  episodes of a part bounds its failure rate below about 0.3% (rule of three).
  Seeds 5,000,000+ are disjoint from every other suite and from training (< 100,000).
parts:
  walls_1e3_1e4:
    episodes: 1000
    seed: 5000000
    env_kwargs: {randomization: {wall_stiffness: {low: 1.0e+3, high: 1.0e+4}}}
  walls_1e4_1e5:
    episodes: 1000
    seed: 5100000
    env_kwargs: {randomization: {wall_stiffness: {low: 1.0e+4, high: 1.0e+5}}}
  walls_1e5_1e6:
    episodes: 1000
    seed: 5200000
    env_kwargs: {randomization: {wall_stiffness: {low: 1.0e+5, high: 1.0e+6}}}
  wide_base:
    episodes: 1000
    seed: 5300000
    env_kwargs:
      randomization:
        wall_stiffness: {low: 1.0e+3, high: 3.0e+6}
        base_natural_frequency_hz: {low: 3.0, high: 14.0}
        base_damping_ratio: {low: 0.005, high: 0.15}
