name: accel_feedback_fig4_5
kind: baseline
baseline: accel_feedback_fig4_5
description: Force-based impedance control with base-acceleration feedback D(s), eqs. 3.24 and 3.26 (Fig 4.5 impedance)
