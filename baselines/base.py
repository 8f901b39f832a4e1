"""Shared machinery of the analytical baselines: validation, the law statement, bind/command/predict.

A baseline states its law once (``law()``, an ``fsmm_gym.control.law.ImpedanceLaw`` of linear blocks).
The envs run that statement in their batched core; ``fsmm_gym.validation`` builds the linear
models from it; ``command`` and ``predict`` run the same compiled runtime
(``fsmm_gym.control.law.LawRuntime``) from Python. A baseline sees only measured signals and the
nominal ``RigSpec``; the law's terms (task-space readout, quasi-static ``M~``, set-point
``X_0 = (nominal_wall_x + F*/k_d, contact_y)``) are documented in ``fsmm_gym.control.law``.
"""

from __future__ import annotations

import inspect
import math
import numbers
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import Any

import numpy as np

from fsmm_gym import analysis
from fsmm_gym.control.controller import Measurement, RigSpec
from fsmm_gym.errors import ControllerMismatchError, ControllerNotBoundError, InvalidParameterError
from fsmm_gym.control.law import Block, ImpedanceLaw, LawRuntime

ConfigFinder = Callable[["ImpedanceBaseline", int], tuple[str, ...]]
_shipped_configs: list[ConfigFinder] = []  # the finder of shipped configs (``register_shipped_configs``)


def register_shipped_configs(finder: ConfigFinder) -> None:
    """Let a mismatch error name the shipped configs that fit (``baselines.config`` registers its
    ``configs_for`` on import: the configs build baselines, so this module cannot import them)."""
    _shipped_configs[:] = [finder]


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


