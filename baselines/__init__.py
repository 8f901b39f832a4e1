"""The report's analytical impedance controllers as baselines (import name ``fsmm_gym.baselines``).

Each class states its law once as linear blocks (``law()``, ``fsmm_gym.control.law.ImpedanceLaw``), which
the envs run in their batched core; ``bind``/``command`` and an SB3-style ``predict`` run the same
law from Python. ``load_baseline(name_or_path)`` builds one from a YAML file under
``configs/baselines/`` (``BASELINE_CONFIGS`` lists the shipped names).
"""

from fsmm_gym.control.discrete import DISCRETIZATION_METHOD, DiscreteFilter

from .base import ImpedanceBaseline
from .config import BASELINE_CONFIGS, CONTROLLER_TYPES, load_baseline
from .force_based import AccelerationFeedbackImpedance, ForceBasedImpedance, RobustForceBasedImpedance
from .position_based import PositionBasedImpedance, RobustPositionBasedImpedance

__all__ = [
    "AccelerationFeedbackImpedance", "BASELINE_CONFIGS", "CONTROLLER_TYPES", "DISCRETIZATION_METHOD",
    "DiscreteFilter", "ForceBasedImpedance", "ImpedanceBaseline", "PositionBasedImpedance",
    "RobustForceBasedImpedance", "RobustPositionBasedImpedance", "load_baseline",
]
