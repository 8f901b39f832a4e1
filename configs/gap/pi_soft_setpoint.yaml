# The issue-18 check "a soft set-point with a PI residual must not solve a task": the PI outer loop on the
# normal-force error of docs/leaderboard.md (fsmm_gym.evaluation.pi_residual) on the soft set-point law.
name: pi_soft_setpoint
kind: policy
baseline: robust_force_soft_setpoint
policy: fsmm_gym.evaluation.pi_residual:make
policy_kwargs: {kp: 0.1, ki: 0.5}
description: PI on the normal-force error at 100 Hz, residual on robust_force_soft_setpoint (gap gate reference)
