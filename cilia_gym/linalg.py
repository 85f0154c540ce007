"""Dense LU kernels and the structured (block-elimination) solver of the Newton systems.

Legs couple to each other and to the body only through their base positions, so the
Newton matrix of the whole robot is block diagonal (one dense block per leg) plus a small
dense *interface* block over the base positions (2 per leg) and the body (3). We
eliminate each leg's interior unknowns with its own LU and solve the Schur complement on
the interface: cost O(N (4n)^3) instead of O((4nN)^3) for a dense LU.
All kernels are generic in the dtype (real and complex Newton systems of Radau IIA).
"""

import numpy as np
from numba import njit


@njit(cache=True)
def lu_factor(a, pivots):
    """In-place LU with partial pivoting (a = P L U); returns False if singular."""
    n = a.shape[0]
    for k in range(n):
        p = k
        best = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > best:
                best = abs(a[i, k])
                p = i
        pivots[k] = p
        if best == 0.0:
            return False
        if p != k:
            for j in range(n):
                tmp = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = tmp
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            a[i, k] *= inv
            factor = a[i, k]
            if factor != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= factor * a[k, j]
    return True


@njit(cache=True)
def lu_solve(lu, pivots, b):
    """Solve in place for one right-hand side ``b`` with a factor from :func:`lu_factor`."""
    n = lu.shape[0]
    for k in range(n):
        p = pivots[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
    for i in range(n):
        acc = b[i]
        for j in range(i):
            acc -= lu[i, j] * b[j]
        b[i] = acc
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, n):
            acc -= lu[i, j] * b[j]
        b[i] = acc / lu[i, i]


@njit(cache=True)
def structured_factor(blocks, interface, interior, interface_matrix, interface_of_leg):
    """Factor A = blockdiag(blocks) + interface coupling by Schur complement.

    blocks: (N, m, m) leg blocks in leg-local unknowns (only the free ones, see
        ``interior`` and ``interface``), dtype real or complex.
    interior: (mi,) local indices eliminated inside each leg; interface: (p,) local indices
        shared with the interface system.
    interface_matrix: (nI, nI) coupling block over all interface unknowns (body included).
    interface_of_leg: (N, p) position of each leg's interface unknowns in the interface system.

    Returns (interior_lu, interior_pivots, coupling, schur_lu, schur_pivots, ok) where
    coupling[k] = A_ii^-1 A_ib of leg k.
    """
    legs = blocks.shape[0]
    mi = interior.shape[0]
    p = interface.shape[0]
    n_interface = interface_matrix.shape[0]
    interior_lu = np.empty((legs, mi, mi), dtype=blocks.dtype)
    interior_pivots = np.empty((legs, mi), dtype=np.int64)
    coupling = np.empty((legs, mi, p), dtype=blocks.dtype)
    schur = interface_matrix.copy()
    ok = True
    for k in range(legs):
        for i in range(mi):
            for j in range(mi):
                interior_lu[k, i, j] = blocks[k, interior[i], interior[j]]
        if not lu_factor(interior_lu[k], interior_pivots[k]):
            ok = False
        for j in range(p):
            column = np.empty(mi, dtype=blocks.dtype)
            for i in range(mi):
                column[i] = blocks[k, interior[i], interface[j]]
            lu_solve(interior_lu[k], interior_pivots[k], column)
            coupling[k, :, j] = column
        for a in range(p):
            for b in range(p):
                acc = blocks[k, interface[a], interface[b]]
                for i in range(mi):
                    acc -= blocks[k, interface[a], interior[i]] * coupling[k, i, b]
                schur[interface_of_leg[k, a], interface_of_leg[k, b]] += acc
    schur_pivots = np.empty(n_interface, dtype=np.int64)
    if n_interface > 0 and not lu_factor(schur, schur_pivots):
        ok = False
    return interior_lu, interior_pivots, coupling, schur, schur_pivots, ok


@njit(cache=True)
def structured_solve(blocks, interface, interior, interface_of_leg, factor, rhs_legs, rhs_interface):
    """Solve with a factor of :func:`structured_factor`, in place.

    rhs_legs: (N, m) right-hand sides in leg-local unknowns (entries at ``interface`` are
    ignored; they belong to ``rhs_interface``); rhs_interface: (nI,).
    On return rhs_legs holds the leg solution (interface entries filled in too) and
    rhs_interface the interface solution.
    """
    interior_lu, interior_pivots, coupling, schur_lu, schur_pivots, ok = factor
    legs = rhs_legs.shape[0]
    mi = interior.shape[0]
    p = interface.shape[0]
    y = np.empty((legs, mi), dtype=rhs_legs.dtype)
    for k in range(legs):
        for i in range(mi):
            y[k, i] = rhs_legs[k, interior[i]]
        lu_solve(interior_lu[k], interior_pivots[k], y[k])
        for a in range(p):
            acc = 0.0 * blocks[k, 0, 0]
            for i in range(mi):
                acc += blocks[k, interface[a], interior[i]] * y[k, i]
            rhs_interface[interface_of_leg[k, a]] -= acc
    if rhs_interface.shape[0] > 0:
        lu_solve(schur_lu, schur_pivots, rhs_interface)
    for k in range(legs):
        for i in range(mi):
            acc = y[k, i]
            for b in range(p):
                acc -= coupling[k, i, b] * rhs_interface[interface_of_leg[k, b]]
            rhs_legs[k, interior[i]] = acc
        for b in range(p):
            rhs_legs[k, interface[b]] = rhs_interface[interface_of_leg[k, b]]
