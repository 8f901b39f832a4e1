"""Observation vectors: which measured signals, in which order, with which scaling.

Each block is divided by its scale so that typical values are of order one:

============================  ==================  ======================================
block                         scale               meaning
============================  ==================  ======================================
joint positions               1-D: 0.01 m,        encoder readings minus the nominal
                              2-DOF: 0.05 rad     contact configuration
joint velocities              1-D: 0.1 m/s,       encoder difference per control period
                              2-DOF: 0.5 rad/s
force (base axes)             50 N                F/T sensor (force of the wall on the tip)
base acceleration             1.7 g (16.67 m/s²)  accelerometer (so its range maps to ±1)
target force                  50 N                desired normal force now
============================  ==================  ======================================

With ``force_error_integral_observation=True`` one last entry is the integral over the episode
of the force error as the sensors see it, ``∫ (F* - F_measured) / 50 N dt`` (s), clipped to ±2:
the state a memoryless policy needs for integral action.

The privileged block (``privileged_observation=True``) appends the true episode
parameters: ``(log10(wall_stiffness) - 4.5) / 1.5``, ``wall_position_offset / 1 mm``,
``base_mass / nominal - 1``, ``(base_natural_frequency_hz - 7.5) / 2.5`` and
``base_damping_ratio / 0.1``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from fsmm_gym.sim.sensors import Measurement
from fsmm_gym.sim.rig import STANDARD_GRAVITY

FORCE_SCALE_N = 50.0
ACCEL_SCALE_M_S2 = 1.7 * STANDARD_GRAVITY
PRIVILEGED_SIZE = 5
INTEGRAL_LIMIT_S = 2.0  # clip of the integrated force-error observation (in 50 N·s units)


@dataclass(frozen=True)
class ObservationLayout:
    """Encode a Measurement as a float32 vector, and decode it back."""

    n_joints: int
    task_dim: int
    joint_origin: tuple[float, ...]
    position_scale: float
    velocity_scale: float

    @property
    def size(self) -> int:
        return 2 * self.n_joints + 2 * self.task_dim + 1

    def encode(self, m: Measurement, privileged: list[float] | None = None) -> np.ndarray:
        values = [(q - q0) / self.position_scale for q, q0 in zip(m.joint_positions, self.joint_origin)]
        values += [v / self.velocity_scale for v in m.joint_velocities]
        values += [f / FORCE_SCALE_N for f in m.force]
        values += [a / ACCEL_SCALE_M_S2 for a in m.base_acceleration]
        values.append(m.target_force / FORCE_SCALE_N)
        if privileged is not None:
            values += privileged
        return np.asarray(values, dtype=np.float32)

    def decode(self, obs: np.ndarray) -> Measurement:
        """The Measurement an observation was made from (to float32 precision)."""
        o = [float(x) for x in np.asarray(obs, dtype=np.float64).reshape(-1)[: self.size]]
        n, d = self.n_joints, self.task_dim
        q = tuple(x * self.position_scale + q0 for x, q0 in zip(o[:n], self.joint_origin))
        v = tuple(x * self.velocity_scale for x in o[n : 2 * n])
        f = tuple(x * FORCE_SCALE_N for x in o[2 * n : 2 * n + d])
        a = tuple(x * ACCEL_SCALE_M_S2 for x in o[2 * n + d : 2 * n + 2 * d])
        return Measurement(q, v, f, a, o[2 * n + 2 * d] * FORCE_SCALE_N)

    def constants(self) -> np.ndarray:
        """The numbers ``encode_row`` needs: position scale, velocity scale, joint origin."""
        return np.array([self.position_scale, self.velocity_scale, *self.joint_origin])

    def decode_batch(self, obs: np.ndarray) -> np.ndarray:
        """Measurement rows (``fsmm_gym.sim.sensors.MeasurementRow`` columns q, q', f, a, F*) of a batch (B, size)."""
        o = np.asarray(obs, dtype=np.float64)
        n, d = self.n_joints, self.task_dim
        return np.concatenate([o[:, :n] * self.position_scale + np.asarray(self.joint_origin),
                               o[:, n:2 * n] * self.velocity_scale, o[:, 2 * n:2 * n + d] * FORCE_SCALE_N,
                               o[:, 2 * n + d:2 * n + 2 * d] * ACCEL_SCALE_M_S2,
                               o[:, 2 * n + 2 * d:2 * n + 2 * d + 1] * FORCE_SCALE_N], axis=1)


@njit(cache=True)
def encode_row(consts, n, meas, privileged, out):
    """Encode a measurement row (``fsmm_gym.sim.sensors.MeasurementRow``, ``n`` joints) into ``out``
    (float32), as ``ObservationLayout.encode`` does, with the privileged block if ``out`` has room."""
    for i in range(n):
        out[i] = (meas[i] - consts[2 + i]) / consts[0]
        out[n + i] = meas[n + i] / consts[1]
        out[2 * n + i] = meas[2 * n + i] / FORCE_SCALE_N
        out[3 * n + i] = meas[3 * n + i] / ACCEL_SCALE_M_S2
    out[4 * n] = meas[4 * n] / FORCE_SCALE_N
    for j in range(out.shape[0] - (4 * n + 1)):
        out[4 * n + 1 + j] = privileged[j]


def privileged_features(params: dict[str, float], nominal_base_mass: float) -> list[float]:
    """The privileged block for one episode's parameters."""
    return [
        (math.log10(params["wall_stiffness"]) - 4.5) / 1.5,
        params["wall_position_offset"] / 1e-3,
        params["base_mass"] / nominal_base_mass - 1.0,
        (params["base_natural_frequency_hz"] - 7.5) / 2.5,
        params["base_damping_ratio"] / 0.1,
    ]
