"""An energy tank on the residual force: the learned correction may inject only bounded energy.

The residual ``r`` (N, at the tip, base axes) does work on the arm at the rate ``P = r · v``,
with ``v = J(q) q̇`` the measured tip velocity relative to the base (the actuators act between
base and arm: ``τ · q̇ = Jᵀ r · q̇ = r · v``). A tank of capacity ``E_max`` (J), full at reset,
pays for that work at every control tick (Ferraguti, Secchi & Fantuzzi 2013, "A tank-based
approach to impedance control with variable stiffness", ICRA; Shahriari et al. 2017): when
``P > 0`` and ``P dt`` exceeds the stored energy, ``r`` is scaled down so that it draws exactly
what is left; the tank then loses ``P dt``, or gains ``|P| dt`` (up to ``E_max``) when the
residual dissipates. So over any interval the residual injects at most ``E_max`` plus what it
dissipated before: a policy cannot pump a contact oscillation for long, while a static
correction (``v ≈ 0``) costs nothing. The tank level ``E / E_max`` is observed.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def tank_step(capacity_j, dt, level, r, v, n):
    """Scale the residual ``r[:n]`` (in place) to what the tank can pay for one tick of velocity
    ``v[:n]``; return the tank's new level ``E / E_max`` from its current ``level``."""
    energy = level * capacity_j
    power = 0.0
    for i in range(n):
        power += r[i] * v[i]
    if power > 0.0 and power * dt > energy:
        scale = energy / (power * dt)
        for i in range(n):
            r[i] *= scale
        power *= scale
    energy = min(capacity_j, energy - power * dt)
    return max(0.0, energy) / capacity_j
