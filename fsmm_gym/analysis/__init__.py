"""Frequency-domain analysis of impedance control on a flexible base (report chapter 3).

Compute first, plot separately: the functions here return ``control.TransferFunction``
objects and dataclasses; :mod:`fsmm_gym.analysis.plots` draws them (it is not imported
here, so importing this package does not import matplotlib).

* :mod:`~fsmm_gym.analysis.transfer`: G_b, Q, K, G_d, G_s and the admittances T(s).
* :mod:`~fsmm_gym.analysis.stability`: unstable wall-stiffness ranges of T(s).
* :mod:`~fsmm_gym.analysis.bounds`: the uncertainty bound g(ω) (eqs 3.30–3.34).
* :mod:`~fsmm_gym.analysis.design`: choosing τ1, τ2 of Q over a base-parameter box.
* :mod:`~fsmm_gym.analysis.examples`: the report's and the lab's parameter sets.
"""

from fsmm_gym.analysis.bounds import UncertaintyBound, bound_from_values, uncertainty_bound
from fsmm_gym.analysis.design import BaseParameterBox, LagFilterDesign, design_lag_filter
from fsmm_gym.analysis.responses import FrequencyResponse, StepResponse, frequency_response, step_response
from fsmm_gym.analysis.stability import (
    ContactStabilityResult,
    Crossing,
    analyze_contact_stability,
    contact_poles,
    unstable_stiffness_ranges,
)
from fsmm_gym.analysis.transfer import (
    accel_feedback_admittance,
    acceleration_feedback_filter,
    base_transfer_function,
    desired_admittance,
    force_based_admittance,
    impedance_gain,
    impedance_ratio,
    lag_filter,
    modal_base_transfer_function,
    pd_servo,
    position_based_admittance,
    servo_gain,
    servo_uncertainty_gain,
)

__all__ = [
    "BaseParameterBox",
    "ContactStabilityResult",
    "Crossing",
    "FrequencyResponse",
    "LagFilterDesign",
    "StepResponse",
    "UncertaintyBound",
    "accel_feedback_admittance",
    "acceleration_feedback_filter",
    "analyze_contact_stability",
    "base_transfer_function",
    "bound_from_values",
    "contact_poles",
    "design_lag_filter",
    "desired_admittance",
    "force_based_admittance",
    "frequency_response",
    "impedance_gain",
    "impedance_ratio",
    "lag_filter",
    "modal_base_transfer_function",
    "pd_servo",
    "position_based_admittance",
    "servo_gain",
    "servo_uncertainty_gain",
    "step_response",
    "unstable_stiffness_ranges",
    "uncertainty_bound",
]
