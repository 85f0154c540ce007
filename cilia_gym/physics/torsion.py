"""Basal torsion springs between neighbouring legs (not in the thesis; off by default).

The thesis couples the legs by linear springs at their base points (Eqs. 3.17-3.20), which
exert no moment about a leg's pivot: a leg without a base moment is not turned by its
neighbours (tests/physics/test_springs.py). Its closing chapter asks for coupling elements
that "transfer forces among legs to induce metachronal coordination". A torsion spring
between the basal angles of legs i and i + 1 is the simplest such element:

    E_i = k (1 - cos(psi_i(0) - psi_{i+1}(0) - phi)),   psi(0) = atan2(Y'(0), X'(0)),

with stiffness k [N m/rad at small deflections] and rest lag phi. The energy is periodic, so
legs that keep turning in step do not wind the spring up (like an elastic belt between two
pulleys that may slip by whole turns). It depends only on the difference of two absolute
angles, so a rigid rotation of the robot leaves it unchanged: the pair's moments are equal
and opposite and the body takes none (angular momentum is kept).

The generalised forces are exact: -dE/dq on the base slopes X'(0), Y'(0) of both legs,
through dpsi/d(X', Y') = (-Y', X') / r^2, r^2 = X'^2 + Y'^2 (unlike the base moment's
M0 (-Y', X') of Eq. 3.25, which is dpsi times r^2 so that the P-law acts as in the thesis).
"""

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
def angle_gradient(xs, ys):
    """d psi / d(X', Y') of psi = atan2(Y', X')."""
    r2 = xs * xs + ys * ys
    return -ys / r2, xs / r2


@njit(cache=True)
def angle_hessian(xs, ys, out):
    """d^2 psi / d(X', Y')^2 into the 2 x 2 ``out``."""
    r4 = (xs * xs + ys * ys) ** 2
    out[0, 0] = 2.0 * xs * ys / r4
    out[0, 1] = (ys * ys - xs * xs) / r4
    out[1, 0] = out[0, 1]
    out[1, 1] = -2.0 * xs * ys / r4


@njit(cache=True)
def torsion_spring(slope_a, slope_b, stiffness, rest_lag, force, dforce_dq, with_jacobian):
    """One spring between legs a and b (a = i, b = i + 1).

    ``slope_a``, ``slope_b``: (X'(0), Y'(0)) of each leg. Adds the generalised forces to
    ``force`` (4,) = (a's X', a's Y', b's X', b's Y') and, with the Jacobian, dF/dq to
    ``dforce_dq`` (4, 4) in the same order. Returns the energy E_i.
    """
    psi_a = np.arctan2(slope_a[1], slope_a[0])
    psi_b = np.arctan2(slope_b[1], slope_b[0])
    deflection = psi_a - psi_b - rest_lag
    d_energy = stiffness * np.sin(deflection)  # dE / d(psi_a - psi_b)
    gradient = np.empty(4)
    gradient[0], gradient[1] = angle_gradient(slope_a[0], slope_a[1])
    gx, gy = angle_gradient(slope_b[0], slope_b[1])
    gradient[2], gradient[3] = -gx, -gy  # d(psi_a - psi_b)/dq
    for i in range(4):
        force[i] -= d_energy * gradient[i]
    if with_jacobian:
        dd_energy = stiffness * np.cos(deflection)
        for i in range(4):
            for j in range(4):
                dforce_dq[i, j] -= dd_energy * gradient[i] * gradient[j]
        hessian = np.empty((2, 2))
        angle_hessian(slope_a[0], slope_a[1], hessian)
        for i in range(2):
            for j in range(2):
                dforce_dq[i, j] -= d_energy * hessian[i, j]
        angle_hessian(slope_b[0], slope_b[1], hessian)
        for i in range(2):
            for j in range(2):
                dforce_dq[2 + i, 2 + j] += d_energy * hessian[i, j]
    return stiffness * (1.0 - np.cos(deflection))
