"""Shared machinery of the analytical baselines: validation, task-space readout, bind/predict.

A baseline sees only the ``Measurement`` of each control tick and the nominal ``RigSpec``;
its laws are written in the base axes of the task space (``task_dim`` = 1 or 2 components):

* ``x = spec.tip_position(q)``: measured tip position relative to the base (the report's
  relative measurement ``X_m``, eq. 3.17); ``v = J(q) q_dot`` from the encoder velocity.
* ``M~ = spec.task_space_inertia(q)`` of the nominal rigid-base model (1-D: the nominal
  end-effector mass). ``J`` and ``M~`` cost ~40 µs in NumPy, so they are evaluated
  quasi-statically: recomputed only when a joint has moved more than ``REFRESH_RAD`` since the
  last evaluation (in contact the pose barely changes; over 1 mrad ``M~`` changes by < 0.3 %
  and ``J`` by < 0.15 % at the contact pose).
* Set-point ``X_0 = (nominal_wall_x + F*/k_d, contact_y)``: the impedance spring pushed
  ``F*/k_d`` inside the nominal wall, so that a rigid wall at the nominal place sees ``F*``.
"""

from __future__ import annotations

import inspect
from abc import ABC, abstractmethod
import math
import numbers
from typing import Any

import numpy as np

from fsmm_gym import analysis
from fsmm_gym.controller import Measurement, RigSpec
from fsmm_gym.errors import ControllerMismatchError, ControllerNotBoundError, InvalidParameterError
from .filters import SwitchedLagInverse

REFRESH_RAD = 1e-3  # joint motion (rad) after which J and M~ are re-evaluated


