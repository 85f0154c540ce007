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


@njit(cache=True, inline="always")
def add_angle_hessian(out, offset, weight, xs, ys):
    """Add ``weight`` d^2 psi / d(X', Y')^2 to the 2 x 2 block of ``out`` at (offset, offset)."""
    r4 = (xs * xs + ys * ys) ** 2
    diagonal = 2.0 * xs * ys / r4
    off_diagonal = (ys * ys - xs * xs) / r4
    out[offset, offset] += weight * diagonal
    out[offset, offset + 1] += weight * off_diagonal
    out[offset + 1, offset] += weight * off_diagonal
    out[offset + 1, offset + 1] -= weight * diagonal


@njit(cache=True)
def torsion_spring(xa, ya, xb, yb, stiffness, rest_lag, force, dforce_dq, with_jacobian):
    """One spring between legs a and b (a = i, b = i + 1).

    ``xa, ya`` and ``xb, yb``: the base slopes (X'(0), Y'(0)) of each leg. Adds the
    generalised forces to ``force`` (4,) = (a's X', a's Y', b's X', b's Y') and, with the
    Jacobian, dF/dq to ``dforce_dq`` (4, 4) in the same order. Returns the energy E_i.
    """
    deflection = np.arctan2(ya, xa) - np.arctan2(yb, xb) - rest_lag
    d_energy = stiffness * np.sin(deflection)  # dE / d(psi_a - psi_b)
    gax, gay = angle_gradient(xa, ya)
    gbx, gby = angle_gradient(xb, yb)
    gradient = (gax, gay, -gbx, -gby)  # d(psi_a - psi_b)/dq
    for i in range(4):
        force[i] -= d_energy * gradient[i]
    if with_jacobian:
        dd_energy = stiffness * np.cos(deflection)
        for i in range(4):
            for j in range(4):
                dforce_dq[i, j] -= dd_energy * gradient[i] * gradient[j]
        add_angle_hessian(dforce_dq, 0, -d_energy, xa, ya)
        add_angle_hessian(dforce_dq, 2, d_energy, xb, yb)
    return stiffness * (1.0 - np.cos(deflection))
