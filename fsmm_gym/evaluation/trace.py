"""One episode's per-control-tick signals, as numpy arrays.

An env made with ``record_trace=True`` returns ``info["trace"]`` at every ``step``: lists
with one entry per control tick (1 kHz by default) of the true contact force, base
acceleration, target force and actuator saturation. ``EpisodeTrace.from_step_infos``
concatenates them into one record that ``fsmm_gym.evaluation.metrics`` scores.

Sample ``i`` (0-based) is taken after control tick ``i + 1``, i.e. at
``time_s[i] = (i + 1) * control_dt_s`` seconds after ``reset`` (the env records a tick
after advancing the physics, and the target force at that time is the preload while
``t < step_time_s``). A diverged episode ends early and holds no sample for the tick
at which the physics diverged.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from fsmm_gym.errors import TraceError

TRACE_KEYS = ("contact_force", "base_acceleration", "target_force", "actuator_saturated")
OPTIONAL_TRACE_KEYS = ("tangential_error", "disturbance")  # zeros where a trace lacks them
DEFAULT_EPISODE_DURATION_S = 3.0  # s, FSMMContact-v0's episode length (the rollouts give each id's own)


@dataclass(frozen=True)
class EpisodeTrace:
    """True signals of one episode, one row per control tick.

    Attributes:
        time_s: Sample times, shape ``(n,)``, s after reset, strictly increasing.
        contact_force: True normal contact force, shape ``(n,)``, N (>= 0; 0 = no contact).
        target_force: Target normal force, shape ``(n,)``, N (preload before
            ``step_time_s``, then the task's target: the step's, a profile, a hold).
        base_acceleration: True base acceleration, shape ``(n, axes)``, m/s² (1 or 2 axes).
        actuator_saturated: Whether any actuator saturated at that tick, shape ``(n,)``.
        diverged: Whether the physics diverged (the episode was cut short).
        control_dt_s: Control period, s (0.001 at 1 kHz).
        step_time_s: Time at which the target leaves the preload (the task's
            ``force_step_time_s``), s.
        episode_duration_s: Nominal episode length, s (the env id's; only used for the
            worst-case settling time and cost of a diverged episode).
        tangential_error_m: The tip's move along the wall (world Y) since reset minus the
            set-point's commanded offset, shape ``(n,)``, m (zeros: a task that slides nothing).
        disturbance_force_n: The scheduled external force along the wall normal on the base plus
            on the tip, shape ``(n,)``, N (zeros: an undisturbed task).
    """

    time_s: np.ndarray
    contact_force: np.ndarray
    target_force: np.ndarray
    base_acceleration: np.ndarray
    actuator_saturated: np.ndarray
    diverged: bool
    control_dt_s: float
    step_time_s: float
    episode_duration_s: float = DEFAULT_EPISODE_DURATION_S
    tangential_error_m: np.ndarray | None = None
    disturbance_force_n: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("control_dt_s", "step_time_s", "episode_duration_s"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise TraceError(f"{name}={value!r} must be a finite number >= 0")
        if self.control_dt_s <= 0:
            raise TraceError(f"control_dt_s={self.control_dt_s!r} must be > 0")
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731 (frozen)
        set_("time_s", np.asarray(self.time_s, dtype=np.float64))
        set_("contact_force", np.asarray(self.contact_force, dtype=np.float64))
        set_("target_force", np.asarray(self.target_force, dtype=np.float64))
        set_("actuator_saturated", np.asarray(self.actuator_saturated, dtype=bool))
        acc = np.asarray(self.base_acceleration, dtype=np.float64)
        if acc.ndim == 1:
            acc = acc.reshape(-1, 1)
        set_("base_acceleration", acc)
        set_("diverged", bool(self.diverged))
        n = self.time_s.shape[0] if self.time_s.ndim == 1 else -1
        for name in ("tangential_error_m", "disturbance_force_n"):
            value = getattr(self, name)
            set_(name, np.zeros(max(n, 0)) if value is None else np.asarray(value, dtype=np.float64))
        for name in ("time_s", "contact_force", "target_force", "actuator_saturated", "tangential_error_m",
                     "disturbance_force_n"):
            if getattr(self, name).shape != (n,):
                raise TraceError(f"{name} has shape {getattr(self, name).shape}, expected ({max(n, 0)},)")
        if acc.ndim != 2 or acc.shape[0] != n or acc.shape[1] < 1:
            raise TraceError(f"base_acceleration has shape {acc.shape}, expected ({n}, axes)")
        if n > 1 and not np.all(np.diff(self.time_s) > 0):
            raise TraceError("time_s must be strictly increasing")

    @classmethod
    def from_step_infos(
        cls,
        infos: Sequence[Mapping[str, Any]],
        control_dt_s: float,
        step_time_s: float,
        episode_duration_s: float = DEFAULT_EPISODE_DURATION_S,
    ) -> EpisodeTrace:
        """Concatenate the ``info["trace"]`` of every ``env.step`` of one episode.

        Args:
            infos: The info dicts returned by ``env.step``, in order, from the first step
                after ``reset`` to the last one (not the ``reset`` info).
            control_dt_s: The env's control period ``env.control_dt``, s.
            step_time_s: The env's ``force_step_time_s``, s.
            episode_duration_s: Nominal episode length, s.

        Returns:
            The trace, with ``diverged`` true if any step reported ``info["diverged"]``.

        Raises:
            TraceError: A step info has no trace (make the env with ``record_trace=True``)
                or its lists have inconsistent lengths or axes.
        """
        columns: dict[str, list[Any]] = {key: [] for key in TRACE_KEYS + OPTIONAL_TRACE_KEYS}
        diverged = False
        for i, info in enumerate(infos):
            trace = info.get("trace")
            if trace is None:
                raise TraceError(f"step info {i} has no 'trace'; make the env with record_trace=True")
            lengths = {key: len(trace[key]) for key in TRACE_KEYS if key in trace}
            if len(lengths) != len(TRACE_KEYS) or len(set(lengths.values())) != 1:
                raise TraceError(f"step info {i}: trace needs equally long lists {TRACE_KEYS}, got {lengths}")
            for key in TRACE_KEYS:
                columns[key].extend(trace[key])
            for key in OPTIONAL_TRACE_KEYS:
                columns[key].extend(trace.get(key, [0.0] * lengths["contact_force"]))
            diverged = diverged or bool(info.get("diverged", False))
        n = len(columns["contact_force"])
        try:
            acc = np.asarray(columns["base_acceleration"], dtype=np.float64).reshape(n, -1) if n else np.zeros((0, 1))
        except ValueError as exc:
            raise TraceError(f"base_acceleration entries differ in length: {exc}") from exc
        return cls(
            time_s=np.arange(1, n + 1) * float(control_dt_s),
            contact_force=columns["contact_force"],
            target_force=columns["target_force"],
            base_acceleration=acc,
            actuator_saturated=columns["actuator_saturated"],
            diverged=diverged,
            control_dt_s=float(control_dt_s),
            step_time_s=float(step_time_s),
            episode_duration_s=float(episode_duration_s),
            tangential_error_m=columns["tangential_error"],
            disturbance_force_n=columns["disturbance"],
        )

    @property
    def n_samples(self) -> int:
        """Number of recorded control ticks."""
        return int(self.time_s.shape[0])

    def since(self, t0_s: float) -> np.ndarray:
        """Boolean mask of the samples at ``time_s >= t0_s`` (half a tick of tolerance)."""
        return self.time_s >= t0_s - 0.5 * self.control_dt_s

    def last(self, duration_s: float) -> slice:
        """Slice of the last ``round(duration_s / control_dt_s)`` samples (fewer if shorter)."""
        n = int(round(duration_s / self.control_dt_s))
        return slice(max(self.n_samples - n, 0), self.n_samples)

    def finite_prefix(self) -> EpisodeTrace:
        """The trace up to its first non-finite sample; marked diverged if it was cut.

        Returns:
            ``self`` if every sample is finite, else a shorter copy with ``diverged=True``.
        """
        ok = (np.isfinite(self.contact_force) & np.isfinite(self.target_force)
              & np.all(np.isfinite(self.base_acceleration), axis=1))
        if ok.all():
            return self
        k = int(np.argmin(ok))
        return replace(self, time_s=self.time_s[:k], contact_force=self.contact_force[:k],
                       target_force=self.target_force[:k], base_acceleration=self.base_acceleration[:k],
                       actuator_saturated=self.actuator_saturated[:k], diverged=True,
                       tangential_error_m=self.tangential_error_m[:k], disturbance_force_n=self.disturbance_force_n[:k])


def runs(mask: np.ndarray) -> np.ndarray:
    """Maximal runs of true values in a boolean array.

    Args:
        mask: Boolean array, shape ``(n,)``.

    Returns:
        Integer array of shape ``(k, 2)``: ``[start, stop)`` sample indices of each run.
    """
    m = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    return edges.reshape(-1, 2)
