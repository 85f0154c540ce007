"""The inextensibility penalty's measure and its derivatives (physics/inextensibility.py)."""

import numpy as np
import pytest

from cilia_gym.fem import build_mesh
from cilia_gym.physics.inextensibility import add_hessian, constraint_gradient, constraint_supports, hessian_times


def test_measure_gradient_and_hessian_are_those_of_the_quadratic_form_of_the_slope_matrix():
    """V = int (X'^2 + Y'^2 - 1) ds = q^T S q - l with S = int phi'^T phi' on both fields (the
    slope matrix of fem.py), so g = dV/dq = 2 S q, v.H.v = 2 v^T S v and H = 2 S."""
    mesh = build_mesh(1.3, 5)
    rng = np.random.default_rng(5)
    q, v, u = rng.standard_normal((3, mesh.dofs))
    slope = mesh.slope
    gradient = np.empty(mesh.dofs)
    measure, quadratic_rate = constraint_gradient(q, v, mesh.x_dofs, mesh.y_dofs, mesh.qp_weight, mesh.dphi,
                                                  0, mesh.elements, gradient)
    assert measure == pytest.approx(q @ slope @ q - mesh.length, rel=1e-12)
    np.testing.assert_allclose(gradient, 2 * slope @ q, rtol=1e-12, atol=1e-12)
    assert quadratic_rate == pytest.approx(2 * v @ slope @ v, rel=1e-12)
    product = np.empty(mesh.dofs)
    hessian_times(u, mesh.x_dofs, mesh.y_dofs, mesh.qp_weight, mesh.dphi, 0, mesh.elements, product)
    np.testing.assert_allclose(product, 2 * slope @ u, rtol=1e-12, atol=1e-12)
    slope_element = np.einsum("q,qi,qj->ij", mesh.qp_weight, mesh.dphi, mesh.dphi)
    matrix = np.zeros((mesh.dofs, mesh.dofs))
    add_hessian(0.5, mesh.x_dofs, mesh.y_dofs, slope_element, 0, mesh.elements, matrix)
    np.testing.assert_allclose(matrix, slope, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("first_element, last_element", [(0, 4), (0, 1), (2, 3), (3, 4), (1, 3)])
def test_constraint_support_holds_every_nonzero_of_the_gradient_and_of_h_u(first_element, last_element):
    """The kernels skip the unknowns outside a constraint's support; that is exact only if g
    and H u vanish there, and it saves work only if the range is the elements' own unknowns."""
    mesh = build_mesh(1.3, 5)
    rng = np.random.default_rng(7)
    q, v, u = rng.standard_normal((3, mesh.dofs))
    [[first, end]] = constraint_supports(mesh.x_dofs, mesh.y_dofs, np.array([first_element, last_element]))
    assert end - first == 4 * (last_element - first_element) + 4  # the nodes of the elements, 4 unknowns each
    gradient = np.empty(mesh.dofs)
    product = np.empty(mesh.dofs)
    constraint_gradient(q, v, mesh.x_dofs, mesh.y_dofs, mesh.qp_weight, mesh.dphi, first_element, last_element, gradient)
    hessian_times(u, mesh.x_dofs, mesh.y_dofs, mesh.qp_weight, mesh.dphi, first_element, last_element, product)
    outside = np.ones(mesh.dofs, dtype=bool)
    outside[first:end] = False
    assert np.all(gradient[outside] == 0.0) and np.all(product[outside] == 0.0)
    assert np.count_nonzero(gradient[first:end]) > 0
