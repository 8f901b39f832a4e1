"""Sensor models of Appendix A: encoders, the 6-axis F/T sensor, the 2-axis accelerometer.

* Encoders quantize to their resolution (``fsmm_gym.sim.rig``); velocity is the encoder
  difference over one control period.
* F/T: white noise of one count (1/32 N) times ``sensor_noise_scale``, quantized to
  1/32 N per axis, clipped to ±660 N. (Noise and quantization are applied in the base
  axes; the sensor's X and Y channels have the same resolution.)
* Accelerometer: white noise of 110 µg/√Hz over min(2.5 kHz, Nyquist) bandwidth times
  ``sensor_noise_scale``, clipped to ±1.7 g.

With ``enabled=False`` every reading is exact (for comparisons with theory).

Sensor effects a task may schedule per tick (``measure``'s ``effects``): a bias added to the F/T
reading (N per axis, e.g. a thermal drift), a first-order low-pass of the F/T signal before it is
quantized (``y += α (x - y)`` per control tick, ``α = 1 - exp(-2π f_c dt)``, started at the first
filtered sample; a sensor's anti-aliasing or a slow digital filter), and a delay of the F/T reading
by a whole number of control ticks (at most ``MAX_FORCE_DELAY_TICKS``; the row keeps a ring of past
readings, filled with the first reading of the episode).

A sample lives in a *measurement row* (``MeasurementRow``: encoder positions and rates, F/T
force, acceleration, target force, and the previous encoder reading); ``measure`` fills one
and is compiled, so that the batched core calls it at every control tick of every episode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from fsmm_gym.sim.rig import SensorSpec

@dataclass(slots=True)
class Measurement:
    """One control-period sample of the rig's sensors.

    Attributes:
        joint_positions: encoder readings (m for the 1-DOF slide, rad for the hinges).
        joint_velocities: encoder difference over one control period (m/s or rad/s).
        force: F/T sensor, force of the environment on the tip in base axes (N).
            Pressing into the wall (normal -X) gives a negative X component.
        base_acceleration: accelerometer under the base, along the base axes (m/s²).
        target_force: desired normal force on the wall (N, positive pushes into it).
    """

    joint_positions: tuple[float, ...]
    joint_velocities: tuple[float, ...]
    force: tuple[float, ...]
    base_acceleration: tuple[float, ...]
    target_force: float


MAX_FORCE_DELAY_TICKS = 64  # longest F/T delay, control ticks (64 ms at 1 kHz)

# sensor constants: C_ENABLED, C_FORCE_RES, C_FORCE_LIM, C_ACCEL_LIM, C_INV_DT, then one encoder resolution per joint
C_ENABLED, C_FORCE_RES, C_FORCE_LIM, C_ACCEL_LIM, C_INV_DT, C_ENCODER = range(6)


@dataclass(frozen=True)
class MeasurementRow:
    """A measurement row for ``n`` joints (= task dimensions, 1 or 2): columns ``[0, n)`` encoder
    positions, ``[n, 2n)`` encoder rates, ``[2n, 3n)`` F/T force (base axes), ``[3n, 4n)``
    accelerometer, ``4n`` target normal force, then the previous encoder reading and whether
    there is one, the set-point's tangential offset (m, ``setpoint_column``: a command, written by
    the batched core), the F/T delay ring's position and the ring (``MAX_FORCE_DELAY_TICKS`` past
    F/T readings), then the F/T low-pass state (``n`` values and whether it started) (the compiled
    ``measure``, ``law_command`` and ``encode_row`` use these offsets)."""

    n: int

    @property
    def setpoint_column(self) -> int:
        return 5 * self.n + 2

    @property
    def size(self) -> int:
        return lowpass_column(self.n) + self.n + 1


    def measurement(self, row: np.ndarray) -> Measurement:
        """The row as a ``Measurement`` (plain floats)."""
        r, n = row.tolist(), self.n
        return Measurement(tuple(r[:n]), tuple(r[n:2 * n]), tuple(r[2 * n:3 * n]), tuple(r[3 * n:4 * n]), r[4 * n])


def lowpass_column(n: int) -> int:
    """First column of the F/T low-pass state in a measurement row for ``n`` joints."""
    return 5 * n + 4 + MAX_FORCE_DELAY_TICKS * n


@njit(cache=True, inline="always")
def _clip(y, lim):
    return lim if y > lim else (-lim if y < -lim else y)


@njit(cache=True, inline="always")
def measure(n, consts, stds, joints, force, accel, target, noise, effects, row):
    """One sample into ``row``: true joints and accelerations (arrays), the true force of the wall
    on the tip in base axes (``force``, N, ``n`` axes), the target normal force (N).

    ``noise`` holds ``2 n`` standard-normal draws (force axes, then accelerometer axes);
    ``stds`` is ``(force_std, accel_std)`` of the episode; ``effects`` is the F/T bias (N, ``n``
    axes), its delay (control ticks, a whole number in [0, MAX_FORCE_DELAY_TICKS)) and its
    low-pass gain ``α`` per tick (0: none).
    """
    prev, has_prev = 4 * n + 1, 5 * n + 1
    at, ring = 5 * n + 3, 5 * n + 4
    lp, alpha = ring + MAX_FORCE_DELAY_TICKS * n, effects[n + 1]
    enabled = consts[C_ENABLED] != 0.0
    for i in range(n):
        f = force[i] + effects[i] + (stds[0] * noise[i] if enabled else 0.0)
        if alpha > 0.0:  # the low-pass (sensor module docstring), started at its first sample
            f = f if row[lp + n] == 0.0 else row[lp + i] + alpha * (f - row[lp + i])
            row[lp + i] = f
        if enabled:
            r = consts[C_ENCODER + i]
            row[i] = np.rint(joints[i] / r) * r
            res = consts[C_FORCE_RES]
            row[2 * n + i] = _clip(np.rint(f / res) * res, consts[C_FORCE_LIM])
            row[3 * n + i] = _clip(accel[i] + stds[1] * noise[n + i], consts[C_ACCEL_LIM])
        else:
            row[i] = joints[i]
            row[2 * n + i] = f
            row[3 * n + i] = accel[i]
    if alpha > 0.0:
        row[lp + n] = 1.0
    delay = int(effects[n])
    if delay > 0 or row[at] != 0.0:  # the ring runs once a delay was asked for
        if row[at] == 0.0:  # the ring starts: filled with this reading
            for j in range(MAX_FORCE_DELAY_TICKS):
                for i in range(n):
                    row[ring + j * n + i] = row[2 * n + i]
        pos = int(row[at]) % MAX_FORCE_DELAY_TICKS
        for i in range(n):
            row[ring + pos * n + i] = row[2 * n + i]
        old = (pos - delay) % MAX_FORCE_DELAY_TICKS
        for i in range(n):
            row[2 * n + i] = row[ring + old * n + i]
        row[at] = float(pos + 1 + MAX_FORCE_DELAY_TICKS)  # never 0 again this episode
    inv_dt = consts[C_INV_DT]
    for i in range(n):
        previous = row[prev + i] if row[has_prev] != 0.0 else row[i]
        row[n + i] = (row[i] - previous) * inv_dt
        row[prev + i] = row[i]
    row[has_prev] = 1.0
    row[4 * n] = target


class SensorSuite:
    """The sensor constants of one env and the per-episode noise levels."""

    def __init__(self, spec: SensorSpec, encoder_resolutions: tuple[float, ...], task_dim: int,
                 control_dt_s: float, enabled: bool = True) -> None:
        self.spec = spec
        self.encoder_resolutions = encoder_resolutions
        self.task_dim = task_dim
        self.control_dt_s = control_dt_s
        self.enabled = enabled
        self.n_noise_channels = 2 * task_dim  # force axes then accelerometer axes
        self.row = MeasurementRow(task_dim)
        self.constants = np.array([float(enabled), spec.force_resolution_n, spec.force_range_n,
                                   spec.accel_range_m_s2, 1.0 / control_dt_s, *encoder_resolutions])

    def noise_stds(self, scale: float) -> tuple[float, float]:
        """(F/T noise std in N, accelerometer noise std in m/s²) at ``sensor_noise_scale``."""
        return (self.spec.force_noise_std_n * scale, self.spec.accel_noise_std(1.0 / self.control_dt_s) * scale)
