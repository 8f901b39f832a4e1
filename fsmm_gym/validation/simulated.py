"""Measurements in the simulator itself, to hold against the linear models.

:func:`simulated_growth_rate` is the growth rate of a small kick about the contact
equilibrium in a simulated episode (the env driven by a baseline on the
:class:`RampedKickTask`), the instability detector of the sweeps; :func:`stiffness_edges` /
:func:`bisect_edge` find where a test flips and :func:`edges_to_ranges` turns the flips into
unstable intervals.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial

import numpy as np

from fsmm_gym.tasks.base import TaskOptions
from fsmm_gym.tasks.force_step import ContactTask


class RampedKickTask(ContactTask):
    """The contact task with the target ramped in, then a kick: a quiet approach to equilibrium.

    An episode that starts on the wall with zero force and a stepped set-point kicks the
    contact hard (the position-based servo steps by k_s F*/k_d, 64 N for the Fig 4.8 gains),
    so that a barely stable mode can bounce the tip off the wall and never settle. With the
    target scaled by a half-cosine ramp over ``ramp_s`` the loop reaches its equilibrium
    quietly; at ``kick_time_s`` a force pulse of ``kick_n`` N (along X) for ``kick_s`` seconds
    is added to the inner law's command: a small perturbation about the contact equilibrium
    whose response shows the growth rate of the least stable mode. Make an env with it as
    ``gym.make(env_id, task=functools.partial(RampedKickTask, ramp_s=..., ...), ...)``.
    """

    def __init__(self, model, options: TaskOptions = TaskOptions(), *, ramp_s: float = 0.8, kick_time_s: float = 1.0,
                 kick_n: float = 0.5, kick_s: float = 0.005) -> None:
        super().__init__(model, options)
        self.ramp_s, self.kick_time_s = float(ramp_s), float(kick_time_s)
        self.kick_n, self.kick_s = float(kick_n), float(kick_s)

    channels = ("normal_force_target", "command_force")

    def schedules(self, times, p):
        end, start = times.end_s, times.start_s
        scale = np.where(end >= self.ramp_s, 1.0, 0.5 * (1.0 - np.cos(np.pi * end / self.ramp_s)))
        kick = np.zeros(start.shape + (self.model.task_dim,))
        kick[..., 0] = np.where((self.kick_time_s <= start) & (start < self.kick_time_s + self.kick_s), self.kick_n, 0.0)
        return {"normal_force_target": self.target_forces(p, end) * scale, "command_force": kick}


@dataclass(frozen=True)
class SimulatedGrowth:
    """Growth of the perturbation in a simulated episode (:func:`simulated_growth_rate`).

    Attributes:
        sigma: Fitted growth rate of the oscillation envelope, 1/s (> 0: unstable); ``inf``
            when contact was lost so soon after the kick that no fit was possible.
        omega: Dominant oscillation frequency in the fit window, rad/s.
        fit_window_s: (t1, t2) of the fit.
        contact_lost_s: Time of the first contact loss after the kick, s, or None.
        diverged: The physics diverged.
        saturation_fraction: Fraction of control ticks with an actuator at its limit.
        time, contact_force, base_acceleration: The traces (1 kHz ticks; accel (n, dim)).
    """

    sigma: float
    omega: float
    fit_window_s: tuple[float, float]
    contact_lost_s: float | None
    diverged: bool
    saturation_fraction: float
    time: np.ndarray
    contact_force: np.ndarray
    base_acceleration: np.ndarray

    @property
    def unstable(self) -> bool:
        return self.diverged or self.sigma > 0.0


def zero_action_force_trace(env) -> tuple[np.ndarray, bool]:
    """Step an env made with ``record_trace=True`` (already reset) with zero actions to the end.

    Returns:
        The per-control-tick true contact force (N) and whether the episode terminated
        (diverged) rather than truncated.
    """
    forces: list[float] = []
    action = np.zeros(env.action_space.shape, dtype=env.action_space.dtype)
    while True:
        _, _, terminated, truncated, info = env.step(action)
        forces += info["trace"]["contact_force"]
        if terminated or truncated:
            return np.asarray(forces), bool(terminated)


def envelope_growth(t: np.ndarray, y: np.ndarray, t1: float, t2: float) -> tuple[float, float]:
    """(σ, ω): slope of log|peaks| of ``y`` high-passed at 2 Hz over [t1, t2], and its frequency.

    The peaks of |y| are the envelope of a dominant oscillation sampled many times per period
    (a 50 rad/s mode gets 60 samples per half period at 1 kHz); a least-squares line through
    their logarithms gives the growth rate. Returns (nan, nan) with fewer than 4 peaks.
    """
    from scipy.signal import butter, find_peaks, sosfiltfilt

    fs = 1.0 / float(t[1] - t[0])
    y = sosfiltfilt(butter(2, 2.0, btype="highpass", fs=fs, output="sos"), np.asarray(y, dtype=float))
    pk, _ = find_peaks(np.abs(y))
    pk = pk[(t[pk] >= t1) & (t[pk] <= t2)]
    if pk.size:
        pk = pk[np.abs(y[pk]) > 1e-12 * np.abs(y[pk]).max()]  # below round-off: not a signal
    if pk.size < 4:
        return math.nan, math.nan
    sigma = float(np.polyfit(t[pk], np.log(np.abs(y[pk])), 1)[0])
    omega = float(math.pi / np.mean(np.diff(t[pk])))  # peaks of |y| come every half period
    return sigma, omega


def simulated_growth_rate(ctrl: object, wall_stiffness: float, *, env_id: str = "FSMMContact1D-v0",
                          duration_s: float = 5.0, options: dict | None = None, env_kwargs: dict | None = None,
                          ramp_s: float = 0.8, kick_time_s: float = 1.0, kick_n: float = 0.5,
                          settle_s: float = 0.5, signal: str = "base_acceleration") -> SimulatedGrowth:
    """Growth rate of a small perturbation about the contact equilibrium, simulated.

    The env runs noise-free and not randomized with ``ctrl`` on the
    :class:`RampedKickTask` (target ramped in, then a kick at ``kick_time_s``), wall damping
    0 and the wall at its nominal place unless ``options`` say otherwise, and the target held
    at the preload (``force_step_time_s`` beyond the episode). The envelope of the base
    acceleration along X (``signal="contact_force"``: of the contact force) is fitted from
    ``kick_time_s + settle_s`` until the end or until 50 ms before the first loss of contact:
    the loop is linear only while the tip stays on the wall.
    """
    import gymnasium as gym  # the envs are registered: importing this module ran the package root

    task = partial(RampedKickTask, ramp_s=ramp_s, kick_time_s=kick_time_s, kick_n=kick_n)
    kw = dict(controller=ctrl, task=task, sensor_noise=False, randomize=False, record_trace=True, initial_gap_m=0.0,
              agent_frequency_hz=10.0, force_step_time_s=1e6)
    kw.update(env_kwargs or {})
    agent_hz = kw["agent_frequency_hz"]
    env = gym.make(env_id, max_episode_steps=int(round(duration_s * agent_hz)), **kw)
    opts = dict(wall_stiffness=float(wall_stiffness), wall_damping=0.0, wall_position_offset=0.0)
    opts.update(options or {})
    env.reset(options=opts)
    forces: list[float] = []
    accel: list[tuple[float, ...]] = []
    saturated: list[bool] = []
    diverged = False
    n_act = env.action_space.shape
    while True:
        _, _, term, trunc, info = env.step(np.zeros(n_act))
        forces += info["trace"]["contact_force"]
        accel += info["trace"]["base_acceleration"]
        saturated += info["trace"]["actuator_saturated"]
        if term:
            diverged = bool(info.get("diverged", True))
        if term or trunc:
            break
    env.close()
    ctrl_dt = 1.0 / kw.get("control_frequency_hz", 1000.0)
    t = ctrl_dt * np.arange(1, len(forces) + 1)
    F = np.asarray(forces)
    A = np.asarray(accel, dtype=float).reshape(len(forces), -1)
    t1 = kick_time_s + settle_s
    t2 = t[-1] - 0.2
    lost = np.flatnonzero((F <= 0.0) & (t > kick_time_s))
    lost_s = float(t[lost[0]]) if lost.size else None
    if lost_s is not None:
        t2 = min(t2, lost_s - 0.05)
    if diverged:
        t2 = min(t2, t[-1] - 0.05)
    if t2 - t1 < 0.3:  # too short for the settle: fit what there is after the kick
        t1 = kick_time_s + 0.05
    y = A[:, 0] if signal == "base_acceleration" else F
    sigma, omega = envelope_growth(t, y, t1, t2) if t2 - t1 >= 0.1 else (math.nan, math.nan)
    if math.isnan(sigma) and (lost_s is not None or diverged):
        sigma = math.inf  # contact lost (or diverged) right after the kick: it grew
    sat = float(np.mean(saturated)) if saturated else 0.0
    return SimulatedGrowth(sigma, omega, (t1, t2), lost_s, diverged, sat, t, F, A)


def bisect_edge(is_unstable, k_stable: float, k_unstable: float, rtol: float = 0.005, max_iter: int = 40) -> float:
    """Geometric bisection for the stiffness where ``is_unstable(k)`` flips, to ``rtol``.

    Args:
        is_unstable: Callable k -> bool.
        k_stable: A stiffness where it is False.
        k_unstable: One where it is True (either side of ``k_stable``).
    """
    a, b = float(k_stable), float(k_unstable)
    for _ in range(max_iter):
        if abs(math.log(b / a)) <= rtol:
            break
        mid = math.sqrt(a * b)
        if is_unstable(mid):
            b = mid
        else:
            a = mid
    return math.sqrt(a * b)


def stiffness_edges(is_unstable, k_min: float = 1e2, k_max: float = 1e7, n_grid: int = 61,
                    rtol: float = 1e-3) -> list[float]:
    """Stiffnesses in [k_min, k_max] where ``is_unstable(k)`` flips: log grid, then bisection."""
    ks = np.geomspace(k_min, k_max, n_grid)
    flags = [bool(is_unstable(k)) for k in ks]
    out = []
    for i in range(n_grid - 1):
        if flags[i] != flags[i + 1]:
            a, b = (ks[i], ks[i + 1]) if not flags[i] else (ks[i + 1], ks[i])
            out.append(bisect_edge(is_unstable, a, b, rtol))
    return out


def edges_to_ranges(edges: list[float], unstable_at_min: bool, k_min: float, k_max: float) -> list[tuple[float, float]]:
    """Unstable intervals from sorted flip points and the state at ``k_min``."""
    pts = [k_min, *edges, k_max]
    state = unstable_at_min
    out = []
    for a, b in zip(pts[:-1], pts[1:]):
        if state:
            out.append((a, b))
        state = not state
    return out
