"""The LU kernels and the structured solver against numpy.linalg.solve on random
well-conditioned systems, real and complex."""

import numpy as np
import pytest

from cilia_gym.linalg import (
    BorderedBand, add_leg_schur, band_ldl_factor, band_ldl_solve, band_lu_factor, band_lu_solve, band_width,
    bordered_factor, bordered_solve,
    bordered_to_dense, bordered_zeros, eliminate_interiors, lu_factor, lu_solve, structured_solve,
)

DTYPES = [np.float64, np.complex128]


def random_matrix(rng, shape, dtype):
    a = rng.standard_normal(shape)
    if dtype == np.complex128:
        a = a + 1j * rng.standard_normal(shape)
    return a.astype(dtype)


def well_conditioned(rng, n, dtype):
    return random_matrix(rng, (n, n), dtype) + 3 * np.sqrt(n) * np.eye(n)


@pytest.mark.parametrize("dtype", DTYPES)
def test_dense_lu_solves_like_numpy(dtype):
    rng = np.random.default_rng(1)
    a = well_conditioned(rng, 12, dtype)
    # a permutation that needs pivoting: the first pivot is zero
    a[0, 0] = 0.0
    b = random_matrix(rng, 12, dtype)
    lu = a.copy()
    pivots = np.empty(12, dtype=np.int64)
    assert lu_factor(lu, pivots)
    x = b.copy()
    lu_solve(lu, pivots, x)
    np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-12, atol=1e-12)


def test_dense_lu_reports_a_singular_matrix():
    a = np.ones((3, 3))
    assert not lu_factor(a, np.empty(3, dtype=np.int64))


def random_band(rng, n, kl, ku, dtype):
    """Random banded matrix (dense) whose pivoting is not trivial: a weak diagonal."""
    a = random_matrix(rng, (n, n), dtype)
    i, j = np.indices((n, n))
    a[(j - i > ku) | (i - j > kl)] = 0.0
    a[np.diag_indices(n)] *= 0.1
    return a


def to_band(a, kl, ku):
    n = a.shape[0]
    band = np.zeros((n, band_width(kl, ku)), dtype=a.dtype)
    for i in range(n):
        for j in range(max(0, i - kl), min(n, i + ku + 1)):
            band[i, j - i + kl] = a[i, j]
    return band


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("kl, ku", [(1, 1), (7, 7), (2, 5)])
def test_band_lu_with_partial_pivoting_solves_like_numpy(dtype, kl, ku):
    rng = np.random.default_rng(2)
    n = 30
    a = random_band(rng, n, kl, ku, dtype)
    b = random_matrix(rng, n, dtype)
    band = to_band(a, kl, ku)
    pivots = np.empty(n, dtype=np.int64)
    assert band_lu_factor(band, kl, ku, pivots)
    assert np.any(pivots != np.arange(n))  # the test exercises row interchanges
    x = b.copy()
    band_lu_solve(band, kl, ku, pivots, x)
    np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-10, atol=1e-10)


def random_bordered(rng, n, border, kl, ku, dtype):
    matrix = bordered_zeros(n, border, kl, ku, dtype)
    head = random_band(rng, n, kl, ku, dtype) + 3 * np.eye(n)
    matrix.band[:, :] = to_band(head, kl, ku)
    matrix.cols[:, :] = random_matrix(rng, (n, border), dtype)
    matrix.rows[:, :] = random_matrix(rng, (border, n), dtype)
    matrix.corner[:, :] = well_conditioned(rng, border, dtype) * 3
    return matrix


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("border", [0, 3])
def test_bordered_band_solves_like_numpy(dtype, border):
    rng = np.random.default_rng(3)
    matrix = random_bordered(rng, 24, border, 7, 7, dtype)
    dense = bordered_to_dense(matrix)
    b = random_matrix(rng, 24 + border, dtype)
    factor = bordered_factor(matrix)
    assert factor.ok
    x = b.copy()
    bordered_solve(factor, x)
    np.testing.assert_allclose(x, np.linalg.solve(dense, b), rtol=1e-10, atol=1e-10)
    # the factorization leaves the matrix it was given untouched
    np.testing.assert_array_equal(bordered_to_dense(matrix), dense)


