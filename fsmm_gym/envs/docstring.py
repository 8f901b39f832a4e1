"""The parts of the env docstrings that both models share (kept in one place)."""

COMMON_SECTIONS = """
    ## Variable-impedance action mode
    With ``action_mode="variable_impedance"`` and a force-based ``controller`` the action is
    ``Box(-1, 1, (2,))`` for every model: targets of the law's desired damping ``b_d`` and
    stiffness ``k_d`` (both axes), linear over ``impedance_bounds`` (default b_d 100-1000 N·s/m,
    k_d 10-2000 N/m, a box whose every frozen impedance keeps walls 1e3-1e6 N/m stable on the
    nominal rig: ``fsmm_gym.evaluation.impedance_bounds``). Each episode starts at the law's own
    impedance, which moves toward the targets at every control tick with ``|ḃ_d| <= 100 N·s/m/s``
    and ``k̇_d + α ḃ_d <= 2 α (k_d + 1e3 N/m)`` (Kronander & Billard 2016; ``fsmm_gym.control.impedance``).
    No force is added to the law's command. The observation gains the applied ``(b_d, k_d)``
    normalized to [-1, 1] over the box (after any privileged block), and ``info`` gains
    ``desired_damping`` and ``desired_stiffness``.

    ## Reward
    The reward of an agent step is exactly the sum of four terms, each averaged over the
    control ticks of the step and reported in ``info``:

    * ``reward_force_tracking = -force_weight · mean(min(((F - F*) / F*)², 1))``, with F the
      true normal contact force and F* the target force (N);
    * ``reward_vibration = -vibration_weight · mean(min(|a_base|² / (1 m/s²)², 1))``: a base
      vibrating at 1 m/s² costs as much as a 100% force error (a stable contact stays near 0.05 m/s²);
    * ``reward_residual_effort = -effort_weight · mean(action²)`` (the normalized action);
    * ``reward_contact_loss = -contact_loss_weight · (fraction of ticks out of contact
      after contact_grace_s)``.

    A diverged step takes the worst value (1) of every per-tick cost.

    ## Cost (constraint violations, for safe RL)
    ``info["cost"]`` is the fraction of the step's control ticks that violate any constraint, 1
    for a diverged step (Safety-Gymnasium's convention: a per-step cost beside the reward);
    each constraint's own fraction is reported too:

    * ``cost_contact_loss``: out of contact after ``contact_grace_s``;
    * ``cost_force_limit``: true contact force above ``cost_force_limit_n`` (80 N);
    * ``cost_base_acceleration``: base acceleration above ``cost_accel_limit_m_s2`` (1 m/s²).

    ## Episode End
    * Termination: the simulation diverges (NaN, MuJoCo's bad-acceleration warning, any DOF
      or the tip faster than 50 m/s or rad/s, the base more than 0.5 m off its springs' origin,
      or a wall or base spring that the explicit integration cannot hold, checked at reset);
      ``info["diverged"]`` is then True and the observation is the last finite one.
    * Truncation: the TimeLimit wrapper after ``max_episode_steps`` (300 steps = 3 s at the
      default 100 Hz; pass ``max_episode_steps`` to ``gym.make`` with another agent rate).

    ## Starting State
    Base at rest at its springs' origin; arm at rest with its tip ``initial_gap_m`` before the
    nominal wall. The target force is ``preload_force`` until ``force_step_time_s`` and
    ``target_force`` after it (report Figs 4.7-4.9). Parameters are drawn at every reset from
    ``configs/randomization/<env>.yaml`` using ``self.np_random`` only; ``reset(options={name:
    value})`` pins any of them (``wall_stiffness`` N/m, ``wall_damping`` N·s/m,
    ``wall_damping_ratio``, ``wall_position_offset`` m, ``base_mass`` kg, ``base_stiffness`` N/m,
    ``base_damping`` N·s/m, ``base_natural_frequency_hz`` Hz, ``base_damping_ratio``,
    ``preload_force`` N, ``target_force`` N, ``sensor_noise_scale``, and ``ee_mass`` kg in 1-D).
    Every value used is in ``info["params"]`` at reset.

    ## Info (every step)
    ``contact_force`` (true, N), ``measured_force`` (F/T, N, along the wall normal),
    ``penetration`` (m), ``base_acceleration`` (m/s²), ``in_contact``, the four reward terms,
    ``diverged``, ``action_clipped`` (components outside [-1, 1], clipped),
    ``actuator_saturation_fraction``, ``commanded_force`` (the tip force commanded at the step's
    last control tick, N), ``time_s``, ``target_force``, ``cost`` and its terms; with
    ``record_trace=True`` also ``trace``: per control tick lists of contact force, base
    acceleration, target force, actuator saturation.

    ## Arguments
    Keyword-only, the fields of ``Timing``, ``TaskOptions`` and ``CoreOptions`` (``fsmm_gym.envs.typed``):
    ``agent_frequency_hz`` (100), ``control_frequency_hz`` (1000, zero-order hold),
    ``physics_timestep_s`` (0.0005, chosen from the timestep-convergence test),
    ``force_step_time_s`` (1.0), ``randomize`` (True; False gives the nominal rig),
    ``randomization`` (overrides of config entries, e.g. ``{"wall_stiffness": {"low": 1e4}}``),
    ``sensor_noise`` (True), ``privileged_observation`` (False), ``controller`` (None; an
    inner controller of ``fsmm_gym.control.controller.Controller``, which states its law; one object
    may serve many envs: each runs the law with its own state), ``residual_scale`` (20 N),
    ``max_command_force`` (100 N), ``force_weight`` (1), ``vibration_weight`` (1),
    ``effort_weight`` (0.01), ``contact_loss_weight`` (1), ``contact_grace_s`` (0.5),
    ``initial_gap_m`` (0.001), ``cost_force_limit_n`` (80), ``cost_accel_limit_m_s2`` (1),
    ``residual_lowpass_hz`` (None), ``residual_entry`` (``"after_law"``; ``"before_lag_inverse"``
    adds the residual in front of a robust force-based law's ``Q⁻¹``), ``residual_energy_tank_j``
    (None; a capacity in J puts an energy tank on the residual, ``fsmm_gym.control.passivity``, whose
    level ``E/E_max`` is appended to the observation), ``residual_supervisor`` (None; a mapping of
    ``fsmm_gym.control.supervisor.ResidualSupervisor`` fields, ``threshold_n`` required, switches the
    residual off for the rest of the episode once the measured normal force rings above it;
    ``info["residual_supervisor_gate"]``), ``action_mode`` (``"residual"``;
    ``"variable_impedance"`` above), ``impedance_bounds`` (None: the defaults; a mapping of
    ``fsmm_gym.control.impedance.ImpedanceBounds`` fields), ``force_error_integral_observation`` (False: True appends
    ``∫ (F* - F_measured)/50 N dt``, s, clipped to ±2), ``task`` (None: ``fsmm_gym.tasks.force_step.ContactTask``; a subclass or
    factory for another task), ``record_trace`` (False).
    ``gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`` runs N episodes in
    one batched core (``fsmm_gym.envs.vector``).

    ## Rendering
    ``render_mode`` (None, ``"rgb_array"``, ``"depth_array"`` or ``"human"``), ``width`` and
    ``height`` (480 px), ``camera_name`` (``"overview"``); ``metadata["render_fps"]`` is the
    agent rate. The wall reddens and an arrow grows with the contact force
    (``fsmm_gym.sim.rendering``; headless Linux: ``MUJOCO_GL=egl``).
"""
