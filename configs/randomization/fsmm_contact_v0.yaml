# Per-episode parameters of FSMMContact-v0 (the 2-DOF rig of report Table 4.1).
# Each entry: nominal value (used with randomize=False) and the distribution drawn at every
# reset (uniform or loguniform between low and high). Units are in the names' docs
# (fsmm_gym/tasks/parameters.py). Constructor kwarg `randomization={name: {...}}` overrides entries.
wall_stiffness:            {nominal: 1.0e5,  distribution: loguniform, low: 1.0e3,  high: 1.0e6}   # N/m
wall_damping_ratio:        {nominal: 0.02,   distribution: uniform,    low: 0.0,    high: 0.1}     # -, relative to the 3.85 kg the wall sees
wall_position_offset:      {nominal: 0.0,    distribution: uniform,    low: -1.0e-3, high: 1.0e-3} # m, +X is farther
base_mass:                 {nominal: 11.97,  distribution: uniform,    low: 9.6,    high: 14.4}    # kg, platform only
base_natural_frequency_hz: {nominal: 7.0,    distribution: uniform,    low: 5.0,    high: 10.0}    # Hz, arm held rigid
base_damping_ratio:        {nominal: 0.02,   distribution: uniform,    low: 0.01,   high: 0.1}     # -
preload_force:             {nominal: 10.0,   distribution: uniform,    low: 5.0,    high: 15.0}    # N, before the step
target_force:              {nominal: 25.0,   distribution: uniform,    low: 15.0,   high: 40.0}    # N, after the step
sensor_noise_scale:        {nominal: 1.0,    distribution: uniform,    low: 0.5,    high: 2.0}     # x Appendix A noise
