"""The task of ``FSMMSurfaceFollow-v0``: slide along the wall holding the normal force (issue 18, task 5).

The target steps from ``preload_force`` to ``hold_force_n`` (15–30 N) at ``force_step_time_s``;
from ``SLIDE_START_S`` the inner law's set-point slides along the wall (+Y) and back, a triangle
wave over ``SPAN_M`` (10 cm, from the contact point) at ``slide_speed_m_s`` (2–10 cm/s). The wall
(``fsmm_gym.sim.physics``) has Coulomb friction ``friction_coefficient`` (0.1–1.0) times a factor per
patch (``patch_friction_scale_i``, 0.7–1.3), a stiffness factor per patch
(``patch_stiffness_scale_i``, 0.5–2, log-uniform; ``N_PATCHES`` patches of ``SPAN_M / N_PATCHES``
along the span), a tilt about the vertical ``wall_tilt_deg`` (±2°) and a waviness
``wave_amplitude_m`` (0–0.5 mm) of wavelength ``wave_length_m`` (2–5 cm). The friction drag excites
the base. The observation adds ``setpoint_offset`` (the set-point's offset along the wall / 0.1 m,
a command every controller sees); ``info`` adds ``tangential_error_m``, the tip's world Y minus the
commanded one at the step's end. Metrics of interest: normal-force error, contact losses, the
tangential error. Reward, cost and end are the defaults. Rig only.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import numpy as np

from fsmm_gym.sim.physics import PhysicsParameters
from fsmm_gym.sim.rig import CONTACT_JOINT_ANGLES_RAD, LAB_ARM
from fsmm_gym.sim.kinematics import PlanarArm
from fsmm_gym.sim.wall import N_PATCHES
from fsmm_gym.tasks.base import StepTrace, Task, TickTimes
from fsmm_gym.tasks.parameters import ParameterInfo

EPISODE_S = 6.0
SLIDE_START_S = 1.5  # s, after the force step
SPAN_M = 0.10  # m, how far along the wall the set-point slides
SETPOINT_SCALE_M = 0.1  # m, the observation's unit of the set-point offset
CONTACT_Y_M = PlanarArm(LAB_ARM).tip_position(*CONTACT_JOINT_ANGLES_RAD)[1]  # the contact point's Y, m


def _info(name: str, unit: str, meaning: str, low: float, high: float) -> ParameterInfo:
    return ParameterInfo(name, unit, meaning, low=low, low_inclusive=True, high=high)


def _patches(kind: str, meaning: str, nominal: float, distribution: str, low: float, high: float) -> dict:
    return {f"patch_{kind}_scale_{i + 1}": (_info(f"patch_{kind}_scale_{i + 1}", "", f"{meaning} of patch {i + 1}",
                                                  0.01, 100.0), nominal, distribution, low, high)
            for i in range(N_PATCHES)}


class SurfaceFollowTask(Task):
    """Hold ``hold_force_n`` while the set-point slides along a rough, patchy, tilted wall (module docstring)."""

    channels = ("normal_force_target", "setpoint_tangential_offset")
    schedule_parameters = ("preload_force", "hold_force_n", "slide_speed_m_s")
    parameter_ranges = {
        "hold_force_n": (_info("hold_force_n", "N", "target normal force after the step", 0.0, 500.0), 20.0,
                         "uniform", 15.0, 30.0),
        "slide_speed_m_s": (_info("slide_speed_m_s", "m/s", "speed of the set-point along the wall", 0.0, 1.0),
                            0.05, "uniform", 0.02, 0.10),
        "friction_coefficient": (_info("friction_coefficient", "", "Coulomb friction of the wall", 0.0, 5.0), 0.5,
                                 "uniform", 0.1, 1.0),
        **_patches("friction", "friction factor", 1.0, "uniform", 0.7, 1.3),
        **_patches("stiffness", "stiffness factor", 1.0, "loguniform", 0.5, 2.0),
        "wall_tilt_deg": (_info("wall_tilt_deg", "deg", "tilt of the wall about the vertical", -10.0, 10.0), 0.0,
                          "uniform", -2.0, 2.0),
        "wave_amplitude_m": (_info("wave_amplitude_m", "m", "waviness of the wall along Y", 0.0, 0.01), 2.5e-4,
                             "uniform", 0.0, 5e-4),
        "wave_length_m": (_info("wave_length_m", "m", "wavelength of that waviness", 1e-3, 1.0), 0.035, "uniform",
                          0.02, 0.05),
    }
    observation_names = ("setpoint_offset",)
    info_keys = ("tangential_error_m",)

    def setpoint_offsets(self, p: Mapping[str, np.ndarray], t: np.ndarray) -> np.ndarray:
        """The set-point's offset along the wall (m) at times ``t`` (B, T) s: a triangle over ``SPAN_M``."""
        phase = np.mod(p["slide_speed_m_s"] * np.maximum(t - SLIDE_START_S, 0.0), 2.0 * SPAN_M)
        return np.where(phase < SPAN_M, phase, 2.0 * SPAN_M - phase)

    def schedules(self, times: TickTimes, p: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        target = np.where(times.end_s < self.force_step_time_s, p["preload_force"], p["hold_force_n"])
        return {"normal_force_target": np.broadcast_to(target, times.end_s.shape),
                "setpoint_tangential_offset": self.setpoint_offsets(p, times.end_s)}

    def physics_parameters(self, p: Mapping[str, float]) -> PhysicsParameters:
        mu = p["friction_coefficient"]
        return dataclasses.replace(
            super().physics_parameters(p), friction_coefficient=mu,
            patch_friction=tuple(mu * p[f"patch_friction_scale_{i + 1}"] for i in range(N_PATCHES)),
            patch_stiffness_scale=tuple(p[f"patch_stiffness_scale_{i + 1}"] for i in range(N_PATCHES)),
            patch_width_m=SPAN_M / N_PATCHES, wall_tilt_rad=math.radians(p["wall_tilt_deg"]),
            wave_amplitude_m=p["wave_amplitude_m"], wave_length_m=p["wave_length_m"])

    def observation(self, time_s: np.ndarray, p: Mapping[str, np.ndarray]) -> np.ndarray:
        return self.setpoint_offsets(p, time_s) / SETPOINT_SCALE_M

    def info(self, step: StepTrace) -> dict[str, np.ndarray]:
        """``tangential_error_m``: tip Y minus the commanded Y at the step's last valid tick, m."""
        rows = np.arange(step.valid_ticks.shape[0])
        last = np.maximum(step.valid_ticks - 1, 0)
        commanded = CONTACT_Y_M + step.schedule["setpoint_tangential_offset"][rows, last]
        return {"tangential_error_m": step.tip_position[rows, last, 1] - commanded}
