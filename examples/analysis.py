"""Report Fig 3.8: the wall stiffnesses (N/m) that destabilize force-based impedance on a flexible base.

m = 10 kg, m_d = 1 kg, K = 1.4 s + 1, G_b = 1/(15 s² + 150 s + 37500); the lag filter
Q(s) = (0.01 s + 1)/(0.1 s + 1) removes the range (report: 1733-2455 N/m without Q, none with Q).
"""

from fsmm_gym.analysis import (base_transfer_function, force_based_admittance, impedance_gain, lag_filter,
                               unstable_stiffness_ranges)

G_b = base_transfer_function(m_b=15.0, b_b=150.0, k_b=37500.0)
K = impedance_gain(b_d=1.4, k_d=1.0)
for label, Q in (("without Q", None), ("with Q", lag_filter(0.01, 0.1))):
    ranges = unstable_stiffness_ranges(force_based_admittance(10.0, 1.0, K, G_b, Q))
    print(label, ", ".join(f"{lo:.0f}-{hi:.0f}" for lo, hi in ranges) or "none")
