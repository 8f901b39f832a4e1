# Issue 19's tuned row of the robust force-based family: per task, the adaptation-gap gate's fixed
# choice (20 tunings on the gate's 40 training episodes, the leaderboard's rule; results/gap/gap.json).
# Written by scripts/write_tuned_entries.py.
name: robust_force_tuned
kind: baseline
baseline: robust_force_tuned_contact
per_task:
  FSMMForceTracking-v0: {baseline: robust_force_tuned_force_tracking}
  FSMMContactAcquisition-v0: {baseline: robust_force_tuned_contact_acquisition}
  FSMMBaseShaker-v0: {baseline: robust_force_tuned_base_shaker}
  FSMMLayeredWall-v0: {baseline: robust_force_tuned_layered_wall}
  FSMMSurfaceFollow-v0: {baseline: robust_force_tuned_surface_follow}
  FSMMDegradedSensing-v0: {baseline: robust_force_tuned_degraded_sensing}
description: robust force-based law, gains tuned per task on training seeds by the gate's grid search (scripts/write_tuned_entries.py)
