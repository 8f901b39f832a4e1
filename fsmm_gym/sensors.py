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
        """One sample; ``noise`` holds ``n_noise_channels`` standard-normal draws (or None)."""
        if self.enabled:  # plain loops: this runs once per control tick
            s, d = self.spec, self.task_dim
            n = noise if noise is not None else [0.0] * self.n_noise_channels
            q = []
            for x, r in zip(joints, self.encoder_resolutions):
                q.append(round(x / r) * r)
            res, lim, std = s.force_resolution_n, s.force_range_n, self._force_std
            f = []
            for i in range(d):
                y = round((force[i] + std * n[i]) / res) * res
                f.append(lim if y > lim else (-lim if y < -lim else y))
            lim, std = s.accel_range_m_s2, self._accel_std
            a = []
            for i in range(d):
                y = accel[i] + std * n[d + i]
                a.append(lim if y > lim else (-lim if y < -lim else y))
            q_t, f_t, a_t = tuple(q), tuple(f), tuple(a)
        else:
            q_t, f_t, a_t = joints, force, accel
        previous = self._previous if self._previous is not None else q_t
        inv_dt = 1.0 / self.control_dt_s
        v = []
        for x, x0 in zip(q_t, previous):
            v.append((x - x0) * inv_dt)
        self._previous = q_t
        return Measurement(q_t, tuple(v), f_t, a_t, target_force)
