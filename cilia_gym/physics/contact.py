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
def tip_contact_force(x, y, vx, vy, terrain, epsilon, nu, mode, dforce_dpos, dforce_dvel):
    """Penalty contact at a leg tip (Eq. 3.22): normal eps*depth along the outward normal
    and viscous friction -nu*(tangential velocity) while the tip is in the terrain.

    On the thesis' flat terrain this is exactly F = (eps (X_terr - X), -nu Ydot). ``mode``
    -1 decides contact from the depth (X_tip >= X_terr, Eq. 3.22); 0/1 force it off/on,
    which the integrator uses to keep the right-hand side smooth within a step.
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
    fx = epsilon * depth * nx - nu * vt * tx
    fy = epsilon * depth * ny - nu * vt * ty
    # d depth / d(x, y) = -n (depth grows against the outward normal)
    dforce_dpos[0, 0] = -epsilon * nx * nx
    dforce_dpos[0, 1] = -epsilon * nx * ny
    dforce_dpos[1, 0] = -epsilon * ny * nx
    dforce_dpos[1, 1] = -epsilon * ny * ny
    dforce_dvel[0, 0] = -nu * tx * tx
    dforce_dvel[0, 1] = -nu * tx * ty
    dforce_dvel[1, 0] = -nu * ty * tx
    dforce_dvel[1, 1] = -nu * ty * ty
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
