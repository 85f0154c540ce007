"""Leg (filament) terms of the weak form, Eq. 3.35 / A.8-A.11 of the thesis.

Unknowns of one leg follow :mod:`cilia_gym.fem` (node by node: X, X', Y, Y').
"""

import numpy as np
from numba import njit

from ..fem import ELEMENT_BAND


@njit(cache=True)
def subtract_linear_term(matrix, coefficient, x, force, dforce_dx, with_jacobian):
    """force -= coefficient matrix x, and dforce_dx -= coefficient matrix: a term linear in
    the positions or the velocities with a constant FE matrix. The FE matrices are zero
    outside ELEMENT_BAND diagonals; the loops skip those exact zeros (O(n), same bits)."""
    m = x.shape[0]
    for i in range(m):
        # views from the band's first column: loops over indices >= 0 vectorise
        lo, hi = max(0, i - ELEMENT_BAND), min(m, i + ELEMENT_BAND + 1)
        row, x_part = matrix[i, lo:hi], x[lo:hi]
        acc = 0.0
        for j in range(hi - lo):
            acc += row[j] * x_part[j]
        force[i] -= coefficient * acc
        if with_jacobian:
            jacobian_row = dforce_dx[i, lo:hi]
            for j in range(hi - lo):
                jacobian_row[j] -= coefficient * row[j]


@njit(cache=True)
def add_bending(q, bending, bending_rigidity, force, dforce_dq, with_jacobian):
    """Elastic bending K_M int r''.dr'' ds (Eq. 3.35 / A.9 with Q_i = K_M).

    Linear in q: the thesis energy K_M/2 |r''|^2 equals K_M/2 kappa^2 on an inextensible leg.
    """
    subtract_linear_term(bending, bending_rigidity, q, force, dforce_dq, with_jacobian)


@njit(cache=True, inline="always")
def slopes_and_curvatures(q, v, x_dofs, y_dofs, dphi, ddphi, e, p):
    """(X', Y', X'', Y'') and their rates at quadrature point p of element e."""
    xs = ys = xc = yc = xsd = ysd = xcd = ycd = 0.0
    for k in range(4):
        xs += dphi[p, k] * q[x_dofs[e, k]]
        ys += dphi[p, k] * q[y_dofs[e, k]]
        xc += ddphi[p, k] * q[x_dofs[e, k]]
        yc += ddphi[p, k] * q[y_dofs[e, k]]
        xsd += dphi[p, k] * v[x_dofs[e, k]]
        ysd += dphi[p, k] * v[y_dofs[e, k]]
        xcd += ddphi[p, k] * v[x_dofs[e, k]]
        ycd += ddphi[p, k] * v[y_dofs[e, k]]
    return xs, ys, xc, yc, xsd, ysd, xcd, ycd


