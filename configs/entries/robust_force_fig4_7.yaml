name: robust_force_fig4_7
kind: baseline
baseline: robust_force_fig4_7
description: Robust force-based impedance control with Q(s)=(0.01s+1)/(0.1s+1), eq. 3.35 (report Fig 4.7)
