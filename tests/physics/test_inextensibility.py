"""The inextensibility penalty's measure and its derivatives (physics/inextensibility.py)."""

import numpy as np
import pytest

from cilia_gym.fem import build_mesh
from cilia_gym.physics.inextensibility import add_hessian, constraint_gradient, hessian_times


def test_measure_gradient_and_hessian_are_those_of_the_quadratic_form_of_the_slope_matrix():
    """V = int (X'^2 + Y'^2 - 1) ds = q^T S q - l with S = int phi'^T phi' on both fields (the
    slope matrix of fem.py), so g = dV/dq = 2 S q, Vd = g.v, v.H.v = 2 v^T S v and H = 2 S."""
    mesh = build_mesh(1.3, 5)
    rng = np.random.default_rng(5)
    q, v, u = rng.standard_normal((3, mesh.dofs))
    slope = mesh.slope
    gradient = np.empty(mesh.dofs)
    measure, rate, quadratic_rate = constraint_gradient(q, v, mesh.x_dofs, mesh.y_dofs, mesh.qp_weight, mesh.dphi,
                                                        0, mesh.elements, gradient)
    assert measure == pytest.approx(q @ slope @ q - mesh.length, rel=1e-12)
    np.testing.assert_allclose(gradient, 2 * slope @ q, rtol=1e-12, atol=1e-12)
    assert rate == pytest.approx(2 * q @ slope @ v, rel=1e-12)
    assert quadratic_rate == pytest.approx(2 * v @ slope @ v, rel=1e-12)
    product = np.empty(mesh.dofs)
    hessian_times(u, mesh.x_dofs, mesh.y_dofs, mesh.qp_weight, mesh.dphi, 0, mesh.elements, product)
    np.testing.assert_allclose(product, 2 * slope @ u, rtol=1e-12, atol=1e-12)
    slope_element = np.einsum("q,qi,qj->ij", mesh.qp_weight, mesh.dphi, mesh.dphi)
    matrix = np.zeros((mesh.dofs, mesh.dofs))
    add_hessian(0.5, mesh.x_dofs, mesh.y_dofs, slope_element, 0, mesh.elements, matrix)
    np.testing.assert_allclose(matrix, slope, rtol=1e-12, atol=1e-12)
