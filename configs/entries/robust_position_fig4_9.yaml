name: robust_position_fig4_9
kind: baseline
baseline: robust_position_fig4_9
description: Robust position-based impedance control with Q from the start, eq. 3.58 (report Fig 4.9)
