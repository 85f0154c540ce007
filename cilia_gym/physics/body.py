"""Rigid U-shaped body (thesis Eqs. 3.1-3.4, 3.44-3.48, 3.51).

Body unknowns q_b = (X_body, Y_body, theta); a body-fixed point with initial offset r0
from the centre of mass sits at r = r_C + R(theta) r0 (Eq. 3.3).
"""

import numpy as np
from numba import njit


@njit(cache=True)
def body_point(body_q, offset_x, offset_y):
    """Position of a body-fixed point and d(position)/d theta."""
    c = np.cos(body_q[2])
    s = np.sin(body_q[2])
    rx = c * offset_x - s * offset_y
    ry = s * offset_x + c * offset_y
    return body_q[0] + rx, body_q[1] + ry, -ry, rx


@njit(cache=True)
def add_point_force_on_body(
    body_q, offset_x, offset_y, fx, fy, df_dpoint, body_force, body_dforce_dq, with_jacobian
):
    """Generalised force Q = (dr/dq_b)^T F of a force F(r) acting at a body point (Eqs. 3.50,
    3.53). ``df_dpoint`` is dF/dr (2x2); its chain-rule terms and the curvature term
    F . d2r/dtheta2 go into ``body_dforce_dq``."""
    px, py, drx, dry = body_point(body_q, offset_x, offset_y)
    body_force[0] += fx
    body_force[1] += fy
    body_force[2] += fx * drx + fy * dry
    if with_jacobian:
        jac = np.empty((2, 3))
        jac[0, 0] = 1.0
        jac[0, 1] = 0.0
        jac[0, 2] = drx
        jac[1, 0] = 0.0
        jac[1, 1] = 1.0
        jac[1, 2] = dry
        for a in range(3):
            for b in range(3):
                acc = 0.0
                for i in range(2):
                    for j in range(2):
                        acc += jac[i, a] * df_dpoint[i, j] * jac[j, b]
                body_dforce_dq[a, b] += acc
        # d2r/dtheta2 = -R(theta) r0 = -(r - r_C)
        body_dforce_dq[2, 2] -= fx * (px - body_q[0]) + fy * (py - body_q[1])


@njit(cache=True)
def add_body_inertial_terms(body_v, mass, damping, g, body_force, body_dforce_dv, with_jacobian):
    """Weight m g along +X (Eq. 3.46) and damping -zeta qdot_b (Eqs. 3.47-3.48)."""
    body_force[0] += mass * g
    for a in range(3):
        body_force[a] -= damping * body_v[a]
    if with_jacobian:
        for a in range(3):
            body_dforce_dv[a, a] -= damping
