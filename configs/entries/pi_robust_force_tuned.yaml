# Issue 19's PI row: an integral (PI) outer loop on the normal-force error (fsmm_gym.evaluation.pi_residual,
# at the agent rate) on each task's tuned robust force-based law (robust_force_tuned_<task>). Its (kp, ki) are
# tuned per task of the suite by scripts/tune_rival.py --entry pi_robust_force_tuned (20 settings on the gate's 40
# training episodes, the budget of the tuned law; results/rivals/pi_search.json); FSMMContact-v0: the defaults.
name: pi_robust_force_tuned
kind: policy
baseline: robust_force_tuned_contact
policy: fsmm_gym.evaluation.pi_residual:make
policy_kwargs: {kp: 0.1, ki: 0.5}
per_task:  # each task's (kp, ki): scripts/tune_rival.py's choices (results/rivals/pi_search.json)
  FSMMForceTracking-v0: {baseline: robust_force_tuned_force_tracking, policy_kwargs: {kp: 0.0, ki: 0.03}}
  FSMMContactAcquisition-v0: {baseline: robust_force_tuned_contact_acquisition, policy_kwargs: {kp: 0.2, ki: 0.03}}
  FSMMBaseShaker-v0: {baseline: robust_force_tuned_base_shaker, policy_kwargs: {kp: 0.2, ki: 0.03}}
  FSMMLayeredWall-v0: {baseline: robust_force_tuned_layered_wall, policy_kwargs: {kp: 0.0, ki: 0.03}}
  FSMMSurfaceFollow-v0: {baseline: robust_force_tuned_surface_follow, policy_kwargs: {kp: 0.2, ki: 0.03}}
  FSMMDegradedSensing-v0: {baseline: robust_force_tuned_degraded_sensing, policy_kwargs: {kp: 0.2, ki: 1.0}}
description: PI on the normal-force error at 100 Hz on the task's tuned robust force-based law; kp, ki tuned per task (scripts/tune_rival.py)
