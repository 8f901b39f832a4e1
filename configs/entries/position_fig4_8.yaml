name: position_fig4_8
kind: baseline
baseline: position_fig4_8
description: Position-based impedance control with PD servo G_s = 560.3s + 25148, eqs. 3.43-3.44 (report Fig 4.8, no Q)
