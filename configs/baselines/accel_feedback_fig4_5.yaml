# The Fig 4.5 impedance with base-acceleration feedback (eqs. 3.24, 3.26):
# D(s) = -(m/m_d) K(s)/(s + a)^2 with a = 2 rad/s (0.32 Hz), about 1/20 of the base's first
# mode (7 Hz nominal): at 7 Hz 1/(s+a)^2 differs from 1/s^2 by 0.2 % in gain and 5.2° in phase,
# while the double integration of the accelerometer cannot drift (DC gain 1/a^2 = 0.25 s^2).
# The report has no experiment with this law; a is our choice.
controller: acceleration_feedback
description: Fig 4.5 impedance plus base-acceleration feedback D(s), a = 2 rad/s
parameters: {m_d: 50.0, b_d: 439.8, k_d: 1974.0, a: 2.0, task_dim: 2}
