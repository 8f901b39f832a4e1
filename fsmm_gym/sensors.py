"""Sensor models of Appendix A: encoders, the 6-axis F/T sensor, the 2-axis accelerometer.

* Encoders quantize to their resolution (``fsmm_gym.rig``); velocity is the encoder
  difference over one control period.
* F/T: white noise of one count (1/32 N) times ``sensor_noise_scale``, quantized to
  1/32 N per axis, clipped to ±660 N. (Noise and quantization are applied in the base
  axes; the sensor's X and Y channels have the same resolution.)
* Accelerometer: white noise of 110 µg/√Hz over min(2.5 kHz, Nyquist) bandwidth times
  ``sensor_noise_scale``, clipped to ±1.7 g.

With ``enabled=False`` every reading is exact (for comparisons with theory).
"""

from __future__ import annotations

from fsmm_gym.controller import Measurement
from fsmm_gym.rig import SensorSpec


def _quantize(x: float, step: float) -> float:
    return round(x / step) * step


def _clip(x: float, limit: float) -> float:
    return limit if x > limit else (-limit if x < -limit else x)


class SensorSuite:
    """Turns true signals into a ``Measurement`` at each control tick."""

    def __init__(self, spec: SensorSpec, encoder_resolutions: tuple[float, ...], task_dim: int,
                 control_dt_s: float, enabled: bool = True) -> None:
        self.spec = spec
        self.encoder_resolutions = encoder_resolutions
        self.task_dim = task_dim
        self.control_dt_s = control_dt_s
        self.enabled = enabled
        self.n_noise_channels = 2 * task_dim  # force axes then accelerometer axes
        self.set_noise_scale(1.0)
        self._previous: tuple[float, ...] | None = None

    def set_noise_scale(self, scale: float) -> None:
        self._force_std = self.spec.force_noise_std_n * scale
        self._accel_std = self.spec.accel_noise_std(1.0 / self.control_dt_s) * scale

    def reset(self) -> None:
        self._previous = None

    def measure(self, joints: tuple[float, ...], force: tuple[float, ...], accel: tuple[float, ...],
                target_force: float, noise: list[float] | None) -> Measurement:
        """One sample; ``noise`` holds ``n_noise_channels`` standard-normal draws."""
        if self.enabled:
            s = self.spec
            q = tuple(_quantize(x, r) for x, r in zip(joints, self.encoder_resolutions))
            n = noise or [0.0] * self.n_noise_channels
            d = self.task_dim
            f = tuple(_clip(_quantize(force[i] + self._force_std * n[i], s.force_resolution_n), s.force_range_n)
                      for i in range(d))
            a = tuple(_clip(accel[i] + self._accel_std * n[d + i], s.accel_range_m_s2) for i in range(d))
        else:
            q, f, a = joints, force, accel
        previous = self._previous if self._previous is not None else q
        dt = self.control_dt_s
        v = tuple((x - x0) / dt for x, x0 in zip(q, previous))
        self._previous = q
        return Measurement(q, v, f, a, target_force)
