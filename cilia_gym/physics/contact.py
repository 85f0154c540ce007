"""Terrain and penalty contact (thesis Eqs. 3.22 and 3.52).

The terrain is described by its height X = h(Y) (X points into the ground) and the
outward normal at a point; the thesis terrain is the flat line X = X_terr. Contact kernels
only see ``terrain_surface``, so an uneven terrain changes that one function.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def terrain_surface(y, terrain):
    """Height h(Y) and slope dh/dY of the terrain. ``terrain[0]`` = X_terr (flat)."""
    return terrain[0], 0.0


@njit(cache=True)
def penetration(x, y, terrain):
    """Depth of a point below the surface (> 0 inside the terrain) and the outward unit
    normal (nx, ny), pointing from the terrain towards the robot."""
    height, slope = terrain_surface(y, terrain)
    norm = np.sqrt(1.0 + slope * slope)
    return (x - height) / norm, -1.0 / norm, slope / norm


@njit(cache=True)
def tip_contact_force(x, y, vx, vy, terrain, epsilon, nu, friction_depth, mode, dforce_dpos, dforce_dvel):
    """Penalty contact at a leg tip (Eq. 3.22): normal eps*depth along the outward normal
    and viscous friction -nu*(tangential velocity) while the tip is in the terrain.

    On the thesis' flat terrain this is exactly F = (eps (X_terr - X), -nu Ydot). ``mode``
    -1 decides contact from the depth (X_tip >= X_terr, Eq. 3.22); 0/1 force it off/on,
    which the integrator uses to keep the right-hand side smooth within a step.

    ``friction_depth`` d_f > 0 (a deviation from Eq. 3.22, ``contact.friction_depth``)
    ramps the friction in over the first d_f of depth, nu w(depth / d_f) with the C1
    smoothstep w(s) = s^2 (3 - 2 s) on [0, 1], instead of switching it on at depth 0. With
    the step, a tip dragged across the terrain can have a sliding mode on the surface
    (friction on lifts it out, friction off lets it fall back), which an event-driven
    integrator resolves as a chatter whose amplitude is the switching hysteresis; the ramp
    is the standard regularisation of that discontinuity (docs/model.md, item 11). 0 = the
    thesis' step.
    Returns (fx, fy, in_contact); the 2x2 derivatives treat the surface as locally flat.
    """
    depth, nx, ny = penetration(x, y, terrain)
    dforce_dpos[:, :] = 0.0
    dforce_dvel[:, :] = 0.0
    if (mode < 0 and depth < 0.0) or mode == 0:
        return 0.0, 0.0, False
    tx = -ny
    ty = nx  # unit tangent; friction uses it twice, so its orientation does not matter
    vt = vx * tx + vy * ty
    friction = nu
    dfriction_ddepth = 0.0
    if friction_depth > 0.0:
        if depth <= 0.0:
            friction = 0.0  # a contact held on above the surface (see mode)
        elif depth < friction_depth:
            ramp = depth / friction_depth
            friction = nu * ramp * ramp * (3.0 - 2.0 * ramp)
            dfriction_ddepth = nu * 6.0 * ramp * (1.0 - ramp) / friction_depth
    fx = epsilon * depth * nx - friction * vt * tx
    fy = epsilon * depth * ny - friction * vt * ty
    # d depth / d(x, y) = -n (depth grows against the outward normal)
    dforce_dpos[0, 0] = -epsilon * nx * nx + dfriction_ddepth * vt * tx * nx
    dforce_dpos[0, 1] = -epsilon * nx * ny + dfriction_ddepth * vt * tx * ny
    dforce_dpos[1, 0] = -epsilon * ny * nx + dfriction_ddepth * vt * ty * nx
    dforce_dpos[1, 1] = -epsilon * ny * ny + dfriction_ddepth * vt * ty * ny
    dforce_dvel[0, 0] = -friction * tx * tx
    dforce_dvel[0, 1] = -friction * tx * ty
    dforce_dvel[1, 0] = -friction * ty * tx
    dforce_dvel[1, 1] = -friction * ty * ty
    return fx, fy, True


@njit(cache=True)
def body_contact_force(x, y, terrain, epsilon, mode, dforce_dpos):
    """Normal-only penalty at a body corner P1/P2 (Eq. 3.52; friction neglected as in the
    thesis), decided by the corner's own depth (the theta-sign conditions of Eq. 3.52 are
    dropped, see ``system.contact_gaps``); ``mode`` as in :func:`tip_contact_force`."""
    depth, nx, ny = penetration(x, y, terrain)
    dforce_dpos[:, :] = 0.0
    if (mode < 0 and depth < 0.0) or mode == 0:
        return 0.0, 0.0, False
    dforce_dpos[0, 0] = -epsilon * nx * nx
    dforce_dpos[0, 1] = -epsilon * nx * ny
    dforce_dpos[1, 0] = -epsilon * ny * nx
    dforce_dpos[1, 1] = -epsilon * ny * ny
    return epsilon * depth * nx, epsilon * depth * ny, True