@njit(cache=True)
def add_internal_damping(
    q, v, x_dofs, y_dofs, qp_weight, dphi, ddphi, bending_rigidity, internal_damping,
    force, dforce_dq, dforce_dv, with_jacobian,
):
    """Kelvin-Voigt internal damping of the bending (not in the thesis; c = 0 reproduces it).

    The material's own dissipation, stiffness-proportional to the bending energy: with
    |r''|^2 = kappa^2 + sigma^2 / |r'|^2 (kappa = X'Y'' - Y'X'' the signed curvature as in
    :func:`add_internal_shear`, sigma = r'.r'' = (|r'|^2)'/2 the stretch gradient), the
    Rayleigh function is R = K_M c / 2 int (kappadot^2 + sigmadot^2) ds and the force
    -K_M c int (kappadot dkappa/dq + sigmadot dsigma/dq) ds. Linearised about any straight
    leg this is K_M c B qdot, so a bending mode of frequency omega gets the damping ratio
    c omega / 2: the FE mesh's highest modes, which no output needs, are damped strongly and
    the low modes hardly (docs/numerics.md). Both strains are invariant under rotation, so
    a rigid rotation of a bent leg dissipates nothing and angular momentum is conserved
    (a damping of rdot'', K_M c B qdot itself, would brake rigid rotations).
    """
    elements = x_dofs.shape[0]
    points = qp_weight.shape[0]
    coefficient = bending_rigidity * internal_damping
    d_kappa = np.empty(8)  # dkappa/d(X_k, Y_k) over the element's unknowns
    d_sigma = np.empty(8)
    d_kappa_rate = np.empty(8)  # dkappadot/d(X_k, Y_k)
    d_sigma_rate = np.empty(8)
    dofs = np.empty(8, dtype=np.int64)
    for e in range(elements):
        for k in range(4):
            dofs[k] = x_dofs[e, k]
            dofs[4 + k] = y_dofs[e, k]
        for p in range(points):
            xs, ys, xc, yc, xsd, ysd, xcd, ycd = slopes_and_curvatures(q, v, x_dofs, y_dofs, dphi, ddphi, e, p)
            kappa_rate = xsd * yc + xs * ycd - ysd * xc - ys * xcd
            sigma_rate = xsd * xc + xs * xcd + ysd * yc + ys * ycd
            for k in range(4):
                d_kappa[k] = dphi[p, k] * yc - ddphi[p, k] * ys
                d_kappa[4 + k] = ddphi[p, k] * xs - dphi[p, k] * xc
                d_sigma[k] = dphi[p, k] * xc + ddphi[p, k] * xs
                d_sigma[4 + k] = dphi[p, k] * yc + ddphi[p, k] * ys
            weight = coefficient * qp_weight[p]
            for a in range(8):
                force[dofs[a]] -= weight * (kappa_rate * d_kappa[a] + sigma_rate * d_sigma[a])
            if not with_jacobian:
                continue
            # both rates are bilinear in (q, v): their q-derivatives are those of the
            # strains with v in place of q
            for k in range(4):
                d_kappa_rate[k] = dphi[p, k] * ycd - ddphi[p, k] * ysd
                d_kappa_rate[4 + k] = ddphi[p, k] * xsd - dphi[p, k] * xcd
                d_sigma_rate[k] = dphi[p, k] * xcd + ddphi[p, k] * xsd
                d_sigma_rate[4 + k] = dphi[p, k] * ycd + ddphi[p, k] * ysd
            for a in range(8):
                for b in range(8):
                    dforce_dv[dofs[a], dofs[b]] -= weight * (d_kappa[a] * d_kappa[b] + d_sigma[a] * d_sigma[b])
                    dforce_dq[dofs[a], dofs[b]] -= weight * (d_kappa_rate[b] * d_kappa[a] + d_sigma_rate[b] * d_sigma[a])
            # second derivatives of the strains (constant):
            # d2kappa/dX_k dY_j = phi'_k phi''_j - phi''_k phi'_j,
            # d2sigma/dX_k dX_j = d2sigma/dY_k dY_j = phi'_k phi''_j + phi''_k phi'_j
            for k in range(4):
                for j in range(4):
                    mixed = weight * kappa_rate * (dphi[p, k] * ddphi[p, j] - ddphi[p, k] * dphi[p, j])
                    dforce_dq[dofs[k], dofs[4 + j]] -= mixed
                    dforce_dq[dofs[4 + j], dofs[k]] -= mixed
                    same = weight * sigma_rate * (dphi[p, k] * ddphi[p, j] + ddphi[p, k] * dphi[p, j])
                    dforce_dq[dofs[k], dofs[j]] -= same
                    dforce_dq[dofs[4 + k], dofs[4 + j]] -= same


@njit(cache=True)
def add_viscous_damping(v, mass, damping, force, dforce_dv, with_jacobian):
    """Viscous damping zeta int rdot.dr ds (Rayleigh function Eq. 3.14-3.16)."""
    subtract_linear_term(mass, damping, v, force, dforce_dv, with_jacobian)


