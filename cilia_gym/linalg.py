"""Dense, banded and bordered-banded LU kernels and the structured solver of the Newton systems.

Legs couple to each other and to the body only through their bases, so the Newton matrix
of the whole robot is block diagonal (one dense block per leg) plus an *interface* system
over the base unknowns (4 per leg: X(0), X'(0), Y(0), Y'(0)) and the body (3). Each leg's
interior unknowns are eliminated with its own LU; the Schur complement left on the
interface couples only neighbouring bases (the alpha springs) and every base to the body
(the beta springs), so it is banded (bandwidth 2p - 1 for p unknowns per leg) with a
dense border of the body's 3 unknowns. It is stored and factored as such
(:class:`BorderedBand`, :func:`bordered_factor`): cost O(N) in the number of legs.

Legs with the global penalty in band storage put one more unknown per leg on the interface,
the bordering unknown of the penalty's rank-one term (system.leg_newton_blocks).

Keeping the base slopes on the interface means that a term acting only on them (the
P-law's Jacobian, whose stiff direction turns with the leg) changes only the interface
system, which is cheap to refactor inside the Newton iteration.

All kernels are generic in the dtype (real and complex Newton systems of Radau IIA).
"""

from typing import NamedTuple

import numpy as np
from numba import njit


@njit(cache=True)
def pivot_size(x):
    """|Re x| + |Im x|: LAPACK's pivot measure for complex matrices (no square root)."""
    return abs(x.real) + abs(x.imag)


@njit(cache=True)
def lu_factor(a, pivots):
    """In-place LU with partial pivoting (a = P L U); returns False if singular."""
    n = a.shape[0]
    for k in range(n):
        p = k
        best = pivot_size(a[k, k])
        for i in range(k + 1, n):
            size = pivot_size(a[i, k])
            if size > best:
                best = size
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


# --- banded matrices -----------------------------------------------------------------------
# A banded matrix with kl sub- and ku super-diagonals is stored row by row as
# band[i, j - i + kl] = A[i, j] for -kl <= j - i <= kl + ku: the extra kl super-diagonals
# hold the fill-in of partial pivoting (as LAPACK's gbtrf).


@njit(cache=True)
def band_width(kl, ku):
    return 2 * kl + ku + 1


@njit(cache=True)
def band_lu_factor(band, kl, ku, pivots):
    """In-place LU with partial pivoting of a banded matrix; returns False if singular."""
    n = band.shape[0]
    for k in range(n):
        last_row = min(n - 1, k + kl)
        last_col = min(n - 1, k + kl + ku)
        p = k
        best = pivot_size(band[k, kl])
        for i in range(k + 1, last_row + 1):
            size = pivot_size(band[i, k - i + kl])
            if size > best:
                best = size
                p = i
        pivots[k] = p
        if best == 0.0:
            return False
        if p != k:
            for j in range(k, last_col + 1):
                tmp = band[k, j - k + kl]
                band[k, j - k + kl] = band[p, j - p + kl]
                band[p, j - p + kl] = tmp
        inv = 1.0 / band[k, kl]
        for i in range(k + 1, last_row + 1):
            factor = band[i, k - i + kl] * inv
            band[i, k - i + kl] = factor
            if factor != 0.0:
                for j in range(k + 1, last_col + 1):
                    band[i, j - i + kl] -= factor * band[k, j - k + kl]
    return True


@njit(cache=True)
def band_lu_solve(band, kl, ku, pivots, b):
    """Solve in place for one right-hand side with a factor from :func:`band_lu_factor`."""
    n = band.shape[0]
    for k in range(n):
        p = pivots[k]
        if p != k:
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
        for i in range(k + 1, min(n - 1, k + kl) + 1):
            b[i] -= band[i, k - i + kl] * b[k]
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, min(n - 1, i + kl + ku) + 1):
            acc -= band[i, j - i + kl] * b[j]
        b[i] = acc / band[i, kl]


@njit(cache=True)
def band_ldl_factor(lower, b):
    """In-place LDL^T of a symmetric positive definite banded matrix (no pivoting), stored
    as its lower band: lower[i, b + j - i] = A[i, j] for i - b <= j <= i. On return the
    strictly lower part holds L and the last column D. Returns False if a pivot D_i <= 0
    (not positive definite)."""
    n = lower.shape[0]
    for i in range(n):
        first = max(0, i - b)
        row_i = lower[i]
        for j in range(first, i):
            row_j = lower[j]
            acc = row_i[b + j - i]
            for k in range(first, j):
                acc -= row_i[b + k - i] * lower[k, b] * row_j[b + k - j]
            row_i[b + j - i] = acc / lower[j, b]
        diagonal = row_i[b]
        for k in range(first, i):
            diagonal -= row_i[b + k - i] * row_i[b + k - i] * lower[k, b]
        if not diagonal > 0.0:
            return False
        row_i[b] = diagonal
    return True


