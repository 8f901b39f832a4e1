"""The task of ``FSMMLayeredWall-v0``: a force step on a wall whose stiffness changes under the
surface at an unknown depth (issue 18, task 4).

The target ramps from ``preload_force`` to ``target_force`` over ``RAMP_S`` (1.5 s) from
``force_step_time_s`` (a press into the material, rather than ``FSMMContact-v0``'s step, so that the
layer is met inside the scored window: the force error counts from 0.5 s after the ramp starts, and
a step's rise would be over before it); the wall's surface has the episode's ``wall_stiffness`` ``k_s`` (1e3–1e6 N/m) and
a layer below it (``fsmm_gym.sim.wall.normal_force``), of the kind ``layer_kind`` (the floor of a
uniform draw in [0, 2)):

* 0, a **puncture**: the surface is a skin that breaks when pressed to its depth ``h`` and gives
  way to a soft core ``k_l = k_s / 10^r``: the force drops to zero, the tip plunges until the
  core holds the target;
* 1, a **backing plate**: the surface is a soft layer on a stiff plate ``k_l = min(k_s 10^r,
  MAX_LAYER_STIFFNESS)`` behind it: the wall's stiffness jumps during the step.

``r`` = ``layer_ratio_decades`` (1–3). The depth puts the layer where the step's force passes
``layer_force_fraction`` (0.3–0.8) of the way from the preload to the target on the surface alone:
``h = (F_pre + φ (F* - F_pre)) / k_s``, so it is met during every episode's ramp (about φ × 1.5 s
after it starts, later by the loop's lag) and nobody is told where. Metrics of interest: plunge depth (``info["penetration"]``), overshoot, recovery, stability
after the change. Reward, cost and end are the defaults.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from fsmm_gym.sim.physics import PhysicsParameters
from fsmm_gym.tasks.force_step import ContactTask
from fsmm_gym.tasks.parameters import ParameterInfo

LAYER_KINDS = ("puncture", "backing_plate")
MAX_LAYER_STIFFNESS = 3.0e6  # N/m, the stiffest plate (the explicit step holds it on the rig)
MIN_LAYER_STIFFNESS = 10.0  # N/m, the softest core
RAMP_S = 1.5  # s, duration of the target's ramp from the preload to the target


def _info(name: str, unit: str, meaning: str, high: float) -> ParameterInfo:
    return ParameterInfo(name, unit, meaning, low=0.0, low_inclusive=True, high=high)


class LayeredWallTask(ContactTask):
    """A force ramp on a punctured skin or a soft layer on a plate (module docstring)."""

    parameter_ranges = {
        "layer_kind": (_info("layer_kind", "", "floor of it indexes LAYER_KINDS", 1.999999), 0.0, "uniform",
                       0.0, 1.999999),
        "layer_ratio_decades": (_info("layer_ratio_decades", "decades", "layer stiffness / surface stiffness, log10 "
                                      "(down for a puncture, up for a plate)", 6.0), 2.0, "uniform", 1.0, 3.0),
        "layer_force_fraction": (_info("layer_force_fraction", "", "where in the step the layer is met", 1.0), 0.5,
                                 "uniform", 0.3, 0.8),
    }

    def target_forces(self, p: Mapping[str, np.ndarray], times_s: np.ndarray) -> np.ndarray:
        """Target normal force (N) at ``times_s`` (B, T): the preload, then the ramp to ``target_force``."""
        progress = np.clip((times_s - self.force_step_time_s) / RAMP_S, 0.0, 1.0)
        return p["preload_force"] + progress * (p["target_force"] - p["preload_force"])

    def layer(self, p: Mapping[str, float]) -> tuple[float, float, bool]:
        """``(depth m, layer stiffness N/m, whether the surface breaks)`` of an episode."""
        k_s = p["wall_stiffness"]
        f_meet = p["preload_force"] + p["layer_force_fraction"] * (p["target_force"] - p["preload_force"])
        puncture = int(p["layer_kind"]) == 0
        ratio = 10.0 ** p["layer_ratio_decades"]
        k_l = max(k_s / ratio, MIN_LAYER_STIFFNESS) if puncture else min(k_s * ratio, MAX_LAYER_STIFFNESS)
        return f_meet / k_s, k_l, puncture

    def physics_parameters(self, p: Mapping[str, float]) -> PhysicsParameters:
        depth, stiffness, breaks = self.layer(p)
        return dataclasses.replace(super().physics_parameters(p), layer_depth_m=depth, layer_stiffness=stiffness,
                                   layer_breaks=breaks)
