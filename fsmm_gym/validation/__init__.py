"""Theory against simulation: linear closed loops of the contact, and measurements in the envs.

Written from the report's equations rather than from the simulator, so that the two can be
compared (``tests/test_theory_vs_sim.py``, ``bench/theory_vs_sim.py``). This package sits
above ``envs/`` and ``baselines/`` (it reads the baselines' parameters and runs the envs);
:mod:`fsmm_gym.analysis` below it stays pure frequency-domain math.

* :mod:`~fsmm_gym.validation.one_dof`: :func:`closed_loop`, :func:`step_response`: the 1-DOF
  contact (report Fig 3.2) with its reference input, continuous time (derivation in the
  module docstring).
* :mod:`~fsmm_gym.validation.sampled`: :func:`sampled_closed_loop`, :func:`growth_rate`: the
  same loop sampled as the env runs it (1 kHz hold, Tustin filters, backward-difference
  velocity; optionally the env's semi-implicit Euler physics), to quantify what the sampling
  changes.
* :mod:`~fsmm_gym.validation.task_space`: :func:`task_space_law`, :func:`close_loop`,
  :func:`close_loop_sampled`: the baselines' law in the task space and its continuous or
  sampled closure with a linear plant, any dimension.
* :mod:`~fsmm_gym.validation.rig`: :func:`rig_closed_loop`, :func:`rig_admittance`,
  :func:`rig_growth_rate`: the 2-DOF rig of Table 4.1 linearized about its contact pose
  (base X, Y and both joints), continuous or sampled; :func:`rig_admittance` is its
  X_tip/F_wall, the 2-DOF analogue of T(s).
* :mod:`~fsmm_gym.validation.simulated`: :func:`simulated_growth_rate`: the growth rate of a
  small kick about the contact equilibrium in the simulator itself, the instability detector
  of the sweeps; :func:`stiffness_edges` / :func:`bisect_edge` find where a test flips.
"""

from fsmm_gym.validation.one_dof import (
    CLOSED_LOOP_OUTPUTS,
    FINITE_RANGE_EXAMPLES,
    LAW_INPUTS,
    PLANT_OUTPUTS,
    OneDofContact,
    closed_form_force_tf,
    closed_loop,
    control_law,
    example_controller,
    initial_state,
    law_blocks,
    law_transfer_functions,
    plant,
    step_response,
    target_profile,
)
from fsmm_gym.validation.rig import (
    RIG_OUTPUTS,
    RigContact,
    rig_admittance,
    rig_closed_loop,
    rig_growth_rate,
    rig_mass_matrix,
    rig_plant,
)
from fsmm_gym.validation.sampled import growth_rate, sampled_closed_loop, sampled_step_response, steady_law_state
from fsmm_gym.validation.simulated import (
    RampedKickTask,
    SimulatedGrowth,
    bisect_edge,
    edges_to_ranges,
    envelope_growth,
    simulated_growth_rate,
    stiffness_edges,
    zero_action_force_trace,
)
from fsmm_gym.validation.task_space import close_loop, close_loop_sampled, task_space_law

__all__ = [
    "CLOSED_LOOP_OUTPUTS",
    "FINITE_RANGE_EXAMPLES",
    "LAW_INPUTS",
    "PLANT_OUTPUTS",
    "RIG_OUTPUTS",
    "OneDofContact",
    "RampedKickTask",
    "RigContact",
    "SimulatedGrowth",
    "bisect_edge",
    "close_loop",
    "close_loop_sampled",
    "closed_form_force_tf",
    "closed_loop",
    "control_law",
    "edges_to_ranges",
    "envelope_growth",
    "example_controller",
    "growth_rate",
    "initial_state",
    "law_blocks",
    "law_transfer_functions",
    "plant",
    "rig_admittance",
    "rig_closed_loop",
    "rig_growth_rate",
    "rig_mass_matrix",
    "rig_plant",
    "sampled_closed_loop",
    "sampled_step_response",
    "simulated_growth_rate",
    "steady_law_state",
    "step_response",
    "stiffness_edges",
    "target_profile",
    "task_space_law",
    "zero_action_force_trace",
]
