"""Hermite element matrices against the closed-form 4x4 beam-element matrices."""

import numpy as np
import pytest

from cilia_gym.fem import ELEMENT_BAND, build_mesh, hermite_shape


def closed_form(h):
    mass = h / 420 * np.array(
        [[156, 22 * h, 54, -13 * h], [22 * h, 4 * h**2, 13 * h, -3 * h**2], [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h**2, -22 * h, 4 * h**2]]
    )
    bending = 1 / h**3 * np.array(
        [[12, 6 * h, -12, 6 * h], [6 * h, 4 * h**2, -6 * h, 2 * h**2], [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h**2, -6 * h, 4 * h**2]]
    )
    slope = 1 / (30 * h) * np.array(
        [[36, 3 * h, -36, 3 * h], [3 * h, 4 * h**2, -3 * h, -(h**2)], [-36, -3 * h, 36, -3 * h], [3 * h, -(h**2), -3 * h, 4 * h**2]]
    )
    load = h / 12 * np.array([6, h, 6, -h])
    return mass, bending, slope, load


@pytest.mark.parametrize("nodes", [2, 3, 5, 9])
def test_element_matrices_match_closed_form(nodes):
    mesh = build_mesh(1.3, nodes)
    h = mesh.element_length
    mass, bending, slope, load = closed_form(h)
    dofs = mesh.x_dofs[0]
    idx = np.ix_(dofs, dofs)
    if nodes == 2:  # a single element: the assembled matrix is the element matrix
        np.testing.assert_allclose(mesh.mass[idx], mass, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(mesh.bending[idx], bending, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(mesh.slope[idx], slope, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(mesh.gravity_load[dofs], load, rtol=1e-12, atol=1e-14)
    # assemble the closed-form matrices ourselves and compare the whole leg matrix
    m = mesh.dofs
    for name, element in (("mass", mass), ("bending", bending), ("slope", slope)):
        full = np.zeros((m, m))
        for e in range(mesh.elements):
            for field in (mesh.x_dofs[e], mesh.y_dofs[e]):
                full[np.ix_(field, field)] += element
        np.testing.assert_allclose(getattr(mesh, name), full, rtol=1e-11, atol=1e-11 / h**3, err_msg=name)
    # the Y field carries no gravity load (gravity acts along +X)
    assert np.all(mesh.gravity_load[mesh.y_dofs.ravel()] == 0.0)
    np.testing.assert_allclose(mesh.gravity_load.sum(), 1.3, rtol=1e-12)  # values sum to l; slope entries cancel per element


def test_leg_matrices_lie_within_the_element_band():
    """The kernels skip the entries outside ELEMENT_BAND diagonals (physics/filament.py,
    the banded leg factorization): exact only if every element-local matrix is zero there,
    and the band must be the narrowest that holds an element's unknowns."""
    mesh = build_mesh(1.3, 9)
    rows, cols = np.indices((mesh.dofs, mesh.dofs))
    outside = np.abs(rows - cols) > ELEMENT_BAND
    for matrix in (mesh.mass, mesh.bending, mesh.slope):
        assert np.all(matrix[outside] == 0.0)
    element = np.concatenate([mesh.x_dofs[3], mesh.y_dofs[3]])
    assert element.max() - element.min() == ELEMENT_BAND


def test_shape_functions_interpolate_nodal_values_and_slopes():
    h = 0.7
    value, slope, _ = hermite_shape(np.array([0.0, 1.0]), h)
    np.testing.assert_allclose(value, [[1, 0, 0, 0], [0, 0, 1, 0]], atol=1e-15)
    np.testing.assert_allclose(slope, [[0, 1, 0, 0], [0, 0, 0, 1]], atol=1e-15)


def test_mesh_reproduces_a_cubic_exactly():
    mesh = build_mesh(2.0, 4)
    x = lambda s: 0.3 - s + 0.5 * s**3
    dx = lambda s: -1 + 1.5 * s**2
    q = mesh.interpolate_shape(lambda r: np.array([x(r), 2 * x(r)]), lambda r: np.array([dx(r), 2 * dx(r)]))
    samples = np.linspace(0, 2.0, 37)
    r = mesh.evaluate(q, samples)
    np.testing.assert_allclose(r[:, 0], x(samples), atol=1e-13)
    np.testing.assert_allclose(r[:, 1], 2 * x(samples), atol=1e-13)
    np.testing.assert_allclose(mesh.evaluate(q, samples, derivative=1)[:, 0], dx(samples), atol=1e-12)


def test_build_mesh_rejects_bad_input():
    with pytest.raises(ValueError, match="leg.nodes"):
        build_mesh(1.0, 1)
    with pytest.raises(ValueError, match="leg.length"):
        build_mesh(-1.0, 5)
