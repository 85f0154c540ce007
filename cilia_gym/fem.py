"""Cubic-Hermite finite elements for one planar filament (thesis Sec. 3.3.6, App. A.3-A.4).

A leg of length ``l`` carries ``n`` uniformly spaced nodes. Each node ``k`` holds four
unknowns, stored node by node so that the element matrices are banded::

    q[4k + 0] = X(s_k)    (thesis a_k)      q[4k + 2] = Y(s_k)    (thesis c_k)
    q[4k + 1] = X'(s_k)   (thesis b_k)      q[4k + 3] = Y'(s_k)   (thesis d_k)

The thesis orders the same unknowns field by field (all a, then b, c, d); the physics is
identical. On an element of length ``h`` with local coordinate ``xi = (s - s_k)/h`` the
Hermite shape functions (Eq. 3.37) are::

    N0 = 1 - 3 xi^2 + 2 xi^3       (value at s_k)       N2 = 3 xi^2 - 2 xi^3     (value at s_k+1)
    N1 = h (xi - 2 xi^2 + xi^3)    (slope at s_k)       N3 = h (xi^3 - xi^2)     (slope at s_k+1)

All integrals use 4-point Gauss-Legendre quadrature per element, exact for polynomials
up to degree 7: the mass integrand phi^T phi has degree 6, the constraint integrand
(X'^2 + Y'^2) degree 4, and the internal-shear integrand degree <= 5 for a piecewise
linear shear density, so every matrix below is exact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

QUADRATURE_POINTS = 4
DOFS_PER_NODE = 4
# an element couples its two nodes' 8 consecutive unknowns: every element-local matrix of a
# leg lies within this many sub- and super-diagonals
ELEMENT_BAND = 2 * DOFS_PER_NODE - 1


def hermite_shape(xi: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Shape functions and their first and second derivatives with respect to s.

    Returns three arrays of shape ``(len(xi), 4)``.
    """
    xi = np.asarray(xi, dtype=float)
    value = np.stack(
        [1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3, h * (xi**3 - xi**2)],
        axis=-1,
    )
    slope = np.stack(
        [(-6 * xi + 6 * xi**2) / h, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / h, 3 * xi**2 - 2 * xi],
        axis=-1,
    )
    curvature = np.stack(
        [(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2, (6 * xi - 2) / h],
        axis=-1,
    )
    return value, slope, curvature


@dataclass(frozen=True)
class HermiteMesh:
    """Uniform mesh of one leg with quadrature tables and the constant FE matrices.

    Attributes (``m = 4 n`` unknowns per leg, ``E = n - 1`` elements, ``Q`` quadrature points):
        length, nodes, element_length: geometry.
        qp_s: (E, Q) arclength of each quadrature point.
        qp_weight: (Q,) quadrature weights already multiplied by the element length.
        phi, dphi, ddphi: (Q, 4) element shape functions and s-derivatives at the points.
        x_dofs, y_dofs: (E, 4) leg-local indices of the X- and Y-unknowns of each element.
        mass: (m, m) int phi^T phi on both fields (Eq. A.8, without rho).
        bending: (m, m) int phi''^T phi'' on both fields (Eq. A.9 with Q_i = 1).
        slope: (m, m) int phi'^T phi' on both fields (Eq. 3.40).
        gravity_load: (m,) int phi^T on the X-field only (last term of Eq. A.11, without rho g).
    """

    length: float
    nodes: int
    element_length: float
    qp_s: np.ndarray
    qp_weight: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    x_dofs: np.ndarray
    y_dofs: np.ndarray
    mass: np.ndarray
    bending: np.ndarray
    slope: np.ndarray
    gravity_load: np.ndarray

    @property
    def dofs(self) -> int:
        return DOFS_PER_NODE * self.nodes

    @property
    def elements(self) -> int:
        return self.nodes - 1

    @property
    def node_s(self) -> np.ndarray:
        return np.linspace(0.0, self.length, self.nodes)

    def evaluate(self, q_leg: np.ndarray, s: np.ndarray, derivative: int = 0) -> np.ndarray:
        """(X, Y) or their s-derivatives at arclengths ``s`` for leg unknowns ``q_leg``.

        ``q_leg`` may carry leading batch axes (..., 4n); the result has shape (..., len(s), 2).
        """
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        element = np.minimum((s / self.element_length).astype(int), self.elements - 1)
        xi = s / self.element_length - element
        tables = hermite_shape(xi, self.element_length)
        shape = tables[derivative]  # (S, 4)
        q_leg = np.asarray(q_leg)
        x_local = q_leg[..., self.x_dofs[element]]  # (..., S, 4)
        y_local = q_leg[..., self.y_dofs[element]]
        return np.stack([np.sum(x_local * shape, axis=-1), np.sum(y_local * shape, axis=-1)], axis=-1)

    def interpolate_shape(self, positions, tangents) -> np.ndarray:
        """Leg unknowns (4n,) that interpolate a curve given by callables r(s) and r'(s)."""
        s = self.node_s
        q = np.zeros(self.dofs)
        r = np.array([positions(sk) for sk in s], dtype=float)
        t = np.array([tangents(sk) for sk in s], dtype=float)
        q[0::4], q[2::4] = r[:, 0], r[:, 1]
        q[1::4], q[3::4] = t[:, 0], t[:, 1]
        return q


def build_mesh(length: float, nodes: int) -> HermiteMesh:
    """Quadrature tables and exact element integrals for ``nodes`` uniformly spaced nodes."""
    if nodes < 2:
        raise ValueError(f"leg.nodes: expected an integer >= 2, got {nodes}")
    if not length > 0:
        raise ValueError(f"leg.length: expected a positive number, got {length}")
    h = length / (nodes - 1)
    gauss_x, gauss_w = np.polynomial.legendre.leggauss(QUADRATURE_POINTS)
    xi = 0.5 * (gauss_x + 1.0)
    weight = 0.5 * gauss_w * h
    phi, dphi, ddphi = hermite_shape(xi, h)
    elements = nodes - 1
    base = DOFS_PER_NODE * np.arange(elements)[:, None]
    x_dofs = base + np.array([0, 1, 4, 5])
    y_dofs = base + np.array([2, 3, 6, 7])
    qp_s = h * (np.arange(elements)[:, None] + xi[None, :])

    m = DOFS_PER_NODE * nodes
    mass = np.zeros((m, m))
    bending = np.zeros((m, m))
    slope = np.zeros((m, m))
    gravity_load = np.zeros(m)
    mass_e = np.einsum("q,qi,qj->ij", weight, phi, phi)
    bending_e = np.einsum("q,qi,qj->ij", weight, ddphi, ddphi)
    slope_e = np.einsum("q,qi,qj->ij", weight, dphi, dphi)
    load_e = weight @ phi
    for e in range(elements):
        for dofs in (x_dofs[e], y_dofs[e]):
            idx = np.ix_(dofs, dofs)
            mass[idx] += mass_e
            bending[idx] += bending_e
            slope[idx] += slope_e
        gravity_load[x_dofs[e]] += load_e
    return HermiteMesh(
        length=float(length),
        nodes=int(nodes),
        element_length=h,
        qp_s=qp_s,
        qp_weight=weight,
        phi=phi,
        dphi=dphi,
        ddphi=ddphi,
        x_dofs=x_dofs,
        y_dofs=y_dofs,
        mass=mass,
        bending=bending,
        slope=slope,
        gravity_load=gravity_load,
    )
