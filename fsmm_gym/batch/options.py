"""What the batched core runs, as every env face takes it: ``CoreOptions`` and the checks of their
combinations with the inner law (``fsmm_gym.batch.core.BatchedCore`` applies them).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Mapping

from fsmm_gym.checks import flag, real_number, require
from fsmm_gym.control.impedance import ACTION_MODES, ImpedanceBounds
from fsmm_gym.control.law import FORCE_BASED, ImpedanceLaw
from fsmm_gym.control.supervisor import ResidualSupervisor
from fsmm_gym.errors import InvalidParameterError, require_positive_number

RESIDUAL_ENTRIES = ("after_law", "before_lag_inverse")


@dataclass(frozen=True)
class CoreOptions:
    """The options of what the core runs, as every env face takes them as kwargs (the one place they
    are stated; the combinations are checked by ``BatchedCore``).

    Attributes:
        task: A ``fsmm_gym.tasks.base.Task`` class or factory (None: ``ContactTask``, the force step).
        controller: The inner controller: an object stating an ``ImpedanceLaw``, or a baseline's name
            (None: the action is the whole command).
        sensor_noise: Appendix A sensor noise and quantization (False: exact readings).
        privileged_observation: Append the privileged block to observations.
        residual_scale: Action scale with an inner law, N.
        max_command_force: Action scale without one, N.
        residual_lowpass_hz: Corner of a first-order low-pass between the action (held over
            the agent step) and the force it applies, Hz; None: applied as held.
        force_error_integral_observation: Append the integrated measured force error
            (``fsmm_gym.control.observation``) to observations.
        action_mode: ``"residual"`` (the action is a force, N, added to the law's command or,
            without a law, the whole command) or ``"variable_impedance"`` (the action moves the
            force-based law's ``(b_d, k_d)``, ``fsmm_gym.control.impedance``; the applied pair is observed).
        impedance_bounds: The box and rates of ``"variable_impedance"`` (None: the defaults).
        residual_entry: ``"after_law"`` (the residual is added to the law's command) or
            ``"before_lag_inverse"`` (added in front of a force-based law's ``Q⁻¹``).
        residual_energy_tank_j: Capacity of an energy tank on the residual, J
            (``fsmm_gym.control.passivity``; its level is observed); None: no tank.
        residual_supervisor: A mapping of ``fsmm_gym.control.supervisor.ResidualSupervisor`` fields
            (``threshold_n`` required): the residual is switched off for the rest of the episode once
            the measured normal force rings above the threshold; None: no supervisor.
    """

    task: Callable[..., Any] | None = None
    controller: Any = None
    sensor_noise: bool = True
    privileged_observation: bool = False
    residual_scale: float = 20.0
    max_command_force: float = 100.0
    residual_lowpass_hz: float | None = None
    force_error_integral_observation: bool = False
    action_mode: str = "residual"
    impedance_bounds: Mapping[str, Any] | None = None
    residual_entry: str = "after_law"
    residual_energy_tank_j: float | None = None
    residual_supervisor: Mapping[str, Any] | None = None

    def __post_init__(self) -> None:
        put = object.__setattr__
        require("task", self.task, self.task is None or callable(self.task),
                "must be a Task class (fsmm_gym.tasks) or factory, or None")
        for name in ("sensor_noise", "privileged_observation", "force_error_integral_observation"):
            put(self, name, flag(name, getattr(self, name)))
        for name in ("residual_scale", "max_command_force"):
            put(self, name, real_number(name, getattr(self, name), positive=True))
        for name in ("residual_lowpass_hz", "residual_energy_tank_j"):
            if getattr(self, name) is not None:
                put(self, name, real_number(name, getattr(self, name), positive=True))
        require("action_mode", self.action_mode, isinstance(self.action_mode, str) and self.action_mode in ACTION_MODES,
                f"must be one of {ACTION_MODES}")
        require("impedance_bounds", self.impedance_bounds,
                self.impedance_bounds is None or self.action_mode == "variable_impedance",
                "applies to action_mode='variable_impedance' only")
        if self.action_mode == "variable_impedance":
            ImpedanceBounds.from_mapping(self.impedance_bounds)  # its own checks, named
        if self.residual_supervisor is not None:
            ResidualSupervisor.from_mapping(self.residual_supervisor)


def check_residual_options(law: ImpedanceLaw | None, variable: bool, entry: str, tank_j: float | None) -> None:
    """Refuse a residual entry point or energy tank that the law and action mode cannot take
    (InvalidParameterError naming ``residual_entry`` or ``residual_energy_tank_j``)."""
    if entry not in RESIDUAL_ENTRIES:
        raise InvalidParameterError("residual_entry", entry, f"must be one of {RESIDUAL_ENTRIES}")
    if entry == "before_lag_inverse" and (variable or law is None or law.structure != FORCE_BASED
                                          or law.lag_inverse is None):
        raise InvalidParameterError("residual_entry", entry, "needs residual actions on a force-based law with "
                                    "a lag filter Q (a robust force-based controller)")
    if tank_j is not None:
        require_positive_number("residual_energy_tank_j", tank_j, "must be a finite number > 0 (J) or None")
        if variable or law is None or entry != "after_law":
            raise InvalidParameterError("residual_energy_tank_j", tank_j, "applies to a residual added after a "
                                        "controller's law (it needs the law's task-space velocity)")


def checked_supervisor(values: Mapping[str, Any] | None, law: ImpedanceLaw | None,
                       variable: bool) -> ResidualSupervisor | None:
    """The residual supervisor of ``values`` (None: none), refused without a law or with variable
    impedance (InvalidParameterError naming ``residual_supervisor``)."""
    if values is None:
        return None
    supervisor = ResidualSupervisor.from_mapping(values)
    if variable or law is None:
        raise InvalidParameterError("residual_supervisor", dict(values), "applies to residual actions on a "
                                    "controller's law (the law alone is what it falls back to)")
    return supervisor
