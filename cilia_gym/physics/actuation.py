"""Base moments (thesis Eqs. 3.21, 3.24-3.25, A.11).

A base moment M0 does virtual work M0 dpsi(0) with dpsi = -Y' dX' + X' dY' (Eq. 3.34), so
it enters the equations on the base-slope unknowns X'(0) = q[1], Y'(0) = q[3] as
M0 (-Y'(0), X'(0)).
"""

from numba import njit


@njit(cache=True)
def basal_angle_rate(q, v):
    """psidot(0) = (X' Ydot' - Y' Xdot') / (X'^2 + Y'^2) at the base (rate of Eq. 3.21)."""
    xs = q[1]
    ys = q[3]
    return (xs * v[3] - ys * v[1]) / (xs * xs + ys * ys)


@njit(cache=True)
def add_base_moment(q, moment, force, dforce_dq, with_jacobian):
    """A given moment M0 (held constant over the interval), Eq. 3.25."""
    force[1] -= moment * q[3]
    force[3] += moment * q[1]
    if with_jacobian:
        dforce_dq[1, 3] -= moment
        dforce_dq[3, 1] += moment


@njit(cache=True)
def add_rate_controller(q, v, target_rate, gain, force, dforce_dq, dforce_dv, with_jacobian):
    """Thesis P-law M0 = Kp (target_rate - psidot(0)) (Eq. 3.21 with target_rate = -omega).

    Continuous-time feedback inside the integrated dynamics: with Kp = 500 acting on
    base-slope unknowns of inertia ~1e-4 its decay rate is ~1e6 1/s, so it must be
    integrated implicitly (with this Jacobian), never sampled. Returns M0.
    """
    xs = q[1]
    ys = q[3]
    xs_dot = v[1]
    ys_dot = v[3]
    r2 = xs * xs + ys * ys
    rate = (xs * ys_dot - ys * xs_dot) / r2
    moment = gain * (target_rate - rate)
    force[1] -= moment * ys
    force[3] += moment * xs
    if with_jacobian:
        # d psidot / d(X', Y', Xdot', Ydot')
        d_xs = ys_dot / r2 - 2.0 * xs * rate / r2
        d_ys = -xs_dot / r2 - 2.0 * ys * rate / r2
        d_xs_dot = -ys / r2
        d_ys_dot = xs / r2
        dm = -gain
        dforce_dq[1, 1] -= ys * dm * d_xs
        dforce_dq[1, 3] -= moment + ys * dm * d_ys
        dforce_dq[3, 1] += moment + xs * dm * d_xs
        dforce_dq[3, 3] += xs * dm * d_ys
        dforce_dv[1, 1] -= ys * dm * d_xs_dot
        dforce_dv[1, 3] -= ys * dm * d_ys_dot
        dforce_dv[3, 1] += xs * dm * d_xs_dot
        dforce_dv[3, 3] += xs * dm * d_ys_dot
    return moment