def check_number(name: str, value: Any, *, positive: bool = False, nonnegative: bool = False) -> float:
    """``value`` as a float; raise InvalidParameterError unless finite (and > 0 / >= 0)."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)
    if not ok:
        raise InvalidParameterError(name, value, "must be a finite number")
    if positive and value <= 0:
        raise InvalidParameterError(name, value, "must be > 0")
    if nonnegative and value < 0:
        raise InvalidParameterError(name, value, "must be >= 0 (negative gains are not allowed)")
    return float(value)


class TaskModel:
    """Tip position, velocity and ``M~`` from encoder readings, in plain floats."""

    def __init__(self, spec: RigSpec) -> None:
        self.spec = spec
        self.dim = spec.task_dim
        self._q_ref: tuple[float, ...] | None = None
        self._jac: tuple[tuple[float, ...], ...] = ()
        self.inertia: tuple[tuple[float, ...], ...] = ()
        self._fixed = spec.arm is None  # the 1-D model: J = 1 and M~ = m everywhere

    def reset(self) -> None:
        if not self._fixed:
            self._q_ref = None

    def _refresh(self, q: tuple[float, ...]) -> None:
        self._jac = tuple(tuple(r) for r in np.asarray(self.spec.jacobian(q), dtype=float).tolist())
        self.inertia = tuple(tuple(r) for r in np.asarray(self.spec.task_space_inertia(q), dtype=float).tolist())
        self._q_ref = tuple(q)

    def read(self, q: tuple[float, ...], q_dot: tuple[float, ...]) -> tuple[tuple[float, ...], list[float]]:
        """Return ``(x, v)`` and refresh ``self.inertia`` (``M~``) when the pose has moved."""
        ref = self._q_ref
        if ref is None:
            self._refresh(q)
        elif not self._fixed:
            if len(q) == 2:
                if abs(q[0] - ref[0]) > REFRESH_RAD or abs(q[1] - ref[1]) > REFRESH_RAD:
                    self._refresh(q)
            elif any(abs(a - b) > REFRESH_RAD for a, b in zip(q, ref)):
                self._refresh(q)
        jac = self._jac
        if len(q_dot) == 1 and self.dim == 1:
            v = [jac[0][0] * q_dot[0]]
        elif len(q_dot) == 2 and self.dim == 2:
            (j00, j01), (j10, j11) = jac
            v = [j00 * q_dot[0] + j01 * q_dot[1], j10 * q_dot[0] + j11 * q_dot[1]]
        else:
            v = [sum(j * w for j, w in zip(row, q_dot)) for row in jac]
        return self.spec.tip_position(q), v

    def times_inertia(self, u: list[float]) -> list[float]:
        """``M~ u``."""
        m = self.inertia
        if self.dim == 1:
            return [m[0][0] * u[0]]
        if self.dim == 2:
            return [m[0][0] * u[0] + m[0][1] * u[1], m[1][0] * u[0] + m[1][1] * u[1]]
        return [sum(a * w for a, w in zip(row, u)) for row in m]


class ImpedanceBaseline(ABC):
    """Desired impedance ``m_d s^2 + b_d s + k_d`` (isotropic) and the Controller plumbing.

    Subclasses set up their filters in ``_design(dt)``, clear them in ``_reset_filters()`` and
    compute the tip force in ``_law(m, x, v, x0)``.

    Args:
        m_d: Desired mass (kg), > 0.
        b_d: Desired damping (N·s/m), >= 0.
        k_d: Desired stiffness (N/m), > 0 (it places the set-point ``X_0``).
        task_dim: Pin the task dimension (1 or 2): ``bind`` then rejects other rigs. ``None``
            fits both.

    Raises:
        InvalidParameterError: For a parameter out of its domain.
    """

    def __init__(self, m_d: float, b_d: float, k_d: float, *, task_dim: int | None = None) -> None:
        self.m_d = check_number("m_d", m_d, positive=True)
        self.b_d = check_number("b_d", b_d, nonnegative=True)
        self.k_d = check_number("k_d", k_d, positive=True)
        if task_dim is not None and (isinstance(task_dim, bool) or task_dim not in (1, 2)):
            raise InvalidParameterError("task_dim", task_dim, "must be 1, 2 or None")
        self.task_dim = task_dim
        self.tau1: float | None = None  # Q(s) parameters: set by the robust variants (_set_q)
        self.tau2: float | None = None
        self.q_enable_time_s: float | None = None
        self._spec: RigSpec | None = None
        self._task: TaskModel | None = None
        self._q_stage: SwitchedLagInverse | None = None
        self._tick = 0
        self._used_in_loop = False

    def _set_q(self, tau1: float, tau2: float, q_enable_time_s: float) -> None:
        """Validate and store ``Q(s) = (tau1 s + 1)/(tau2 s + 1)`` and its switch-in time."""
        self.tau1 = check_number("tau1", tau1, positive=True)
        self.tau2 = check_number("tau2", tau2, positive=True)
        if self.tau1 >= self.tau2:
            raise InvalidParameterError("tau1", tau1, f"must be < tau2={tau2} (Q is a lag filter)")
        self.q_enable_time_s = check_number("q_enable_time_s", q_enable_time_s, nonnegative=True)

    def lag_filter(self):
        """The lag filter Q(s) as a ``control.TransferFunction``, or None without one."""
        return analysis.lag_filter(self.tau1, self.tau2) if getattr(self, "tau1", None) is not None else None

    @abstractmethod
    def admittance(self, m: float, G_b):
        """The 1-D contact admittance T(s) = X_e/F_e of this law (report chapter 3).

        Args:
            m: Effective end-effector mass along the wall normal, kg.
            G_b: Base transfer function X_b/(-F), a ``control.TransferFunction``.

        Returns:
            ``control.TransferFunction``; with Q in its steady (switched-in) state.
        """

    # -- Controller protocol ------------------------------------------------------------
    def bind(self, spec: RigSpec) -> None:
        """Adopt the rig: check that it fits, discretize the filters at its control period.

        Raises:
            ControllerMismatchError: For a task dimension other than 1 or 2, or other than the
                pinned ``task_dim``.
        """
        if spec.task_dim not in (1, 2):
            raise ControllerMismatchError(
                f"{type(self).__name__} supports task_dim 1 or 2, rig {spec.name!r} has {spec.task_dim}")
        if self.task_dim is not None and spec.task_dim != self.task_dim:
            raise ControllerMismatchError(
                f"{type(self).__name__} is parameterized for task_dim={self.task_dim}, "
                f"rig {spec.name!r} has {spec.task_dim}")
        if len(spec.contact_position) != spec.task_dim:
            raise ControllerMismatchError(f"rig {spec.name!r}: contact_position does not have task_dim components")
        self._spec = spec
        self._task = TaskModel(spec)
        self._q_stage = None
        if self.tau1 is not None:
            ticks = math.ceil(self.q_enable_time_s / spec.control_dt_s - 1e-9)
            self._q_stage = SwitchedLagInverse(self.tau1, self.tau2, spec.control_dt_s, spec.task_dim, ticks)
        self._design(spec.control_dt_s)
        self._used_in_loop = False
        self.reset()

    def reset(self) -> None:
        """Clear every filter state and the tick counter (start of an episode)."""
        if self._task is not None:
            self._task.reset()
            if self._q_stage is not None:
                self._q_stage.reset()
            self._reset_filters()
        self._tick = 0

    def command(self, measurement: Measurement) -> tuple[float, ...]:
        """Tip force (N, base axes) for this tick's measurement.

        Raises:
            ControllerNotBoundError: Before ``bind``.
        """
        self._used_in_loop = True
        return self._command(measurement)

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """SB3-style policy: the command as a normalized action of an env without a controller.

        Valid only for an env built without ``controller=`` and with ``agent_frequency_hz``
        equal to the control rate (one action per control tick). ``episode_start`` true resets
        the filters; ``state`` is passed through. The RigSpec does not say whether the env has
        an inner controller, so that misuse is caught only when it is this same object.

        Returns:
            ``(command / spec.max_command_force`` clipped to [-1, 1] as float32, ``state)``.

        Raises:
            ControllerNotBoundError: Before ``bind(env.unwrapped.rig_spec)``.
            ControllerMismatchError: If the agent step is not the control period, the
                controller also serves as an env's inner controller, or the observation is a
                batch of several envs (the filters hold one env's state).
        """
        spec = self._require_spec()
        if abs(spec.agent_dt_s - spec.control_dt_s) > 1e-12:
            raise ControllerMismatchError(
                f"predict needs agent_frequency_hz = control rate: agent step {spec.agent_dt_s} s, "
                f"control period {spec.control_dt_s} s")
        if self._used_in_loop:
            raise ControllerMismatchError("this controller runs inside an env (controller=); predict is for an env "
                                          "without one (bind it to that env's rig_spec first)")
        obs = np.asarray(observation, dtype=np.float64)
        if obs.ndim == 2 and obs.shape[0] != 1 or obs.ndim > 2:
            raise ControllerMismatchError(f"predict takes one env's observation, got shape {obs.shape}")
        if episode_start is not None and bool(np.any(episode_start)):
            self.reset()
        force = self._command(spec.observation_layout.decode(obs))
        action = np.clip(np.asarray(force) / spec.max_command_force, -1.0, 1.0).astype(np.float32)
        return (action[None, :] if obs.ndim == 2 else action), state

    # -- helpers for the laws -------------------------------------------------------------
    def _require_spec(self) -> RigSpec:
        if self._spec is None:
            raise ControllerNotBoundError(
                f"{type(self).__name__}: call bind(spec) first (the env does it for controller=)")
        return self._spec

    def _command(self, m: Measurement) -> tuple[float, ...]:
        spec = self._require_spec()
        x, v = self._task.read(m.joint_positions, m.joint_velocities)
        x0 = list(spec.contact_position)
        x0[0] = spec.nominal_wall_x + m.target_force / self.k_d
        force = self._law(m, x, v, x0)
        self._tick += 1
        return tuple(force)

    def _apply_q(self, u: list[float]) -> list[float]:
        """``Q^-1`` per axis (robust variants, from their enable tick on); identity otherwise."""
        return u if self._q_stage is None else self._q_stage.step(u, self._tick)

    def parameters(self) -> dict[str, Any]:
        """The constructor arguments (what a config file under ``configs/baselines`` holds)."""
        return {k: getattr(self, k) for k in self.parameter_names()}

    @classmethod
    def parameter_names(cls) -> tuple[str, ...]:
        """Names of the constructor arguments."""
        return tuple(p for p in inspect.signature(cls.__init__).parameters if p != "self")

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.parameters().items())
        return f"{type(self).__name__}({args})"

    # -- subclass hooks ----------------------------------------------------------------------
    def _design(self, dt_s: float) -> None:
        """Build the discrete filters for control period ``dt_s`` (after ``self._spec`` is set)."""

    def _reset_filters(self) -> None:
        """Clear the subclass's filter states."""

    @abstractmethod
    def _law(self, m: Measurement, x: tuple[float, ...], v: list[float], x0: list[float]) -> list[float]:
        """The tip force (N, per axis) from a measurement, tip position x, rate v and reference x0."""