@njit(cache=True)
def band_ldl_solve(lower, b, x):
    """Solve A x = rhs in place with a factor from :func:`band_ldl_factor`."""
    n = lower.shape[0]
    for i in range(n):
        acc = x[i]
        for k in range(max(0, i - b), i):
            acc -= lower[i, b + k - i] * x[k]
        x[i] = acc
    for i in range(n):
        x[i] /= lower[i, b]
    for i in range(n - 1, -1, -1):
        acc = x[i]
        for k in range(i + 1, min(n, i + b + 1)):
            acc -= lower[k, b + i - k] * x[k]
        x[i] = acc


class BorderedBand(NamedTuple):
    """[[A, B], [C, D]]: A banded (n, n) in band storage, B (n, b), C (b, n), D (b, b)."""

    band: np.ndarray  # (n, 2 kl + ku + 1)
    cols: np.ndarray  # B
    rows: np.ndarray  # C
    corner: np.ndarray  # D
    kl: int
    ku: int


@njit(cache=True)
def bordered_zeros(n, border, kl, ku, dtype):
    return BorderedBand(
        np.zeros((n, band_width(kl, ku)), dtype=dtype), np.zeros((n, border), dtype=dtype),
        np.zeros((border, n), dtype=dtype), np.zeros((border, border), dtype=dtype), kl, ku,
    )


@njit(cache=True)
def bordered_to_dense(matrix):
    """The full matrix (tests and the dense Jacobian)."""
    n = matrix.band.shape[0]
    b = matrix.corner.shape[0]
    out = np.zeros((n + b, n + b), dtype=matrix.band.dtype)
    for i in range(n):
        for j in range(max(0, i - matrix.kl), min(n, i + matrix.kl + matrix.ku + 1)):
            out[i, j] = matrix.band[i, j - i + matrix.kl]
    out[:n, n:] = matrix.cols
    out[n:, :n] = matrix.rows
    out[n:, n:] = matrix.corner
    return out


class BorderedFactor(NamedTuple):
    band_lu: np.ndarray
    band_pivots: np.ndarray
    solved_cols: np.ndarray  # A^-1 B
    rows: np.ndarray  # C
    schur_lu: np.ndarray  # LU of D - C A^-1 B
    schur_pivots: np.ndarray
    kl: int
    ku: int
    ok: bool


@njit(cache=True)
def bordered_factor(matrix):
    """Factor a :class:`BorderedBand` (its arrays are copied, not overwritten)."""
    n = matrix.band.shape[0]
    b = matrix.corner.shape[0]
    band_lu = matrix.band.copy()
    band_pivots = np.empty(n, dtype=np.int64)
    ok = band_lu_factor(band_lu, matrix.kl, matrix.ku, band_pivots)
    solved = np.empty((n, b), dtype=matrix.band.dtype)
    schur = matrix.corner.copy()
    schur_pivots = np.empty(b, dtype=np.int64)
    if ok:
        column = np.empty(n, dtype=matrix.band.dtype)
        for c in range(b):
            for i in range(n):
                column[i] = matrix.cols[i, c]
            band_lu_solve(band_lu, matrix.kl, matrix.ku, band_pivots, column)
            for i in range(n):
                solved[i, c] = column[i]
        for r in range(b):
            for c in range(b):
                acc = schur[r, c]
                for i in range(n):
                    acc -= matrix.rows[r, i] * solved[i, c]
                schur[r, c] = acc
        if b > 0 and not lu_factor(schur, schur_pivots):
            ok = False
    return BorderedFactor(band_lu, band_pivots, solved, matrix.rows, schur, schur_pivots, matrix.kl, matrix.ku, ok)


@njit(cache=True)
def bordered_solve(factor, x):
    """Solve in place: x (n + b,) holds the right-hand side on entry, the solution on return."""
    n = factor.band_lu.shape[0]
    b = factor.schur_lu.shape[0]
    head = x[:n]
    band_lu_solve(factor.band_lu, factor.kl, factor.ku, factor.band_pivots, head)
    if b == 0:
        return
    tail = x[n:]
    for r in range(b):
        acc = tail[r]
        for i in range(n):
            acc -= factor.rows[r, i] * head[i]
        tail[r] = acc
    lu_solve(factor.schur_lu, factor.schur_pivots, tail)
    for i in range(n):
        acc = head[i]
        for c in range(b):
            acc -= factor.solved_cols[i, c] * tail[c]
        head[i] = acc


# --- legs and interface ------------------------------------------------------------------


class LegElimination(NamedTuple):
    """Each leg's interior unknowns eliminated: LU of the interior block and
    coupling[k] = A_ii^-1 A_ib; ``schur`` (N, p, p) is each leg's A_bb - A_bi A_ii^-1 A_ib.

    With ``band`` < 0 the interior blocks are dense and ``interior_lu`` is (N, mi, mi);
    otherwise they are banded with ``band`` sub- and super-diagonals and ``interior_lu``
    holds their band storage, (N, mi, 3 band + 1)."""

    interior_lu: np.ndarray
    interior_pivots: np.ndarray
    coupling: np.ndarray
    schur: np.ndarray
    band: int
    ok: bool


