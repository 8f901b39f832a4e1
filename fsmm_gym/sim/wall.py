"""The wall law, written once: what the tip meets, as compiled functions of a slot's wall and
state rows (``fsmm_gym.sim.physics`` applies it at every physics step).

The wall is a unilateral spring-damper in SI units, applied each physics step from
the current state (MuJoCo's soft contacts do not give a wall of ``k`` N/m, see
NOTES.md). With penetration ``d = x_tip - x_wall`` (the wall's surface normal is -X)
the normal force is ``F = max(0, k_w d + b_w (d' ))`` for ``d > 0`` and zero otherwise
(``d' = v_tip - v_wall``: a wall may move), and it acts on the tip along -X.

A wall may be layered (``normal_force``): below a depth ``h`` its layer of stiffness ``k_l`` takes
over, either behind a surface that stays (``k h + k_l (d - h)``: a soft layer on a stiff backing,
or a stiff skin on a soft core) or behind one that breaks there (a punctured skin: from then on
only ``k_l (d - h)``). On the rig the surface may be tilted about the vertical and wavy along Y,
``x_s(y) = x_w + tan(θ) (y - y0) + A sin(2π (y - y0) / λ)`` with ``y0`` the contact point at reset;
``d = x_tip - x_s(y_tip)`` and ``d'`` includes the slope times the sliding speed. The force still
acts along -X (tilts of a few degrees: the normal's Y part, ``sin θ`` of the force, 3.5% at 2°, is
neglected, as the wave's slope ``2π A / λ``).

On the rig the wall also has Coulomb friction along its surface (Y): ``F_t = -μ F sgn(v_t)``,
regularised as a viscous law below the breakaway speed: ``F_t = -clip(c v_t, -μ F, μ F)`` with
``c = min(μ F / v_ε, m_t / h)`` (``v_ε`` = ``friction_breakaway_speed_m_s``, 1 mm/s by default; the
cap ``m_t / h``, with ``m_t`` the tip's tangential effective mass at reset and ``h`` the timestep,
keeps the explicit step stable: it is reached only below ``v_ε`` for the wall's hardest presses).
Steady sliding faster than ``v_ε`` gives ``|F_t| = μ F`` exactly. The surface is cut into
``N_PATCHES`` patches along Y (``patch_width_m`` wide from the contact point at reset; the last
one extends to infinity, as the first to -infinity); each has its own friction coefficient and
stiffness scale.

``schedule_wall`` moves the wall (stiffness, damping, position) between control ticks and
re-evaluates the explicit-step integrability check when the stiffness or damping changes.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# The wall spring-damper is integrated explicitly (semi-implicit Euler): a mass m on it is
# stable only while (w h)^2 + 2 (b/m) h < 4, w^2 = k/m, h the physics timestep.
EXPLICIT_STABILITY_LIMIT = 4.0

N_PATCHES = 8  # patches of the wall surface along Y, each with its friction coefficient and stiffness scale
FRICTION_BREAKAWAY_SPEED_M_S = 1e-3  # v_eps of the regularised Coulomb friction
# columns of a slot's wall row (what the tip meets: the wall and the external forces): the surface
# X now and at the nominal place, its X velocity, stiffness, damping, whether the explicit step can
# hold it and the base, the mass the wall sees at reset, the timestep, the friction's breakaway
# speed and slope cap, the patches' origin and width, whether there is friction or an external
# force, the external forces (base X, Y; tip X, Y; N), then the patches' friction coefficients and
# stiffness scales
(W_X, W_STIFFNESS, W_DAMPING, W_INTEGRABLE, W_BASE_INTEGRABLE, W_X_NOMINAL, W_VX, W_MASS, W_TIMESTEP,
 W_FRICTION_VEPS, W_FRICTION_SLOPE_CAP, W_PATCH_Y0, W_PATCH_WIDTH, W_HAS_FRICTION, W_HAS_EXTERNAL,
 W_BASE_FX, W_BASE_FY, W_TIP_FX, W_TIP_FY) = range(19)
W_PATCH_MU = 19
W_PATCH_K = W_PATCH_MU + N_PATCHES
# then the layer under the surface (its depth, m, inf: none; its stiffness, N/m; whether the surface
# breaks there) and the surface's shape along Y (slope dx/dy, waviness amplitude m and wavenumber rad/m)
(W_LAYER_DEPTH, W_LAYER_STIFFNESS, W_LAYER_BREAKS, W_TILT_SLOPE, W_WAVE_AMPLITUDE,
 W_WAVE_NUMBER) = range(W_PATCH_K + N_PATCHES, W_PATCH_K + N_PATCHES + 6)
N_WALL = W_WAVE_NUMBER + 1
# columns of a slot's state row: normal force (N, >= 0), penetration (m), diverged, tangential
# force of the wall on the tip (N, along +Y), the tip position in world X, Y (m), whether the
# surface broke through to its layer this episode
S_FORCE, S_PENETRATION, S_DIVERGED, S_TANGENTIAL, S_TIP_X, S_TIP_Y, S_BROKEN = range(7)
N_STATE = 7


@njit(cache=True)
def wall_stability_index(wall):
    """``(w h)^2 + 2 (b/m) h`` of the wall's stiffest patch (or its layer) now, with the mass it saw at reset."""
    k = wall[W_STIFFNESS]
    if wall[W_LAYER_DEPTH] < np.inf:
        k = max(k, wall[W_LAYER_STIFFNESS])
    scale = 0.0
    for i in range(N_PATCHES):
        scale = max(scale, wall[W_PATCH_K + i])
    m, h = wall[W_MASS], wall[W_TIMESTEP]
    return (k * scale / m) * h * h + 2.0 * (wall[W_DAMPING] / m) * h


