"""Retuning a baseline along the axes a gain search moves (the adaptation-gap gate's grid, issue 19's searches).

Each axis keeps the law's structure and changes one physical property of it:

* ``k_d``: the set-point stiffness, N/m (a value, not a scale);
* ``bandwidth_scale`` ``s``: ``m_d -> m_d / s^2``, ``b_d -> b_d / s`` — the desired impedance's natural
  frequency on a given stiffness times ``s``, its damping ratio kept;
* ``q_corner_scale`` ``c``: ``tau1 -> c tau1``, ``tau2 -> c tau2`` — Q(s)'s corners ``1/c`` times as fast,
  its high-frequency gain ``tau1/tau2`` kept (robust laws only);
* ``servo_scale`` ``r``: ``k_s -> r^2 k_s``, ``b_s -> r b_s`` — the position servo's natural frequency on
  a given mass times ``r``, its damping ratio kept (position-based laws only);
* ``accel_corner_scale`` ``g``: ``a -> g a`` — the corner of D(s)'s double integration (laws with
  base-acceleration feedback only).

An axis a law does not have must stay at 1 (``InvalidParameterError`` otherwise), so a search cannot
silently move nothing.
"""

from __future__ import annotations

from typing import Any

from fsmm_gym.errors import InvalidParameterError

from .base import ImpedanceBaseline, check_number

RETUNE_AXES = ("k_d", "bandwidth_scale", "q_corner_scale", "servo_scale", "accel_corner_scale")
# the law parameters each scale axis needs (k_d and bandwidth_scale apply to every baseline)
_NEEDS = {"q_corner_scale": "tau1", "servo_scale": "k_s", "accel_corner_scale": "a"}


def retuned(law: ImpedanceBaseline, *, k_d: float | None = None, bandwidth_scale: float = 1.0,
            q_corner_scale: float = 1.0, servo_scale: float = 1.0,
            accel_corner_scale: float = 1.0) -> ImpedanceBaseline:
    """A new law of ``law``'s class moved along the axes of the module docstring.

    Raises:
        InvalidParameterError: A scale that is not a finite number > 0, ``k_d`` not > 0, or an axis
            other than 1 that ``law`` does not have (e.g. ``q_corner_scale`` on a law without Q(s)).
    """
    scales = {"bandwidth_scale": bandwidth_scale, "q_corner_scale": q_corner_scale, "servo_scale": servo_scale,
              "accel_corner_scale": accel_corner_scale}
    for name, value in scales.items():
        check_number(name, value, positive=True)
    params: dict[str, Any] = law.parameters()
    for axis, needed in _NEEDS.items():
        if scales[axis] != 1.0 and needed not in params:
            raise InvalidParameterError(axis, scales[axis], f"needs a law with {needed!r}; "
                                                            f"{type(law).__name__} has none (keep it at 1)")
    s = bandwidth_scale
    params["m_d"], params["b_d"] = law.m_d / s ** 2, law.b_d / s
    if k_d is not None:
        params["k_d"] = check_number("k_d", k_d, positive=True)
    if "tau1" in params:
        params["tau1"], params["tau2"] = params["tau1"] * q_corner_scale, params["tau2"] * q_corner_scale
    if "k_s" in params:
        params["k_s"], params["b_s"] = params["k_s"] * servo_scale ** 2, params["b_s"] * servo_scale
    if "a" in params:
        params["a"] = params["a"] * accel_corner_scale
    return type(law)(**params)


def setting_name(setting: dict[str, float]) -> str:
    """A short name of a grid point, e.g. ``kd10-bw0.5-q2`` (axes in ``RETUNE_AXES`` order)."""
    short = {"k_d": "kd", "bandwidth_scale": "bw", "q_corner_scale": "q", "servo_scale": "sv",
             "accel_corner_scale": "a"}
    return "-".join(f"{short[k]}{setting[k]:g}" for k in RETUNE_AXES if k in setting)
