# The adaptive analytical rival of issue 19 (fsmm_gym.baselines.adaptive): online wall-stiffness
# estimation from the encoders and the F/T sensor, b_d and k_d of the robust force-based law scheduled
# on it through the variable-impedance action mode. Settings per task from scripts/tune_rival.py --entry adaptive_robust_force
# (20 settings on the gate's 40 training episodes per task, the budget of the gate's fixed law;
# results/rivals/adaptive_search.json).
name: adaptive_robust_force
kind: policy
baseline: robust_force_fig4_7
policy: fsmm_gym.baselines.adaptive:make
policy_kwargs: {damping_ratio: 0.7, forgetting_s: 0.2}
per_task:  # scripts/tune_rival.py --entry adaptive_robust_force's choices (results/rivals/adaptive_search.json); FSMMContact-v0: the defaults
  FSMMForceTracking-v0: {policy_kwargs: {stiffness_n_per_m: 1000.0, bandwidth_hz: 1.0}}
  FSMMContactAcquisition-v0: {policy_kwargs: {stiffness_n_per_m: 2000.0, bandwidth_hz: 1.0}}
  FSMMBaseShaker-v0: {policy_kwargs: {stiffness_n_per_m: 10.0, bandwidth_hz: 8.0}}
  FSMMLayeredWall-v0: {policy_kwargs: {stiffness_n_per_m: 2000.0, bandwidth_hz: 8.0}}
  FSMMSurfaceFollow-v0: {policy_kwargs: {stiffness_n_per_m: 10.0, bandwidth_hz: 8.0}}
  FSMMDegradedSensing-v0: {policy_kwargs: {stiffness_n_per_m: 2000.0, bandwidth_hz: 0.5}}
env_kwargs:
  action_mode: variable_impedance
  # the box's damping may move 1000 N·s/m per s (the default 100 would take 3.4 s to reach its floor
  # from the law's 439.8); the box and the stiffness-rate bound are the analysed ones
  impedance_bounds: {max_damping_rate: 1000.0}
description: robust force-based law with b_d, k_d scheduled on an online (forgetting least-squares) estimate of the contact stiffness; settings tuned per task (scripts/tune_rival.py --entry adaptive_robust_force)
