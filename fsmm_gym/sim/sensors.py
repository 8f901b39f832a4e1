"""Sensor models of Appendix A: encoders, the 6-axis F/T sensor, the 2-axis accelerometer.

* Encoders quantize to their resolution (``fsmm_gym.sim.rig``); velocity is the encoder
  difference over one control period.
* F/T: white noise of one count (1/32 N) times ``sensor_noise_scale``, quantized to
  1/32 N per axis, clipped to ±660 N. (Noise and quantization are applied in the base
  axes; the sensor's X and Y channels have the same resolution.)
* Accelerometer: white noise of 110 µg/√Hz over min(2.5 kHz, Nyquist) bandwidth times
  ``sensor_noise_scale``, clipped to ±1.7 g.

With ``enabled=False`` every reading is exact (for comparisons with theory).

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


# sensor constants: C_ENABLED, C_FORCE_RES, C_FORCE_LIM, C_ACCEL_LIM, C_INV_DT, then one encoder resolution per joint
C_ENABLED, C_FORCE_RES, C_FORCE_LIM, C_ACCEL_LIM, C_INV_DT, C_ENCODER = range(6)


@dataclass(frozen=True)
class MeasurementRow:
    """A measurement row for ``n`` joints (= task dimensions, 1 or 2): columns ``[0, n)`` encoder
    positions, ``[n, 2n)`` encoder rates, ``[2n, 3n)`` F/T force (base axes), ``[3n, 4n)``
    accelerometer, ``4n`` target normal force, then the previous encoder reading and whether
    there is one (the compiled ``measure``, ``law_command`` and ``encode_row`` use these offsets)."""

    n: int

    @property
    def size(self) -> int:  # + previous encoder reading (n) and whether there is one
        return 5 * self.n + 2

    def measurement(self, row: np.ndarray) -> Measurement:
        """The row as a ``Measurement`` (plain floats)."""
        r, n = row.tolist(), self.n
        return Measurement(tuple(r[:n]), tuple(r[n:2 * n]), tuple(r[2 * n:3 * n]), tuple(r[3 * n:4 * n]), r[4 * n])


@njit(cache=True)
def _clip(y, lim):
    return lim if y > lim else (-lim if y < -lim else y)


@njit(cache=True)
def measure(n, consts, stds, joints, contact_force, accel, target, noise, row):
    """One sample into ``row``: true joints/accel arrays, true contact force (N), target (N).

    ``noise`` holds ``2 n`` standard-normal draws (force axes, then accelerometer axes);
    ``stds`` is ``(force_std, accel_std)`` of the episode.
    """
    prev, has_prev = 4 * n + 1, 5 * n + 1
    for i in range(n):
        f_true = -contact_force if i == 0 else 0.0  # the wall pushes along -X only
        if consts[C_ENABLED] != 0.0:
            r = consts[C_ENCODER + i]
            row[i] = np.rint(joints[i] / r) * r
            res = consts[C_FORCE_RES]
            row[2 * n + i] = _clip(np.rint((f_true + stds[0] * noise[i]) / res) * res, consts[C_FORCE_LIM])
            row[3 * n + i] = _clip(accel[i] + stds[1] * noise[n + i], consts[C_ACCEL_LIM])
        else:
            row[i] = joints[i]
            row[2 * n + i] = f_true
            row[3 * n + i] = accel[i]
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
