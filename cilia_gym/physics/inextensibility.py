"""Inextensibility by the Bayo penalty (thesis Eqs. 3.40-3.42).

For each constraint c (one per leg in the thesis' *global* mode, one per element in the
*local* mode) V_c = int_c (X'^2 + Y'^2 - 1) ds. The penalty adds, exactly as the thesis
code applies Eq. 3.42,

    L_c = lambda (Vdd_c + 2 eta mu Vd_c + eta^2 V_c) dV_c/dq.

(The 2 eta mu term is a dissipator; derived literally from the Lagrangian 3.41 it would
cancel, so we implement Eq. 3.42 as written.) The thesis code writes ``- LL`` in the
equations of motion; Eq. 3.43 writes ``+ L``. We use ``+ L``, the sign for which the
penalty is a stabilising fictitious mass-spring-damper. Since Vdd = g.qdd + v.H.v with
g = dV/dq and H = d2V/dq2 (constant), the term contributes lambda g g^T to the mass matrix
(a rank-1 update per constraint, handled exactly) and the force
-lambda (v.H.v + 2 eta mu g.v + eta^2 V) g.
"""

import numpy as np
from numba import njit


@njit(cache=True)
def constraint_gradient(q, v, x_dofs, y_dofs, qp_weight, dphi, first_element, last_element, gradient):
    """Fill ``gradient`` with g = dV/dq of one constraint over elements
    [first_element, last_element); return (V, v.H.v). (Vd = g.v is the caller's sum over
    the constraint's support.)"""
    gradient[:] = 0.0
    measure = 0.0
    quadratic_rate = 0.0
    for e in range(first_element, last_element):
        for p in range(qp_weight.shape[0]):
            w = qp_weight[p]
            xs = 0.0
            ys = 0.0
            xs_dot = 0.0
            ys_dot = 0.0
            for k in range(4):
                xs += dphi[p, k] * q[x_dofs[e, k]]
                ys += dphi[p, k] * q[y_dofs[e, k]]
                xs_dot += dphi[p, k] * v[x_dofs[e, k]]
                ys_dot += dphi[p, k] * v[y_dofs[e, k]]
            measure += w * (xs * xs + ys * ys - 1.0)
            quadratic_rate += 2.0 * w * (xs_dot * xs_dot + ys_dot * ys_dot)
            for k in range(4):
                gradient[x_dofs[e, k]] += 2.0 * w * xs * dphi[p, k]
                gradient[y_dofs[e, k]] += 2.0 * w * ys * dphi[p, k]
    return measure, quadratic_rate


def constraint_supports(x_dofs, y_dofs, constraint_elements):
    """(C, 2): for each constraint the range [first, end) of leg unknowns that holds every
    nonzero of its gradient g and of H u (the unknowns of its elements). In the local mode
    it is one element's 8 of the leg's 4n: the kernels' loops over it skip only exact
    zeros, so their sums are the same to the bit as over all unknowns. Built once per scene
    (scene.build_scene)."""
    supports = np.empty((len(constraint_elements) - 1, 2), dtype=np.int64)
    for c in range(len(supports)):
        e0, e1 = constraint_elements[c], constraint_elements[c + 1]
        dofs = np.concatenate([x_dofs[e0:e1].ravel(), y_dofs[e0:e1].ravel()])
        supports[c] = dofs.min(), dofs.max() + 1
    return supports


@njit(cache=True)
def hessian_times(u, x_dofs, y_dofs, qp_weight, dphi, first_element, last_element, out):
    """out = H u with H = d2V/dq2 = 2 int phi'^T phi' over the constraint's elements."""
    out[:] = 0.0
    for e in range(first_element, last_element):
        for p in range(qp_weight.shape[0]):
            w = qp_weight[p]
            xs = 0.0
            ys = 0.0
            for k in range(4):
                xs += dphi[p, k] * u[x_dofs[e, k]]
                ys += dphi[p, k] * u[y_dofs[e, k]]
            for k in range(4):
                out[x_dofs[e, k]] += 2.0 * w * xs * dphi[p, k]
                out[y_dofs[e, k]] += 2.0 * w * ys * dphi[p, k]


@njit(cache=True)
def add_hessian(scale, x_dofs, y_dofs, slope_element, first_element, last_element, matrix):
    """matrix += scale * H, assembled from the element slope matrix int phi'^T phi'."""
    for e in range(first_element, last_element):
        for k in range(4):
            for j in range(4):
                h = 2.0 * scale * slope_element[k, j]
                matrix[x_dofs[e, k], x_dofs[e, j]] += h
                matrix[y_dofs[e, k], y_dofs[e, j]] += h


