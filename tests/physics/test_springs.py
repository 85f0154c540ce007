"""Basal coupling springs (physics/springs.py, thesis Eq. 3.20)."""

import numpy as np
import pytest

from cilia_gym.physics.springs import spring_force


def test_a_stretched_spring_pulls_its_end_back_and_a_compressed_one_pushes_it_out():
    k = np.empty((2, 2))
    fx, fy = spring_force(1.0, 0.0, 0.0, 0.0, 500.0, 0.5, k)
    assert fx < 0 and fy == 0
    fx, fy = spring_force(0.2, 0.0, 0.0, 0.0, 500.0, 0.5, k)
    assert fx > 0


def test_the_force_is_eq_3_20_along_the_spring_and_zero_at_rest_length():
    k = np.empty((2, 2))
    p1, p2, stiffness, rest = np.array([0.3, -0.4]), np.array([-0.1, 0.2]), 350.0, 0.5
    gamma = np.linalg.norm(p1 - p2)
    force = np.array(spring_force(*p1, *p2, stiffness, rest, k))
    np.testing.assert_allclose(force, stiffness * (rest - gamma) / gamma * (p1 - p2), rtol=1e-14)
    # |F| = k |gamma - L|: Hooke's law in the spring's own length
    assert np.linalg.norm(force) == pytest.approx(stiffness * abs(gamma - rest), rel=1e-14)
    at_rest = p2 + rest * (p1 - p2) / gamma
    np.testing.assert_allclose(spring_force(*at_rest, *p2, stiffness, rest, k), 0.0, atol=1e-12)


def central_difference(force_of, point: np.ndarray, step: float = 1e-7) -> np.ndarray:
    """d force_of / d point, 2x2, by central differences."""
    columns = []
    for j in range(2):
        plus, minus = point.copy(), point.copy()
        plus[j] += step
        minus[j] -= step
        columns.append((np.array(force_of(plus)) - np.array(force_of(minus))) / (2 * step))
    return np.column_stack(columns)


@pytest.mark.parametrize("p1", [(0.3, -0.4), (1.2, 0.05), (-0.02, 0.01)])
def test_the_stiffness_matrix_matches_central_differences_of_the_force(p1):
    p1, p2, stiffness, rest = np.array(p1), np.array([-0.1, 0.2]), 350.0, 0.5
    analytic, scratch = np.empty((2, 2)), np.empty((2, 2))
    spring_force(*p1, *p2, stiffness, rest, analytic)
    by_p1 = central_difference(lambda p: spring_force(*p, *p2, stiffness, rest, scratch), p1)
    np.testing.assert_allclose(analytic, by_p1, rtol=1e-6, atol=1e-6 * stiffness)
    # the force on p1 depends on p1 - p2 only, so dF1/dp2 = -dF1/dp1
    by_p2 = central_difference(lambda p: spring_force(*p1, *p, stiffness, rest, scratch), p2)
    np.testing.assert_allclose(by_p2, -analytic, rtol=1e-6, atol=1e-6 * stiffness)