@njit(cache=True)
def add_gravity(gravity_load, density, g, force):
    """Weight rho g int phi^T ds on the X-field: gravity points along +X, towards the
    terrain (Eq. 3.11, last term of Eq. A.11). Constant, so no Jacobian."""
    for i in range(force.shape[0]):
        force[i] += density * g * gravity_load[i]


@njit(cache=True)
def add_internal_shear(
    q, x_dofs, y_dofs, qp_weight, dphi, ddphi, shear_resultant, filament_spacing, force, dforce_dq, with_jacobian
):
    """Internal shear of the two-filament axoneme: energy -a int F kappa ds (Eq. 3.13).

    ``shear_resultant[e, p]`` is F(s) = -int_s^l f at quadrature point p of element e
    (Eq. 3.13). Deviation from the thesis: we use the signed planar curvature
    kappa = X'Y'' - Y'X'' = n.r'' with n = (-Y', X') instead of |r''| (Eq. A.10). Both agree
    where the thesis form is defined and the leg bends towards n; the signed form is smooth
    on a straight leg, where |r''| = 0 makes Eq. A.10 divide by zero.
    The generalised force is a int F dkappa/dq ds.
    """
    elements = x_dofs.shape[0]
    points = qp_weight.shape[0]
    for e in range(elements):
        for p in range(points):
            coeff = filament_spacing * shear_resultant[e, p] * qp_weight[p]
            if coeff == 0.0:
                continue
            xs = 0.0
            ys = 0.0
            xc = 0.0
            yc = 0.0
            for k in range(4):
                xs += dphi[p, k] * q[x_dofs[e, k]]
                ys += dphi[p, k] * q[y_dofs[e, k]]
                xc += ddphi[p, k] * q[x_dofs[e, k]]
                yc += ddphi[p, k] * q[y_dofs[e, k]]
            # kappa = xs*yc - ys*xc
            for k in range(4):
                force[x_dofs[e, k]] += coeff * (dphi[p, k] * yc - ddphi[p, k] * ys)
                force[y_dofs[e, k]] += coeff * (ddphi[p, k] * xs - dphi[p, k] * xc)
            if with_jacobian:
                # kappa is bilinear in (X, Y): d2kappa/dX_k dY_j = phi'_k phi''_j - phi''_k phi'_j
                for k in range(4):
                    for j in range(4):
                        mixed = coeff * (dphi[p, k] * ddphi[p, j] - ddphi[p, k] * dphi[p, j])
                        dforce_dq[x_dofs[e, k], y_dofs[e, j]] += mixed
                        dforce_dq[y_dofs[e, j], x_dofs[e, k]] += mixed


@njit(cache=True)
def internal_shear_power(q, v, x_dofs, y_dofs, qp_weight, dphi, ddphi, shear_resultant, filament_spacing):
    """Power a int F kappadot ds that the internal shear of :func:`add_internal_shear` puts
    into one leg (the rate of its work; Eq. 3.13)."""
    total = 0.0
    for e in range(x_dofs.shape[0]):
        for p in range(qp_weight.shape[0]):
            if shear_resultant[e, p] == 0.0:
                continue
            xs, ys, xc, yc, xsd, ysd, xcd, ycd = slopes_and_curvatures(q, v, x_dofs, y_dofs, dphi, ddphi, e, p)
            kappa_rate = xsd * yc + xs * ycd - ysd * xc - ys * xcd
            total += shear_resultant[e, p] * kappa_rate * qp_weight[p]
    return filament_spacing * total


@njit(cache=True)
def add_tip_load(tip_force_x, tip_force_y, tip_x_dof, force):
    """Dead (fixed-direction) force at the tip: F . dr(l), r(l) = (q[tip_x], q[tip_x + 2])."""
    force[tip_x_dof] += tip_force_x
    force[tip_x_dof + 2] += tip_force_y