class ImpedanceBaseline(ABC):
    """Desired impedance ``m_d s^2 + b_d s + k_d`` (isotropic) and the Controller plumbing.

    Subclasses state their law in ``law()`` and its report admittance in ``admittance``.

    Args:
        m_d: Desired mass (kg), > 0.
        b_d: Desired damping (N·s/m), >= 0.
        k_d: Desired stiffness (N/m), > 0 (it places the set-point ``X_0``).
        task_dim: Pin the task dimension (1 or 2): rigs of another dimension are refused.
            ``None`` fits both.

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
        self._runtime: LawRuntime | None = None

    def _set_q(self, tau1: float, tau2: float, q_enable_time_s: float) -> None:
        """Validate and store ``Q(s) = (tau1 s + 1)/(tau2 s + 1)`` and its switch-in time."""
        self.tau1 = check_number("tau1", tau1, positive=True)
        self.tau2 = check_number("tau2", tau2, positive=True)
        if self.tau1 >= self.tau2:
            raise InvalidParameterError("tau1", tau1, f"must be < tau2={tau2} (Q is a lag filter)")
        self.q_enable_time_s = check_number("q_enable_time_s", q_enable_time_s, nonnegative=True)

    def lag_filter(self):
        """The lag filter Q(s) as a ``control.TransferFunction``, or None without one."""
        return analysis.lag_filter(self.tau1, self.tau2) if self.tau1 is not None else None

    def _lag_inverse(self) -> Block | None:
        """``Q⁻¹(s) = (tau2 s + 1)/(tau1 s + 1)``, or None without Q."""
        return None if self.tau1 is None else Block((self.tau2, 1.0), (self.tau1, 1.0))

    @abstractmethod
    def law(self) -> ImpedanceLaw:
        """The law as linear blocks (``fsmm_gym.control.law``), with Q in its switched-in form."""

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
    def check_rig(self, spec: RigSpec) -> None:
        """Raise ControllerMismatchError unless the law fits the rig (task dimension 1 or 2, pinned).

        A law pinned to the other task dimension is told the shipped config of the same law for
        the rig's (``configs_for``: ``robust_force_fig4_7`` on the 1-D rig -> ``robust_force_1d``).
        """
        if spec.task_dim not in (1, 2):
            raise ControllerMismatchError(
                f"{type(self).__name__} supports task_dim 1 or 2, rig {spec.name!r} has {spec.task_dim}")
        if self.task_dim is not None and spec.task_dim != self.task_dim:
            names = _shipped_configs[0](self, spec.task_dim) if _shipped_configs else ()
            hint = f"; for task_dim {spec.task_dim} use {' or '.join(repr(n) for n in names)}" if names else ""
            raise ControllerMismatchError(
                f"{type(self).__name__} is parameterized for task_dim={self.task_dim}, "
                f"rig {spec.name!r} has {spec.task_dim}{hint}")
        if len(spec.contact_position) != spec.task_dim:
            raise ControllerMismatchError(f"rig {spec.name!r}: contact_position does not have task_dim components")

    def bind(self, spec: RigSpec, num_envs: int = 1) -> None:
        """Adopt a rig for ``command``/``predict``: ``num_envs`` signal streams with their own states.

        Raises:
            ControllerMismatchError: If the law does not fit the rig (``check_rig``).
        """
        self.check_rig(spec)
        self._runtime = LawRuntime(self.law(), spec, num_envs)

    def reset(self) -> None:
        """Clear every stream's filter states and tick counter (start of an episode)."""
        runtime = self._require_runtime()
        for b in range(runtime.num_slots):
            runtime.reset(b)

    def command(self, measurement: Measurement) -> tuple[float, ...]:
        """Tip force (N, base axes) for this tick's measurement (one stream).

        Raises:
            ControllerNotBoundError: Before ``bind``.
        """
        runtime = self._require_runtime()
        m = measurement
        row = np.array([[*m.joint_positions, *m.joint_velocities, *m.force, *m.base_acceleration, m.target_force]])
        return tuple(runtime.commands(row)[0].tolist())

    def predict(self, observation: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        """SB3-style policy: the command as a normalized action of an env without a controller.

        Valid for envs built without ``controller=`` and with ``agent_frequency_hz`` equal to
        the control rate (one action per control tick); ``bind(env.unwrapped.rig_spec, n)``
        first, then pass one observation or a batch of ``n``. ``episode_start[i]`` true resets
        stream ``i``; ``state`` is passed through.

        Returns:
            ``(command / spec.max_command_force`` clipped to [-1, 1] as float32, ``state)``.

        Raises:
            ControllerNotBoundError: Before ``bind``.
            ControllerMismatchError: If the agent step is not the control period, or the batch
                size is not the number of streams bound.
        """
        runtime = self._require_runtime()
        spec = runtime.spec
        if abs(spec.agent_dt_s - spec.control_dt_s) > 1e-12:
            raise ControllerMismatchError(
                f"predict needs agent_frequency_hz = control rate: agent step {spec.agent_dt_s} s, "
                f"control period {spec.control_dt_s} s")
        obs = np.asarray(observation, dtype=np.float64)
        batch = obs.reshape(1, -1) if obs.ndim == 1 else obs
        if obs.ndim > 2 or batch.shape[0] != runtime.num_slots:
            raise ControllerMismatchError(f"predict was bound for {runtime.num_slots} env(s), got observations of "
                                          f"shape {obs.shape}; bind(spec, num_envs) for a batch")
        if episode_start is not None:
            for b in np.flatnonzero(np.broadcast_to(np.asarray(episode_start, dtype=bool), (runtime.num_slots,))):
                runtime.reset(int(b))
        force = runtime.commands(spec.observation_layout.decode_batch(batch))
        action = np.clip(force / spec.max_command_force, -1.0, 1.0).astype(np.float32)
        return (action[0] if obs.ndim == 1 else action), state

    def _require_runtime(self) -> LawRuntime:
        if self._runtime is None:
            raise ControllerNotBoundError(
                f"{type(self).__name__}: call bind(spec) first (an env runs the law itself, without binding)")
        return self._runtime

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