@njit(cache=True)
def add_inextensibility_penalty(
    q,
    v,
    x_dofs,
    y_dofs,
    qp_weight,
    dphi,
    slope_element,
    constraint_elements,
    constraint_support,
    penalty_lambda,
    eta,
    mu,
    force,
    gradients,
    mass,
    dforce_dq,
    dforce_dv,
    with_jacobian,
    rank_one_apart,
    gradient_rate,
):
    """Eq. 3.42 for every constraint; ``constraint_elements`` holds the element bounds
    (c + 1 entries for c constraints) and ``constraint_support`` their unknowns
    (:func:`constraint_supports`). The gradients g_c go to ``gradients`` (C, m): the
    mass matrix is rho M + lambda sum_c g_c g_c^T, which the caller inverts by Woodbury;
    with the Jacobian the rank-C term is also added to ``mass``.

    With ``rank_one_apart`` (one constraint over a banded leg: the global penalty,
    scene.leg_band) the Jacobian's terms of the form lambda g (.)^T are left out of
    ``mass``, ``dforce_dq`` and ``dforce_dv``, and ``gradient_rate`` (m,) receives H v, from
    which system.penalty_rank_one forms them as one rank-one term; the rest is banded."""
    m = q.shape[0]
    hv = gradient_rate if rank_one_apart else np.empty(m)
    for c in range(constraint_elements.shape[0] - 1):
        e0 = constraint_elements[c]
        e1 = constraint_elements[c + 1]
        g = gradients[c]
        first, end = constraint_support[c, 0], constraint_support[c, 1]
        measure, quadratic_rate = constraint_gradient(q, v, x_dofs, y_dofs, qp_weight, dphi, e0, e1, g)
        rate = 0.0
        for i in range(first, end):
            rate += g[i] * v[i]
        strength = quadratic_rate + 2.0 * eta * mu * rate + eta * eta * measure
        for i in range(first, end):
            force[i] -= penalty_lambda * strength * g[i]
        if with_jacobian:
            hessian_times(v, x_dofs, y_dofs, qp_weight, dphi, e0, e1, hv)
            # d/dq: -lambda [g (2 eta mu H v + eta^2 g)^T + strength H]
            # d/dv: -lambda g (2 H v + 2 eta mu g)^T
            # inner loops on views from 0: an index numba knows to be >= 0 needs no
            # wraparound check, so the loop vectorises
            g_support = g[first:end]
            hv_support = hv[first:end]
            if not rank_one_apart:
                for i in range(first, end):
                    scaled = penalty_lambda * g[i]
                    mass_row = mass[i, first:end]
                    dq_row = dforce_dq[i, first:end]
                    dv_row = dforce_dv[i, first:end]
                    for j in range(end - first):
                        mass_row[j] += scaled * g_support[j]
                        dq_row[j] -= scaled * (2.0 * eta * mu * hv_support[j] + eta * eta * g_support[j])
                        dv_row[j] -= scaled * (2.0 * hv_support[j] + 2.0 * eta * mu * g_support[j])
            add_hessian(-penalty_lambda * strength, x_dofs, y_dofs, slope_element, e0, e1, dforce_dq)


@njit(cache=True)
def subtract_mass_derivative(
    acceleration, gradients, x_dofs, y_dofs, qp_weight, dphi, slope_element, constraint_elements, constraint_support,
    penalty_lambda, dforce_dq, rank_one_apart, hessian_acceleration,
):
    """The mass matrix depends on q through lambda g g^T, so the Jacobian of the explicit
    form a = M(q)^-1 F needs dF/dq - d(M a)/dq, with
    d(lambda g (g.a))/dq = lambda [(g.a) H + g (H a)^T]. ``gradients`` (C, m) are the g_c
    at q that :func:`add_inextensibility_penalty` filled. With ``rank_one_apart`` (see
    there) the term lambda g (H a)^T is left out and ``hessian_acceleration`` (m,) receives H a."""
    m = acceleration.shape[0]
    ha = hessian_acceleration if rank_one_apart else np.empty(m)
    for c in range(constraint_elements.shape[0] - 1):
        e0 = constraint_elements[c]
        e1 = constraint_elements[c + 1]
        g = gradients[c]
        first, end = constraint_support[c, 0], constraint_support[c, 1]
        ga = 0.0
        for i in range(first, end):
            ga += g[i] * acceleration[i]
        hessian_times(acceleration, x_dofs, y_dofs, qp_weight, dphi, e0, e1, ha)
        ha_support = ha[first:end]  # views from 0: see add_inextensibility_penalty
        if not rank_one_apart:
            for i in range(first, end):
                scaled = penalty_lambda * g[i]
                dq_row = dforce_dq[i, first:end]
                for j in range(end - first):
                    dq_row[j] -= scaled * ha_support[j]
        add_hessian(-penalty_lambda * ga, x_dofs, y_dofs, slope_element, e0, e1, dforce_dq)


@njit(cache=True)
def inextensibility_measure(q, x_dofs, y_dofs, qp_weight, dphi):
    """The thesis measure V = int (X'^2 + Y'^2 - 1) ds of one leg (Eq. 3.40)."""
    measure = 0.0
    for e in range(x_dofs.shape[0]):
        for p in range(qp_weight.shape[0]):
            xs = 0.0
            ys = 0.0
            for k in range(4):
                xs += dphi[p, k] * q[x_dofs[e, k]]
                ys += dphi[p, k] * q[y_dofs[e, k]]
            measure += (xs * xs + ys * ys - 1.0) * qp_weight[p]
    return measure


@njit(cache=True)
def local_stretch(q, x_dofs, y_dofs, dphi_samples):
    """max over sample points of | |r'| - 1 | for one leg (dphi_samples: (S, 4))."""
    worst = 0.0
    for e in range(x_dofs.shape[0]):
        for p in range(dphi_samples.shape[0]):
            xs = 0.0
            ys = 0.0
            for k in range(4):
                xs += dphi_samples[p, k] * q[x_dofs[e, k]]
                ys += dphi_samples[p, k] * q[y_dofs[e, k]]
            stretch = abs(np.sqrt(xs * xs + ys * ys) - 1.0)
            if stretch > worst:
                worst = stretch
    return worst
