"""Checks of option values, shared by every layer: each raises ``InvalidParameterError`` naming the value."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from fsmm_gym.errors import InvalidParameterError


def require(name: str, value: Any, ok: bool, reason: str) -> None:
    """Raise InvalidParameterError(name, value, reason) unless ``ok``."""
    if not ok:
        raise InvalidParameterError(name, value, reason)


def real_number(name: str, value: Any, low: float = 0.0, *, positive: bool = False) -> float:
    """``value`` as a finite float ``>= low`` (``> low`` with ``positive``); not a bool."""
    ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, (bool, np.bool_))
    require(name, value, ok, "must be a real number")
    try:
        x = float(value)
    except OverflowError:
        raise InvalidParameterError(name, value, "is too large for a float") from None
    require(name, value, math.isfinite(x) and (x > low if positive else x >= low),
            f"must be finite and {'>' if positive else '>='} {low}")
    return x


def flag(name: str, value: Any) -> bool:
    """``value`` as a bool; only True or False (or NumPy's) pass."""
    require(name, value, isinstance(value, (bool, np.bool_)), "must be True or False")
    return bool(value)