@njit(cache=True)
def schedule_wall(wall, stiffness, damping, position_offset, dt):
    """Set the wall's stiffness (N/m), damping (N·s/m) and surface X (``position_offset`` m from its
    nominal place) for the next control tick of ``dt`` s; its velocity is the move over ``dt``.
    The integrability check is re-evaluated when the stiffness or damping changed."""
    x = wall[W_X_NOMINAL] + position_offset
    wall[W_VX] = (x - wall[W_X]) / dt
    wall[W_X] = x
    if stiffness != wall[W_STIFFNESS] or damping != wall[W_DAMPING]:
        wall[W_STIFFNESS], wall[W_DAMPING] = stiffness, damping
        wall[W_INTEGRABLE] = 1.0 if wall_stability_index(wall) < EXPLICIT_STABILITY_LIMIT else 0.0


@njit(cache=True, inline="always")
def normal_force(wall, state, d, rate, stiffness):
    """The wall's normal force (N, >= 0) at penetration ``d`` (m, from the outer surface) and its
    rate ``rate`` (m/s), the surface's stiffness ``stiffness`` (N/m): ``k d + b d'`` down to the layer
    depth ``h``; beyond it the layer adds ``k_l (d - h)`` to the surface's ``k h`` (a soft layer on a
    stiff backing, or the reverse), or, where the surface breaks (``W_LAYER_BREAKS``), the surface
    gives way for the rest of the episode (``S_BROKEN``) and only ``k_l (d - h)`` remains: a
    punctured skin. Zero out of contact and never pulling."""
    h = wall[W_LAYER_DEPTH]
    broken = state[S_BROKEN] != 0.0
    if d > h and not broken and wall[W_LAYER_BREAKS] != 0.0:
        state[S_BROKEN] = 1.0
        broken = True
    if broken:
        if d <= h:
            return 0.0
        elastic = wall[W_LAYER_STIFFNESS] * (d - h)
    elif d <= 0.0:
        return 0.0
    elif d <= h:
        elastic = stiffness * d
    else:
        elastic = stiffness * h + wall[W_LAYER_STIFFNESS] * (d - h)
    return max(0.0, elastic + wall[W_DAMPING] * rate)


@njit(cache=True, inline="always")
def surface_x(wall, y):
    """X of the wall surface at world Y (m): tilted by ``W_TILT_SLOPE`` and waved by
    ``W_WAVE_AMPLITUDE`` sin(``W_WAVE_NUMBER`` (y - y0)) about the contact point at reset, and its slope dx/dy."""
    u = y - wall[W_PATCH_Y0]
    a, kw = wall[W_WAVE_AMPLITUDE], wall[W_WAVE_NUMBER]
    if a == 0.0:
        return wall[W_X] + wall[W_TILT_SLOPE] * u, wall[W_TILT_SLOPE]
    return wall[W_X] + wall[W_TILT_SLOPE] * u + a * np.sin(kw * u), wall[W_TILT_SLOPE] + a * kw * np.cos(kw * u)


@njit(cache=True, inline="always")
def surface_patch(wall, y):
    """The surface patch under tip Y (m)."""
    width = wall[W_PATCH_WIDTH]
    if not width < np.inf:
        return 0
    i = np.floor((y - wall[W_PATCH_Y0]) / width)
    return int(max(0.0, min(N_PATCHES - 1.0, i)))
