"""The report's analytical impedance controllers as baselines (import name ``fsmm_gym.baselines``).

Each class implements ``fsmm_gym.controller.Controller`` (``bind``/``reset``/``command``) and an
SB3-style ``predict``; ``load_baseline(name_or_path)`` builds one from a YAML file under
``configs/baselines/`` (``BASELINE_CONFIGS`` lists the shipped names).
"""

from .base import ImpedanceBaseline
from .config import BASELINE_CONFIGS, CONTROLLER_TYPES, load_baseline
from .filters import DISCRETIZATION_METHOD, DiscreteFilter, FilterBank, SwitchedLagInverse
from .force_based import AccelerationFeedbackImpedance, ForceBasedImpedance, RobustForceBasedImpedance
from .position_based import PositionBasedImpedance, RobustPositionBasedImpedance

__all__ = [
    "AccelerationFeedbackImpedance", "BASELINE_CONFIGS", "CONTROLLER_TYPES", "DISCRETIZATION_METHOD",
    "DiscreteFilter", "FilterBank", "ForceBasedImpedance", "ImpedanceBaseline", "PositionBasedImpedance",
    "RobustForceBasedImpedance", "RobustPositionBasedImpedance", "SwitchedLagInverse", "load_baseline",
]
