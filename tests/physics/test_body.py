"""The rigid body's kinematics and generalised forces (physics/body.py)."""

import numpy as np

from cilia_gym.physics.body import add_point_force_on_body


def test_point_force_on_the_body_and_its_jacobian_match_finite_differences():
    """A force F(r) = -K (r - a) (K symmetric) at the body point r = r_C + R(theta) r0 (Eq. 3.3)
    has the potential U = (r - a)^T K (r - a) / 2: its generalised force is -dU/dq_b, and
    ``body_dforce_dq`` is the derivative of that generalised force."""
    stiffness = np.array([[300.0, 40.0], [40.0, 120.0]])
    anchor = np.array([0.3, -0.2])
    offset = np.array([0.7, -1.1])

    def point(body_q):
        c, s = np.cos(body_q[2]), np.sin(body_q[2])
        return body_q[:2] + np.array([[c, -s], [s, c]]) @ offset

    def potential(body_q):
        d = point(body_q) - anchor
        return 0.5 * d @ stiffness @ d

    def generalised_force(body_q, with_jacobian=False):
        fx, fy = -stiffness @ (point(body_q) - anchor)
        force, jacobian = np.zeros(3), np.zeros((3, 3))
        add_point_force_on_body(body_q, offset[0], offset[1], fx, fy, -stiffness, force, jacobian, with_jacobian)
        return force, jacobian

    body_q = np.array([0.4, 1.3, 0.6])
    force, jacobian = generalised_force(body_q, with_jacobian=True)
    h = 1e-6
    steps = h * np.eye(3)
    gradient = np.array([(potential(body_q + d) - potential(body_q - d)) / (2 * h) for d in steps])
    np.testing.assert_allclose(force, -gradient, rtol=1e-7)
    numeric = np.array([(generalised_force(body_q + d)[0] - generalised_force(body_q - d)[0]) / (2 * h)
                        for d in steps]).T
    np.testing.assert_allclose(jacobian, numeric, rtol=1e-6, atol=1e-6 * np.abs(numeric).max())