def test_band_ldl_solves_symmetric_positive_definite_band_systems_and_refuses_indefinite_ones():
    """The leg mass matrices' solver (system.banded_accelerations): A = B B^T + D with B
    lower banded and D spanning six orders of magnitude."""
    rng = np.random.default_rng(6)
    n, b = 30, 4
    lower_b = np.tril(rng.standard_normal((n, n))) * (np.subtract.outer(np.arange(n), np.arange(n)) <= b)
    a = lower_b @ lower_b.T + np.diag(10.0 ** rng.uniform(-3, 3, n))
    rows, cols = np.indices((n, n))
    assert np.all(a[np.abs(rows - cols) > b] == 0.0) and np.count_nonzero(a[np.abs(rows - cols) == b]) > 0
    lower = np.zeros((n, b + 1))
    for i in range(n):
        for j in range(max(0, i - b), i + 1):
            lower[i, b + j - i] = a[i, j]
    assert band_ldl_factor(lower, b)
    x = rng.standard_normal(n)
    solution = x.copy()
    band_ldl_solve(lower, b, solution)
    np.testing.assert_allclose(solution, np.linalg.solve(a, x), rtol=1e-9, atol=1e-12)
    indefinite = np.zeros((n, b + 1))
    indefinite[:, b] = 1.0
    indefinite[n // 2, b] = -1.0
    assert not band_ldl_factor(indefinite, b)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("band", [-1, 3])
def test_structured_solver_matches_a_dense_solve_of_the_assembled_system(dtype, band):
    """N leg blocks coupled through p interface unknowns each to a bordered banded
    interface system: the block elimination solves the assembled matrix, with dense
    interior blocks (band -1) and with banded ones factored in band storage."""
    rng = np.random.default_rng(4)
    legs, m, p, border = 5, 18, 4, 3
    interface = np.arange(p, dtype=np.int64)
    interior = np.arange(p, m, dtype=np.int64)
    blocks = np.array([well_conditioned(rng, m, dtype) for _ in range(legs)])
    if band >= 0:  # zero the interior blocks outside the band; the interface rows and columns stay full
        i, j = np.meshgrid(interior, interior, indexing="ij")
        blocks[:, i, j] *= np.abs(i - j) <= band
        assert np.count_nonzero(blocks[0][np.ix_(interior, interior)]) < (m - p) ** 2 / 2
    coupling = random_bordered(rng, legs * p, border, 2 * p - 1, 2 * p - 1, dtype)
    # assembled system: unknowns leg by leg, then the border
    n = legs * m + border
    dense = np.zeros((n, n), dtype=dtype)
    index = np.empty(legs * p + border, dtype=np.int64)
    for k in range(legs):
        dense[k * m:(k + 1) * m, k * m:(k + 1) * m] = blocks[k]
        index[k * p:(k + 1) * p] = k * m + interface
    index[legs * p:] = legs * m + np.arange(border)
    dense[np.ix_(index, index)] += bordered_to_dense(coupling)
    b = random_matrix(rng, n, dtype)

    elimination = eliminate_interiors(blocks, interface, interior, band)
    assert elimination.ok
    assert elimination.interior_lu.shape[2] == (m - p if band < 0 else band_width(band, band))
    interface_matrix = BorderedBand(coupling.band.copy(), coupling.cols, coupling.rows, coupling.corner,
                                    coupling.kl, coupling.ku)
    add_leg_schur(interface_matrix, elimination)
    factor = bordered_factor(interface_matrix)
    rhs_legs = b[:legs * m].reshape(legs, m).copy()
    rhs_interface = b[index].copy()
    structured_solve(blocks, interface, interior, elimination, factor, rhs_legs, rhs_interface)
    x = np.concatenate([rhs_legs.ravel(), rhs_interface[legs * p:]])
    np.testing.assert_allclose(x, np.linalg.solve(dense, b), rtol=1e-9, atol=1e-9)
