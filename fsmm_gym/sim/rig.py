"""Constants of the 2-DOF lab rig (report Table 4.1 and Appendix A) and the 1-DOF example.

Derivations (units in names):

* Motor torque limits. Table A.2 gives torque constants of 18.121 N·m/A (motor 1)
  and 2.602 N·m/A (motor 2). These already include the harmonic-drive ratios
  (a bare 90 W motor has about 0.18 N·m/A; 0.18 × 100 = 18.1), so the joint torque
  is ``K_t · i``. With the amplifier limited to the peak current:
  ``tau_max_1 = 15 A × 18.121 = 271.8 N·m``, ``tau_max_2 = 5.4 A × 2.602 = 14.05 N·m``.
  The rated (continuous) torques are 54.4 N·m and 4.68 N·m.
* Reflected rotor inertia. Motor 1 lists 0.000026 kg·m² "(armature)", i.e. at the
  motor shaft: at the joint it is ``0.000026 × 100² = 0.26 kg·m²``. Motor 2 lists
  0.0021 kg·m² without that label; read at the motor shaft it would reflect to
  5.25 kg·m² (twenty times motor 1's, for a 20 W motor of 0.78 kg), so it is taken
  as the output-side value: 0.0021 kg·m² at the joint.
* Encoders: 1000 ppr on the motor shaft, decoded in quadrature (4 counts per
  line) and reduced by the gear: ``2π / (4 · 1000 · N)`` rad per count at the joint.
* Base springs: the platform carries the platform and both arms, so its first mode
  with the arm held rigid is ``f = sqrt(k_b / m_carried) / 2π``; the nominal
  ``k_b`` is chosen for 7 Hz (report section 4.1.1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

STANDARD_GRAVITY = 9.80665  # m/s²


@dataclass(frozen=True)
class MotorSpec:
    """A geared DC motor of Table A.2."""

    torque_constant_nm_per_a: float  # at the joint (gear included)
    peak_current_a: float
    rated_current_a: float
    rotor_inertia_kgm2: float
    rotor_inertia_at_motor_shaft: bool
    gear_reduction: float  # N: motor turns per joint turn
    encoder_lines_per_rev: int = 1000

    @property
    def peak_torque_nm(self) -> float:
        return self.torque_constant_nm_per_a * self.peak_current_a

    @property
    def rated_torque_nm(self) -> float:
        return self.torque_constant_nm_per_a * self.rated_current_a

    @property
    def reflected_inertia_kgm2(self) -> float:
        scale = self.gear_reduction**2 if self.rotor_inertia_at_motor_shaft else 1.0
        return self.rotor_inertia_kgm2 * scale

    @property
    def encoder_resolution_rad(self) -> float:
        return 2.0 * math.pi / (4 * self.encoder_lines_per_rev * self.gear_reduction)


MOTOR_1 = MotorSpec(18.121, 15.0, 3.0, 0.000026, True, 100.0)
MOTOR_2 = MotorSpec(2.602, 5.4, 1.8, 0.0021, False, 50.0)


@dataclass(frozen=True)
class PlanarArmSpec:
    """Rigid two-link arm of Table 4.1, moving in the horizontal plane."""

    link_lengths_m: tuple[float, float] = (0.202, 0.1625)
    link_masses_kg: tuple[float, float] = (6.97, 2.76)
    com_distances_m: tuple[float, float] = (0.0524, 0.1288)
    com_inertias_kgm2: tuple[float, float] = (0.2262, 0.0098)
    motors: tuple[MotorSpec, MotorSpec] = (MOTOR_1, MOTOR_2)

    @property
    def total_mass_kg(self) -> float:
        return sum(self.link_masses_kg)

    @property
    def joint_armature_kgm2(self) -> tuple[float, float]:
        return tuple(m.reflected_inertia_kgm2 for m in self.motors)  # type: ignore[return-value]

    @property
    def torque_limits_nm(self) -> tuple[float, float]:
        return tuple(m.peak_torque_nm for m in self.motors)  # type: ignore[return-value]

    @property
    def encoder_resolutions_rad(self) -> tuple[float, float]:
        return tuple(m.encoder_resolution_rad for m in self.motors)  # type: ignore[return-value]


LAB_ARM = PlanarArmSpec()
LAB_BASE_MASS_KG = 11.97
LAB_BASE_FREQUENCY_HZ = 7.0

# Contact pose of the 2-DOF rig: elbow at 90° (maximum manipulability l1·l2),
# tip pressing along +X into a wall whose surface normal is -X (report Fig 4.4).
CONTACT_JOINT_ANGLES_RAD = (-math.pi / 4.0, math.pi / 2.0)

# The report's 1-DOF example (Figs 3.7-3.16).
EXAMPLE_EE_MASS_KG = 10.0
EXAMPLE_BASE_MASS_KG = 15.0
EXAMPLE_BASE_STIFFNESS_N_PER_M = 37500.0
EXAMPLE_BASE_DAMPING_NS_PER_M = 150.0


@dataclass(frozen=True)
class SensorSpec:
    """Sensor data of Appendix A (see the module docstring for the derivations)."""

    force_resolution_n: float = 1.0 / 32.0  # 16-bit DAQ F/T system, Fx and Fy
    force_range_n: float = 660.0
    force_noise_std_n: float = 1.0 / 32.0  # one count of white noise
    accel_range_m_s2: float = 1.7 * STANDARD_GRAVITY
    accel_noise_density_m_s2_per_sqrt_hz: float = 110e-6 * STANDARD_GRAVITY
    accel_bandwidth_hz: float = 2500.0
    linear_encoder_resolution_m: float = 1e-6  # 1-DOF model's linear scale

    def accel_noise_std(self, sample_rate_hz: float) -> float:
        """White-noise std of an accelerometer sample, band-limited to min(BW, Nyquist)."""
        bandwidth = min(self.accel_bandwidth_hz, 0.5 * sample_rate_hz)
        return self.accel_noise_density_m_s2_per_sqrt_hz * math.sqrt(bandwidth)


LAB_SENSORS = SensorSpec()
