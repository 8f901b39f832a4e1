"""Named episode parameters: units, valid domains, and the derived quantities.

Primary parameters are drawn at every reset (``fsmm_gym.tasks.randomization``); derived ones
follow from them unless pinned through ``reset(options=...)``:

* ``wall_damping = 2 · wall_damping_ratio · sqrt(wall_stiffness · m_tip)``
* ``base_stiffness = m_carried · (2π · base_natural_frequency_hz)²``
* ``base_damping = 2 · base_damping_ratio · sqrt(base_stiffness · m_carried)``

where ``m_tip`` is the nominal effective mass of the tip along the wall normal and
``m_carried`` the mass the base springs carry (model-specific, see the envs).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from fsmm_gym.errors import ConflictingParametersError, InvalidParameterError, UnknownParameterError


@dataclass(frozen=True)
class ParameterInfo:
    """Unit, meaning and valid open/closed interval of one named parameter."""

    name: str
    unit: str
    description: str
    low: float = 0.0
    low_inclusive: bool = False
    high: float = math.inf

    def validate(self, value: object) -> float:
        """Return ``value`` as float, or raise InvalidParameterError saying why not.

        A number or a numeric string (YAML 1.1 reads ``1.0e3`` as one) is accepted; a bool
        (``True`` would silently read as 1.0), a complex number or an integer too large for a
        float is not.
        """
        if isinstance(value, (bool, np.bool_)):
            raise InvalidParameterError(self.name, value, "must be a real number, not a bool")
        try:
            x = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise InvalidParameterError(self.name, value, "must be a real number") from None
        except OverflowError:
            raise InvalidParameterError(self.name, value, "must be finite (too large for a float)") from None
        if not math.isfinite(x):
            raise InvalidParameterError(self.name, value, "must be finite")
        too_low = x < self.low if self.low_inclusive else x <= self.low
        if too_low or x > self.high:
            left = "[" if self.low_inclusive else "("
            raise InvalidParameterError(
                self.name, value, f"must lie in {left}{self.low}, {self.high}] {self.unit}".rstrip()
            )
        return x


def _info(name: str, unit: str, description: str, **kw: float | bool) -> ParameterInfo:
    return ParameterInfo(name, unit, description, **kw)  # type: ignore[arg-type]


PARAMETERS: dict[str, ParameterInfo] = {
    p.name: p
    for p in (
        _info("wall_stiffness", "N/m", "normal stiffness of the wall", high=1e9),
        _info("wall_damping", "N·s/m", "normal damping of the wall", low_inclusive=True, high=1e7),
        _info("wall_damping_ratio", "", "wall damping relative to the nominal tip mass", low_inclusive=True, high=10.0),
        _info("wall_position_offset", "m", "wall surface shift along +X from its nominal place",
              low=-0.01, low_inclusive=True, high=0.01),
        _info("ee_mass", "kg", "end-effector mass (1-DOF model)", high=1e3),
        _info("base_mass", "kg", "mass of the platform", high=1e4),
        _info("base_natural_frequency_hz", "Hz", "first mode of the base with the arm held rigid", high=1e3),
        _info("base_damping_ratio", "", "damping ratio of the base mode", low_inclusive=True, high=10.0),
        _info("base_stiffness", "N/m", "stiffness of the base springs, per horizontal axis", high=1e9),
        _info("base_damping", "N·s/m", "damping of the base, per horizontal axis", low_inclusive=True, high=1e7),
        _info("preload_force", "N", "target normal force before the step", high=500.0),
        _info("target_force", "N", "target normal force after the step", high=500.0),
        _info("sensor_noise_scale", "", "multiplier of the Appendix A sensor noise", low_inclusive=True, high=100.0),
        _info("friction_coefficient", "", "Coulomb friction coefficient of the wall surface (rig)", low_inclusive=True,
              high=10.0),
    )
}

# derived name -> the primary it replaces
DERIVED_FROM = {
    "wall_damping": "wall_damping_ratio",
    "base_stiffness": "base_natural_frequency_hz",
    "base_damping": "base_damping_ratio",
}


def validate_options(options: Mapping[str, object], allowed: set[str],
                     infos: Mapping[str, ParameterInfo] = PARAMETERS) -> dict[str, float]:
    """Check names, values and conflicts of ``reset(options=...)`` parameter pins.

    Args:
        options: Parameter name -> value.
        allowed: The names the env accepts (``Task.allowed_options``).
        infos: The domain of each name (``PARAMETERS`` and a task's own parameters).

    Returns:
        The pinned values as floats.

    Raises:
        InvalidParameterError: ``options`` is not a mapping, or a value is out of its domain.
        UnknownParameterError: A name is not in ``allowed``.
        ConflictingParametersError: A derived parameter and its primary are both pinned.
    """
    if not isinstance(options, Mapping):
        raise InvalidParameterError("options", options, "must be a mapping of parameter names to values")
    pinned: dict[str, float] = {}
    for name, value in options.items():
        if not isinstance(name, str) or name not in allowed:
            raise UnknownParameterError(str(name), sorted(allowed), where="reset option")
        pinned[name] = infos[name].validate(value)
    for derived, primary in DERIVED_FROM.items():
        if derived in pinned and primary in pinned:
            raise ConflictingParametersError(
                f"options pin both {derived!r} and {primary!r}, which determine the same quantity; pin one"
            )
    return pinned


def resolve_derived(values: dict[str, float], pinned: dict[str, float], tip_mass: float, carried_mass: float) -> dict[str, float]:
    """Fill in the derived parameters (or the primaries, where a derived one is pinned).

    Args:
        values: primary values (drawn or pinned), by name.
        pinned: values fixed through options; a pinned derived value wins.
        tip_mass: effective tip mass along the wall normal, kg.
        carried_mass: mass on the base springs, kg.
    """
    out = dict(values)
    k_w = out["wall_stiffness"]
    if "wall_damping" in pinned:
        out["wall_damping"] = pinned["wall_damping"]
        out["wall_damping_ratio"] = out["wall_damping"] / (2.0 * math.sqrt(k_w * tip_mass))
    else:
        out["wall_damping"] = 2.0 * out["wall_damping_ratio"] * math.sqrt(k_w * tip_mass)
    if "base_stiffness" in pinned:
        out["base_stiffness"] = pinned["base_stiffness"]
        out["base_natural_frequency_hz"] = math.sqrt(out["base_stiffness"] / carried_mass) / (2.0 * math.pi)
    else:
        out["base_stiffness"] = carried_mass * (2.0 * math.pi * out["base_natural_frequency_hz"]) ** 2
    k_b = out["base_stiffness"]
    if "base_damping" in pinned:
        out["base_damping"] = pinned["base_damping"]
        out["base_damping_ratio"] = out["base_damping"] / (2.0 * math.sqrt(k_b * carried_mass))
    else:
        out["base_damping"] = 2.0 * out["base_damping_ratio"] * math.sqrt(k_b * carried_mass)
    return out
