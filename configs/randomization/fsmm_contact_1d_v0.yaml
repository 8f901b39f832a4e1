# Per-episode parameters of FSMMContact1D-v0 (the 1-DOF model of report Fig 3.2). Nominal values
# are the report's example of Figs 3.7-3.16 (m = 10 kg, m_b = 15 kg, k_b = 37500 N/m, b_b = 150 N·s/m).
wall_stiffness:            {nominal: 1.0e5,  distribution: loguniform, low: 1.0e3,  high: 1.0e6}   # N/m
wall_damping_ratio:        {nominal: 0.02,   distribution: uniform,    low: 0.0,    high: 0.1}     # -, relative to ee_mass
wall_position_offset:      {nominal: 0.0,    distribution: uniform,    low: -1.0e-3, high: 1.0e-3} # m
ee_mass:                   {nominal: 10.0,   distribution: uniform,    low: 8.0,    high: 12.0}    # kg
base_mass:                 {nominal: 15.0,   distribution: uniform,    low: 12.0,   high: 18.0}    # kg
base_natural_frequency_hz: {nominal: 7.957747154594767, distribution: uniform, low: 5.0, high: 10.0} # Hz (nominal: 50 rad/s)
base_damping_ratio:        {nominal: 0.1,    distribution: uniform,    low: 0.01,   high: 0.1}     # - (nominal: b_b = 150 N·s/m)
preload_force:             {nominal: 10.0,   distribution: uniform,    low: 5.0,    high: 15.0}    # N
target_force:              {nominal: 25.0,   distribution: uniform,    low: 15.0,   high: 40.0}    # N
sensor_noise_scale:        {nominal: 1.0,    distribution: uniform,    low: 0.5,    high: 2.0}     # -