@njit(cache=True)
def interior_solve(lu, pivots, band, x):
    """x = A_ii^-1 x in place, with one leg's ``interior_lu`` and ``interior_pivots``."""
    if band < 0:
        lu_solve(lu, pivots, x)
    else:
        band_lu_solve(lu, band, band, pivots, x)


@njit(cache=True)
def eliminate_interiors(blocks, interface, interior, band):
    """Block elimination of every leg's interior unknowns.

    blocks: (N, m, m) leg blocks in leg-local free unknowns, dtype real or complex;
    interior: (mi,) local indices eliminated inside each leg; interface: (p,) local indices
    shared with the interface system. ``band`` >= 0: the interior blocks (in the order of
    ``interior``) are zero outside ``band`` sub- and super-diagonals, and are factored in
    band storage, O(mi band^2) instead of O(mi^3); entries outside the band are not read.
    """
    legs = blocks.shape[0]
    mi = interior.shape[0]
    p = interface.shape[0]
    if band < 0:
        interior_lu = np.empty((legs, mi, mi), dtype=blocks.dtype)
    else:  # zeros: the fill-in diagonals start empty
        interior_lu = np.zeros((legs, mi, band_width(band, band)), dtype=blocks.dtype)
    interior_pivots = np.empty((legs, mi), dtype=np.int64)
    coupling = np.empty((legs, mi, p), dtype=blocks.dtype)
    schur = np.empty((legs, p, p), dtype=blocks.dtype)
    column = np.empty(mi, dtype=blocks.dtype)
    ok = True
    for k in range(legs):
        lu = interior_lu[k]
        if band < 0:
            for i in range(mi):
                for j in range(mi):
                    lu[i, j] = blocks[k, interior[i], interior[j]]
            factored = lu_factor(lu, interior_pivots[k])
        else:
            for i in range(mi):
                for j in range(max(0, i - band), min(mi, i + band + 1)):
                    lu[i, j - i + band] = blocks[k, interior[i], interior[j]]
            factored = band_lu_factor(lu, band, band, interior_pivots[k])
        if not factored:
            ok = False
            continue
        for j in range(p):
            for i in range(mi):
                column[i] = blocks[k, interior[i], interface[j]]
            interior_solve(lu, interior_pivots[k], band, column)
            coupling[k, :, j] = column
        for a in range(p):
            for b in range(p):
                acc = blocks[k, interface[a], interface[b]]
                for i in range(mi):
                    acc -= blocks[k, interface[a], interior[i]] * coupling[k, i, b]
                schur[k, a, b] = acc
    return LegElimination(interior_lu, interior_pivots, coupling, schur, band, ok)


@njit(cache=True)
def add_leg_schur(matrix, elimination):
    """Add each leg's Schur complement to the diagonal blocks of the interface system
    (leg k's p interface unknowns are interface entries k p ... k p + p - 1)."""
    legs, p, _ = elimination.schur.shape
    for k in range(legs):
        for a in range(p):
            for b in range(p):
                matrix.band[k * p + a, b - a + matrix.kl] += elimination.schur[k, a, b]


@njit(cache=True)
def structured_solve(blocks, interface, interior, elimination, interface_factor, rhs_legs, rhs_interface):
    """Solve blockdiag(blocks) + interface coupling in place.

    rhs_legs: (N, m) right-hand sides in leg-local unknowns (entries at ``interface`` are
    ignored; they belong to ``rhs_interface``); rhs_interface: (nI,) with leg k's interface
    unknowns at k p ... k p + p - 1, then the body. On return rhs_legs holds the leg
    solution (interface entries filled in too) and rhs_interface the interface solution.
    """
    legs = rhs_legs.shape[0]
    mi = interior.shape[0]
    p = interface.shape[0]
    y = np.empty((legs, mi), dtype=rhs_legs.dtype)
    for k in range(legs):
        for i in range(mi):
            y[k, i] = rhs_legs[k, interior[i]]
        interior_solve(elimination.interior_lu[k], elimination.interior_pivots[k], elimination.band, y[k])
        for a in range(p):
            acc = 0.0 * blocks[k, 0, 0]
            for i in range(mi):
                acc += blocks[k, interface[a], interior[i]] * y[k, i]
            rhs_interface[k * p + a] -= acc
    if rhs_interface.shape[0] > 0:
        bordered_solve(interface_factor, rhs_interface)
    for k in range(legs):
        for i in range(mi):
            acc = y[k, i]
            for b in range(p):
                acc -= elimination.coupling[k, i, b] * rhs_interface[k * p + b]
            rhs_legs[k, interior[i]] = acc
        for b in range(p):
            rhs_legs[k, interface[b]] = rhs_interface[k * p + b]
