# Issue 19's tuned row of a law family (force-based law with base-acceleration feedback D(s)): per task,
# the best of scripts/tune_rival.py's 20 settings of accel_feedback_fig4_5 on the gate's 40 training episodes
# (the leaderboard's rule; results/rivals/accel_feedback_search.json). Written by scripts/tune_rival.py --entry accel_feedback_tuned --write.
name: accel_feedback_tuned
kind: baseline
baseline: accel_feedback_tuned_contact
per_task:
  FSMMForceTracking-v0: {baseline: accel_feedback_tuned_force_tracking}
  FSMMContactAcquisition-v0: {baseline: accel_feedback_tuned_contact_acquisition}
  FSMMBaseShaker-v0: {baseline: accel_feedback_tuned_base_shaker}
  FSMMLayeredWall-v0: {baseline: accel_feedback_tuned_layered_wall}
  FSMMSurfaceFollow-v0: {baseline: accel_feedback_tuned_surface_follow}
  FSMMDegradedSensing-v0: {baseline: accel_feedback_tuned_degraded_sensing}
description: accel_feedback_fig4_5's law, gains tuned per task on training seeds by a 20-setting grid search (scripts/tune_rival.py)
