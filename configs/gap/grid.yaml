# The adaptation-gap gate of issue 18 (docs/gap.md, `fsmm gap`): the candidate tunings of the report's
# robust force-based law (eq. 3.35, Q(s) = (tau1 s + 1)/(tau2 s + 1)) and the protocol that picks from them.
name: gap-v1
description: >-
  robust force-based law, k_d x bandwidth x Q corner about the Fig 4.7 tuning, plus the Fig 4.7 law
  and the soft set-point; fixed = best on training episodes, oracle = best per episode on a twin
  with the true parameters and another noise seed
# every candidate scales this configs/baselines law (a robust_force_based one)
base: robust_force_fig4_7
grid:
  # set-point stiffness, N/m: the soft corner of the variable-impedance box, a middle value, the report's
  k_d: [10.0, 100.0, 1974.0]
  # s: m_d -> m_d / s^2, b_d -> b_d / s (the impedance's natural frequency times s, its damping ratio kept);
  # s = 3 is predicted unstable on walls from 0.95-1.3e6 N/m, so the grid stops at 2
  bandwidth_scale: [0.5, 1.0, 2.0]
  # c: tau1 -> c tau1, tau2 -> c tau2 (Q's corners 1/c times as fast, its high-frequency gain kept)
  q_corner_scale: [0.5, 2.0]
# configs/baselines laws added as they are (the report's tuning and the soft set-point, c = 1)
include: [robust_force_fig4_7, robust_force_soft_setpoint]
# each candidate must be stable on every wall of this band on the sampled linear model of the
# nominal rig (fsmm_gym.evaluation.prediction.sampled_model_ranges); false skips the check
stability_check: {env_id: FSMMContact-v0, walls_n_per_m: [1.0e+3, 1.0e+6]}
protocol:
  train_episodes: 40      # per task; the fixed tuning is chosen on these
  eval_episodes: 60       # per task, held out; both arms are scored on these
  train_seed: 300000      # episode i of a part resets with seed + i
  eval_seed: 400000
  twin_seed: 500000       # the oracle's twin of evaluation episode i: these seeds, the episode's parameters pinned
gate:
  rel_gap_ci_low_min: 0.25  # admit only if the relative gap's 95% CI lower bound reaches this
  near_perfect_iqm: 0.05    # a fixed law below this IQM with stability 1.0 leaves nothing to adapt
  solved_iqm: 0.05          # a reference entry below this IQM with stability 1.0 solves the task
  oracle_stability_min: 0.9 # an oracle stable on fewer episodes: even per-episode tuning fails the task's stability test
# entries every task must not be solved by (configs/entries names, or paths relative to this folder)
reference_entries: [robust_force_soft_setpoint, pi_soft_setpoint.yaml]
