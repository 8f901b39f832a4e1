name: force_fig4_5
kind: baseline
baseline: force_fig4_5
description: Force-based impedance control, eq. 3.6 (report Figs 4.5-4.6 parameters, no Q)
