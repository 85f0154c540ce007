"""Basal coupling springs (physics/springs.py, thesis Eq. 3.20)."""

import numpy as np
import pytest

from cilia_gym import build_scene
from cilia_gym.physics.springs import spring_force
from cilia_gym.system import add_basal_springs, empty_interface, unpack_state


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


def test_the_basal_springs_pass_no_moment_about_a_legs_pivot():
    """Eqs. 3.17-3.20 act at the base point r_i(0, t) only: the springs' generalised forces
    land on each leg's base position unknowns X(0), Y(0), none on the base tangent X'(0),
    Y'(0) or further along the leg, and turning a leg about its base leaves them unchanged.
    A leg with no base moment (a passive one) therefore gets no torque from its neighbours."""
    scene = build_scene("thesis")
    model = scene.model
    q_legs, _, body_q, _ = unpack_state(model, scene.y0)
    shift = np.random.default_rng(0).uniform(-0.05, 0.05, (model.legs, 2))  # stretch the springs
    q_legs[:, 0::4] += shift[:, :1]  # each leg moved rigidly, so its shape stays admissible
    q_legs[:, 2::4] += shift[:, 1:]

    def spring_forces(q):
        leg_force, body_force = np.zeros_like(q), np.zeros(3)
        add_basal_springs(model, q, body_q, leg_force, body_force, empty_interface(model, False, np.float64), False)
        return leg_force

    forces = spring_forces(q_legs)
    assert np.all(np.abs(forces[:, [0, 2]]).max(axis=1) > 1.0)  # every leg is pushed or pulled at its base
    assert np.all(forces[:, 1] == 0.0) and np.all(forces[:, 3:] == 0.0)
    turned = q_legs.copy()
    angle = 0.7  # every leg turned rigidly about its base point
    for k in range(model.legs):
        x, y = q_legs[k, 0::4], q_legs[k, 2::4]
        dx, dy = x - x[0], y - y[0]
        turned[k, 0::4] = x[0] + np.cos(angle) * dx - np.sin(angle) * dy
        turned[k, 2::4] = y[0] + np.sin(angle) * dx + np.cos(angle) * dy
        tx, ty = q_legs[k, 1::4], q_legs[k, 3::4]
        turned[k, 1::4] = np.cos(angle) * tx - np.sin(angle) * ty
        turned[k, 3::4] = np.sin(angle) * tx + np.cos(angle) * ty
    np.testing.assert_array_equal(spring_forces(turned), forces)
