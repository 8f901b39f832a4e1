"""The protocol between the envs and the inner (1 kHz) controllers.

An inner controller sees only measured signals (``Measurement``) and a description of the
nominal rig (``RigSpec``), never the true state or the episode's parameters. It states its law
once (``Controller.law``: an ``fsmm_gym.control.law.ImpedanceLaw``), which the batched core runs; the
commanded force at the tip, in the base axes (N), is mapped to joint torques with
``tau = J(q_measured)^T f`` and the motor limits.

Where a controller is taken (``controller=`` of every env face), its name may be given instead
(``"robust_force_fig4_7"``, a ``configs/baselines`` config): ``resolve_controller`` builds it with
the resolver the package registers (``register_controller_names``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

from fsmm_gym.errors import ControllerMismatchError
from fsmm_gym.sim.kinematics import PlanarArm
from fsmm_gym.sim.sensors import Measurement  # re-exported: what a controller sees

if TYPE_CHECKING:
    from fsmm_gym.control.law import ImpedanceLaw
    from fsmm_gym.control.observation import ObservationLayout


@dataclass(frozen=True)
class RigSpec:
    """What a controller designer knows of the rig: its nominal model and geometry.

    Attributes:
        name: ``"1d"`` (Fig 3.2 model) or ``"2dof"`` (Table 4.1 rig).
        control_dt_s: control period (s).
        task_dim: number of task-space force components (1 or 2).
        nominal_tip_mass: nominal effective tip mass along the wall normal (kg).
        nominal_wall_x: X of the nominal wall surface in the base frame (m).
        contact_position: nominal contact point in the base frame (m).
        observation_layout: how the env encodes a Measurement (to decode observations
            in ``predict``).
        agent_dt_s: the env's agent step (s); ``predict`` needs it equal to ``control_dt_s``.
        max_command_force: action scale of the env without an inner controller (N).
        arm: closed-form arm model (2-DOF rig only).
    """

    name: str
    control_dt_s: float
    task_dim: int
    nominal_tip_mass: float
    nominal_wall_x: float
    contact_position: tuple[float, ...]
    observation_layout: "ObservationLayout"
    agent_dt_s: float
    max_command_force: float
    arm: PlanarArm | None = None

    def tip_position(self, q: tuple[float, ...]) -> tuple[float, ...]:
        """Tip position in the base frame from encoder readings (m)."""
        if self.arm is None:
            return (q[0] + self.nominal_wall_x,)
        return self.arm.tip_position(q[0], q[1])

    def jacobian(self, q: tuple[float, ...]) -> np.ndarray:
        if self.arm is None:
            return np.ones((1, 1))
        return self.arm.jacobian(q[0], q[1])

    def task_space_inertia(self, q: tuple[float, ...]) -> np.ndarray:
        """M~ = (J M^-1 J^T)^-1 of the nominal rigid-base model (kg)."""
        if self.arm is None:
            return np.array([[self.nominal_tip_mass]])
        return self.arm.task_space_inertia(q[0], q[1])


@runtime_checkable
class Controller(Protocol):
    """An inner controller the batched core can run: it states its law as linear blocks.

    The core runs the law (``fsmm_gym.control.law.law_command``) at every control tick of every
    episode with its own per-episode state, so one controller object may serve any number of
    envs at once (each env holds its own copy of the law's state).
    """

    def law(self) -> "ImpedanceLaw":
        """The law, as ``fsmm_gym.control.law.ImpedanceLaw``."""
        ...

    def check_rig(self, spec: RigSpec) -> None:
        """Raise ControllerMismatchError if the law does not fit the rig."""


ControllerResolver = Callable[[str], Controller]
_resolver: list[ControllerResolver] = []  # the one resolver of controller names (``register_controller_names``)


def register_controller_names(resolver: ControllerResolver) -> None:
    """Let ``controller=`` (and ``fsmm_gym.control.law.as_law``) take a name: ``resolver(name)`` builds its controller.

    The names are a higher layer's (the baseline configs of ``fsmm_gym.baselines``): the
    package registers that layer's loader when it is imported (``fsmm_gym/__init__.py``), so
    the envs resolve a name without importing the layer above them. A second registration
    replaces the first.
    """
    _resolver[:] = [resolver]


def resolve_controller(name: str) -> Controller:
    """The controller a name stands for (``register_controller_names``).

    Raises:
        ControllerMismatchError: No resolver of names is registered.
        UnknownParameterError: (from the resolver) a name it does not know, listing those it does.
    """
    if not _resolver:
        raise ControllerMismatchError(f"controller {name!r}: no resolver of controller names is registered "
                                      "(fsmm_gym registers the baseline configs' on import)")
    return _resolver[0](name)
