# Issue 19's tuned row of a law family (robust position-based law): per task,
# the best of scripts/tune_rival.py's 20 settings of robust_position_fig4_9 on the gate's 40 training episodes
# (the leaderboard's rule; results/rivals/robust_position_search.json). Written by scripts/tune_rival.py --entry robust_position_tuned --write.
name: robust_position_tuned
kind: baseline
baseline: robust_position_tuned_contact
per_task:
  FSMMForceTracking-v0: {baseline: robust_position_tuned_force_tracking}
  FSMMContactAcquisition-v0: {baseline: robust_position_tuned_contact_acquisition}
  FSMMBaseShaker-v0: {baseline: robust_position_tuned_base_shaker}
  FSMMLayeredWall-v0: {baseline: robust_position_tuned_layered_wall}
  FSMMSurfaceFollow-v0: {baseline: robust_position_tuned_surface_follow}
  FSMMDegradedSensing-v0: {baseline: robust_position_tuned_degraded_sensing}
description: robust_position_fig4_9's law, gains tuned per task on training seeds by a 20-setting grid search (scripts/tune_rival.py)
