name: robust_force_soft_setpoint
kind: baseline
baseline: robust_force_soft_setpoint
description: Robust force-based impedance control (report Fig 4.7) with a soft set-point, k_d = 10 N/m instead of 1974 (not in the report; the softest corner of the variable-impedance box)
