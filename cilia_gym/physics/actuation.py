"""Base moments (thesis Eqs. 3.21, 3.24-3.25, A.11).

A base moment M0 does virtual work M0 dpsi(0) with dpsi = -Y' dX' + X' dY' (Eq. 3.34), so
it enters the equations on the base-slope unknowns X'(0) = q[1], Y'(0) = q[3] as
M0 (-Y'(0), X'(0)).

Reaction on the body (``actuation.reaction_on_body``, not in the thesis): a motor mounted
in the body that turns a leg turns the body the other way (Newton's third law; the thesis'
body equations 3.44-3.48 have no such term). Eq. 3.25's dpsi = -Y' dX' + X' dY' is the
exact dpsi times |r'(0)|^2, so a rigid rotation dphi of the whole robot makes the moment
do the work M0 |r'(0)|^2 dphi; the body takes the opposite, -M0 |r'(0)|^2, so that the
actuation exerts no net moment and the angular momentum of a robot in the air is
conserved exactly (|r'(0)|^2 - 1 is the penalty's small stretch). The P-law still reads the
absolute basal rate psidot(0) of Eq. 3.21.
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
def base_moment_reaction(q, moment):
    """Generalised force on the body's rotation theta from the base moment M0 of one leg."""
    return -moment * (q[1] * q[1] + q[3] * q[3])


@njit(cache=True)
def basal_rate_gradient(q, v):
    """d psidot(0) / d(X'(0), Y'(0), Xdot'(0), Ydot'(0))."""
    xs = q[1]
    ys = q[3]
    r2 = xs * xs + ys * ys
    rate = (xs * v[3] - ys * v[1]) / r2
    return (v[3] / r2 - 2.0 * xs * rate / r2, -v[1] / r2 - 2.0 * ys * rate / r2, -ys / r2, xs / r2)


@njit(cache=True)
def add_rate_controller(q, v, target_rate, gain, force, dforce_dq, dforce_dv, with_jacobian):
    """Thesis P-law M0 = Kp (target_rate - psidot(0)) (Eq. 3.21 with target_rate = -omega).

    Continuous-time feedback inside the integrated dynamics: with Kp = 500 acting on
    base-slope unknowns of inertia ~1e-4 its decay rate is ~1e6 1/s, so it must be
    integrated implicitly (with this Jacobian), never sampled. Returns M0.
    """
    xs = q[1]
    ys = q[3]
    moment = gain * (target_rate - basal_angle_rate(q, v))
    force[1] -= moment * ys
    force[3] += moment * xs
    if with_jacobian:
        d_xs, d_ys, d_xs_dot, d_ys_dot = basal_rate_gradient(q, v)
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
