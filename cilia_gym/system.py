"""The assembled equations of motion M(q) qdd = F(q, qdot) of a scene (thesis Eq. 3.57).

A scene is compiled into a :class:`Model` (a NamedTuple of arrays and numbers, so numba
can take it) holding only what the scene has: component flags switch whole kernels off,
and a clamped leg base or an absent/clamped body removes those unknowns from the state.

State layout (``y = [q, qdot]``, ``nq = N * m_free + body_dofs``)::

    q = [leg_0 free unknowns, ..., leg_{N-1} free unknowns, (X_body, Y_body, theta)]

where a leg's free unknowns are its 4n nodal unknowns (:mod:`cilia_gym.fem`) from local
index ``first_dof`` on (0 for a spring-mounted base, 4 for a clamped base).

:func:`accelerations` gives qdd (the explicit ODE y' = (qdot, qdd) used by every
integrator); :func:`jacobian_blocks` gives dF/dq, dF/dqdot and M in the block structure
used by :mod:`cilia_gym.linalg`.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from .linalg import (
    BorderedBand, BorderedFactor, LegElimination, add_leg_schur, band_ldl_factor, band_ldl_solve,
    bordered_factor, bordered_to_dense, bordered_zeros, eliminate_interiors, lu_factor, lu_solve, structured_solve,
)
from .radau import RadauResult, RadauStats, integrate, register_system
from .physics.actuation import (
    add_base_moment, add_rate_controller, base_moment_reaction, basal_angle_rate, basal_rate_gradient,
)
from .physics.body import add_body_inertial_terms, add_point_force_on_body, body_point
from .physics.contact import body_contact_force, penetration, tip_contact_force
from .physics.filament import (
    add_bending, add_gravity, add_internal_damping, add_internal_shear, add_tip_load, add_viscous_damping,
)
from .physics.inextensibility import add_inextensibility_penalty, subtract_mass_derivative
from .physics.springs import spring_force
from .physics.torsion import torsion_spring

BODY_NONE = 0
BODY_CLAMPED = 1
BODY_FREE = 2

BASE_SLOPES = (1, 3)  # local indices of X'(0), Y'(0), where base moments act (Eq. 3.25)


class Model(NamedTuple):
    """Everything the kernels need about a scene (built by :mod:`cilia_gym.scene`)."""

    # finite elements (see HermiteMesh)
    x_dofs: np.ndarray
    y_dofs: np.ndarray
    qp_weight: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    leg_mass: np.ndarray
    free_mass_inverse: np.ndarray  # (mf, mf) inverse of rho * leg_mass on the free unknowns
    free_mass_ldl: np.ndarray  # (mf, leg_band + 1) band LDL^T of rho * leg_mass with rank_one_penalty, else (0, 0)
    bending: np.ndarray
    gravity_load: np.ndarray
    slope_element: np.ndarray
    constraint_elements: np.ndarray  # (C + 1,) element bounds of the C penalty constraints
    constraint_support: np.ndarray  # (C, 2) [first, end) of each constraint's leg unknowns
    # legs
    legs: int
    first_dof: int
    clamped_q: np.ndarray  # (N, 4) values of the clamped base unknowns
    density: float
    bending_rigidity: float
    damping: float
    internal_damping: float  # Kelvin-Voigt time c of the bending [s]
    filament_spacing: float
    penalty_lambda: float
    penalty_eta: float
    penalty_mu: float
    # components present in the scene
    has_gravity: bool
    gravity: float
    has_shear: bool
    has_tip_load: bool
    tip_force: np.ndarray  # (2,)
    has_rate_control: bool
    has_base_moment: bool
    reaction_on_body: bool  # the body takes -M0 |r'(0)|^2 of every base moment (physics/actuation.py)
    has_tip_contact: bool
    terrain: np.ndarray
    contact_epsilon: float
    contact_nu: float
    contact_friction_depth: float  # 0 = the thesis' friction step (physics/contact.py)
    has_springs: bool
    alpha: float
    alpha_length: float
    beta: float
    beta_length: float
    has_torsion: bool  # basal torsion springs between neighbouring legs (physics/torsion.py; not in the thesis)
    torsion_stiffness: float  # k [N m/rad]
    torsion_lag: float  # rest value phi of psi_i(0) - psi_{i+1}(0) [rad]
    body_mode: int
    body_mass: float
    body_inertia: float
    attachment_offsets: np.ndarray  # (N+2, 2) r_{B_i C}(0), Eq. 3.4
    fixed_attachments: np.ndarray  # (N+2, 2) attachment points of a clamped body
    has_body_contact: bool
    contact_point_offsets: np.ndarray  # (2, 2) P1, P2 relative to the centre of mass, Eq. 3.51
    # interface of the structured solver
    interface: np.ndarray  # leg-local indices of the interface unknowns (X(0), X'(0), Y(0), Y'(0)[, mu]) or empty
    interior: np.ndarray  # leg-local indices of the other free unknowns
    leg_band: int  # sub- and super-diagonals of the legs' interior Newton blocks, -1 = dense (scene.leg_band)
    # banded legs with one constraint over the whole leg (the global penalty): its lambda g (.)^T
    # terms are kept apart as a rank-one term, bordered by one extra interface unknown per
    # leg (interface[-1] = free_unknowns; see penalty_rank_one and leg_newton_blocks)
    rank_one_penalty: bool
    # sizes derived from the fields above (scene.build_scene). The kernels read them as
    # fields: every call of a function that takes the model increments and decrements the
    # reference count of each of its arrays, which costs more than a small helper's work.
    leg_unknowns: int  # 4n nodal unknowns of a leg
    free_unknowns: int  # a leg's unknowns from first_dof on
    body_unknowns: int  # 3 for a free body, else 0
    position_unknowns: int  # nq


class Inputs(NamedTuple):
    """Actuation held constant over an integration interval."""

    base_moment: np.ndarray  # (N,) given base moments M0_i [N m]
    rate_target: np.ndarray  # (N,) target basal rates of the P-law [rad/s] (thesis: -omega)
    rate_gain: np.ndarray  # (N,) P-law gains Kp_i [N m s] (0 = passive leg)
    shear_resultant: np.ndarray  # (N, E, Q) F(s) = -int_s^l f at the quadrature points


@njit(cache=True)
def state_sizes(model):
    """(free unknowns per leg, body unknowns, nq)."""
    return model.free_unknowns, model.body_unknowns, model.position_unknowns


@njit(cache=True)
def unpack_state(model, y):
    """Full leg arrays (N, 4n) of positions and velocities, and body pose and velocity."""
    m = model.leg_unknowns
    free, body, nq = model.free_unknowns, model.body_unknowns, model.position_unknowns
    q_legs = np.empty((model.legs, m))
    v_legs = np.zeros((model.legs, m))
    for k in range(model.legs):
        for d in range(model.first_dof):
            q_legs[k, d] = model.clamped_q[k, d]
        for d in range(model.first_dof, m):
            q_legs[k, d] = y[k * free + d - model.first_dof]
            v_legs[k, d] = y[nq + k * free + d - model.first_dof]
    body_q = np.zeros(3)
    body_v = np.zeros(3)
    if body == 3:
        for a in range(3):
            body_q[a] = y[model.legs * free + a]
            body_v[a] = y[nq + model.legs * free + a]
    return q_legs, v_legs, body_q, body_v


@njit(cache=True)
def attachment_point(free_body, attachment_offsets, fixed_attachments, body_q, i):
    """Attachment point B_{i+1} (i = 0..N+1) and d(point)/d theta (Eqs. 3.3-3.4), on a
    free body or a clamped one."""
    if free_body:
        return body_point(body_q, attachment_offsets[i, 0], attachment_offsets[i, 1])
    return fixed_attachments[i, 0], fixed_attachments[i, 1], 0.0, 0.0


class Evaluation(NamedTuple):
    """What :func:`evaluate` returns.

    ``leg_force`` is the complete force on the leg unknowns; ``leg_gradients`` the
    inextensibility gradients (the mass matrix is rho M + lambda sum g g^T); ``leg_mass``,
    ``leg_dq``, ``leg_dv`` are assembled only with the Jacobian (else (N, 1, 1)), and hold
    every leg term except the base actuation (:func:`base_actuation_jacobian`).
    ``interface_dq`` holds the derivatives of every spring term (including those on a
    leg's own base unknowns) and of the body's terms; ``body_dv`` the body's damping.
    With ``model.rank_one_penalty`` the leg matrices leave out the penalty's rank-one
    terms, and ``leg_gradient_rates`` holds H v of each leg's constraint (else (N, 0)).
    """

    leg_force: np.ndarray  # (N, m)
    leg_gradients: np.ndarray  # (N, C, m)
    leg_mass: np.ndarray  # (N, m, m)
    leg_dq: np.ndarray
    leg_dv: np.ndarray
    leg_gradient_rates: np.ndarray  # (N, m) or (N, 0)
    body_force: np.ndarray  # (3,)
    body_dv: np.ndarray  # (3, 3)
    interface_dq: BorderedBand  # over the interface unknowns, see interface_size
    tip_contact: np.ndarray  # (N,) bool
    body_contact: np.ndarray  # (2,) bool


@njit(cache=True)
def interface_size(model):
    """(unknowns per leg on the interface p, band unknowns N p, border = body unknowns)."""
    p = model.interface.shape[0]
    return p, model.legs * p, model.body_unknowns


@njit(cache=True)
def empty_interface(model, with_jacobian, dtype):
    p, n_band, border = interface_size(model)
    if not with_jacobian:
        return bordered_zeros(0, 0, 0, 0, dtype)
    # neighbouring legs couple through their base positions only: bandwidth 2p - 1
    half_band = max(0, 2 * p - 1)
    return bordered_zeros(n_band, border, half_band, half_band, dtype)


@njit(cache=True)
def evaluate(model, inputs, y, with_jacobian, contact_mode):  # noqa: C901 (one pass adds every term of every leg)
    """Generalised forces, mass matrices and (optionally) their derivatives (an
    :class:`Evaluation`).

    ``contact_mode`` (N + 2 int8: leg tips, then body corners P1, P2) is -1 to decide each
    contact from the state, or 0/1 to hold it off/on (see :func:`contact_gaps`).
    """
    m = model.leg_unknowns
    legs = model.legs
    q_legs, v_legs, body_q, body_v = unpack_state(model, y)
    leg_force = np.zeros((legs, m))
    leg_gradients = np.empty((legs, model.constraint_elements.shape[0] - 1, m))
    jm = m if with_jacobian else 1
    leg_mass = np.empty((legs, jm, jm))
    leg_dq = np.zeros((legs, jm, jm))
    leg_dv = np.zeros((legs, jm, jm))
    rank_one = with_jacobian and model.rank_one_penalty
    leg_gradient_rates = np.empty((legs, m if rank_one else 0))
    body = 3 if model.body_mode == BODY_FREE else 0
    body_force = np.zeros(3)
    body_dv = np.zeros((3, 3))
    interface_dq = empty_interface(model, with_jacobian, np.float64)
    tip_contact = np.zeros(legs, dtype=np.bool_)
    body_contact = np.zeros(2, dtype=np.bool_)
    tip = m - 4
    d_pos = np.empty((2, 2))
    d_vel = np.empty((2, 2))
    body_reaction = 0.0

    for k in range(legs):
        q = q_legs[k]
        v = v_legs[k]
        force = leg_force[k]
        mass = leg_mass[k]
        dq = leg_dq[k]
        dv = leg_dv[k]
        if with_jacobian:
            for i in range(m):
                for j in range(m):
                    mass[i, j] = model.density * model.leg_mass[i, j]
        add_bending(q, model.bending, model.bending_rigidity, force, dq, with_jacobian)
        if model.internal_damping != 0.0:
            add_internal_damping(
                q, v, model.x_dofs, model.y_dofs, model.qp_weight, model.dphi, model.ddphi,
                model.bending_rigidity, model.internal_damping, force, dq, dv, with_jacobian,
            )
        if model.damping != 0.0:
            add_viscous_damping(v, model.leg_mass, model.damping, force, dv, with_jacobian)
        if model.has_gravity:
            add_gravity(model.gravity_load, model.density, model.gravity, force)
        if model.has_shear:
            add_internal_shear(
                q, model.x_dofs, model.y_dofs, model.qp_weight, model.dphi, model.ddphi,
                inputs.shear_resultant[k], model.filament_spacing, force, dq, with_jacobian,
            )
        add_inextensibility_penalty(
            q, v, model.x_dofs, model.y_dofs, model.qp_weight, model.dphi, model.slope_element,
            model.constraint_elements, model.constraint_support, model.penalty_lambda, model.penalty_eta,
            model.penalty_mu, force, leg_gradients[k], mass, dq, dv, with_jacobian, rank_one, leg_gradient_rates[k],
        )
        if model.has_tip_load:
            add_tip_load(model.tip_force[0], model.tip_force[1], tip, force)
        # the base actuation's Jacobian is kept apart (base_actuation_jacobian): the
        # integrator refreshes it inside the Newton iteration
        moment = 0.0
        if model.has_base_moment:
            add_base_moment(q, inputs.base_moment[k], force, dq, False)
            moment += inputs.base_moment[k]
        if model.has_rate_control and inputs.rate_gain[k] != 0.0:
            moment += add_rate_controller(q, v, inputs.rate_target[k], inputs.rate_gain[k], force, dq, dv, False)
        body_reaction += base_moment_reaction(q, moment)
        if model.has_tip_contact:
            fx, fy, touching = tip_contact_force(
                q[tip], q[tip + 2], v[tip], v[tip + 2], model.terrain,
                model.contact_epsilon, model.contact_nu, model.contact_friction_depth, contact_mode[k], d_pos, d_vel,
            )
            tip_contact[k] = touching
            if touching:
                force[tip] += fx
                force[tip + 2] += fy
                if with_jacobian:
                    for a in range(2):
                        for b in range(2):
                            dq[tip + 2 * a, tip + 2 * b] += d_pos[a, b]
                            dv[tip + 2 * a, tip + 2 * b] += d_vel[a, b]

    if model.has_springs:
        add_basal_springs(model, q_legs, body_q, leg_force, body_force, interface_dq, with_jacobian)
    if model.has_torsion:
        add_basal_torsion(model, q_legs, leg_force, interface_dq, with_jacobian)

    if body == 3:
        add_body_inertial_terms(
            body_v, model.body_mass, model.damping, model.gravity if model.has_gravity else 0.0,
            body_force, body_dv, with_jacobian,
        )
        if model.reaction_on_body:
            body_force[2] += body_reaction
        if model.has_body_contact:
            for c in range(2):
                mode = contact_mode[legs + c]
                ox = model.contact_point_offsets[c, 0]
                oy = model.contact_point_offsets[c, 1]
                px, py, _, _ = body_point(body_q, ox, oy)
                fx, fy, touching = body_contact_force(px, py, model.terrain, model.contact_epsilon, mode, d_pos)
                body_contact[c] = touching
                if touching:
                    add_point_force_on_body(body_q, ox, oy, fx, fy, d_pos, body_force, interface_dq.corner, with_jacobian)

    return Evaluation(leg_force, leg_gradients, leg_mass, leg_dq, leg_dv, leg_gradient_rates, body_force, body_dv,
                      interface_dq, tip_contact, body_contact)


@njit(cache=True, inline="always")
def base_position_slot(per_leg, leg, axis):
    """Interface index of leg ``leg``'s X(0) (axis 0) or Y(0) (axis 1), ``per_leg``
    interface unknowns per leg. (Takes numbers, not the model: passing the model to a
    small function copies all its fields at every call.)"""
    return leg * per_leg + 2 * axis


@njit(cache=True)
def add_basal_springs(model, q_legs, body_q, leg_force, body_force, interface_dq, with_jacobian):
    """Alpha springs B_1 - leg_1 - ... - leg_N - B_{N+2} and beta springs leg_i - B_{i+1}
    (Eqs. 3.17-3.20); their reactions act on the body points (Eqs. 3.49-3.50).

    Every force lands on leg base unknowns X(0) = q[0], Y(0) = q[2] and on the body; the
    derivatives go to the interface system (:func:`base_position_slot`, the body in the border).
    """
    legs = model.legs
    free_body = model.body_mode == BODY_FREE
    offsets = model.attachment_offsets
    p = model.interface.shape[0]
    stiffness = np.empty((2, 2))
    n_springs = 2 * legs + 1
    for s in range(n_springs):
        if s <= legs:  # alpha springs: s = 0 .. N
            leg_a = s - 1
            leg_b = s if s < legs else -1
            attach = 0 if s == 0 else (legs + 1 if s == legs else -1)
            k_s = model.alpha
            rest = model.alpha_length
        else:  # beta springs: leg i to B_{i+1}
            leg_a = s - legs - 1
            leg_b = -1
            attach = leg_a + 1
            k_s = model.beta
            rest = model.beta_length
        if leg_a < 0:  # B_1 - leg_1: orient as leg_1 - B_1
            leg_a = leg_b
            leg_b = -1
        ax = q_legs[leg_a, 0]
        ay = q_legs[leg_a, 2]
        drx = dry = 0.0
        if leg_b >= 0:
            bx = q_legs[leg_b, 0]
            by = q_legs[leg_b, 2]
        else:
            bx, by, drx, dry = attachment_point(free_body, offsets, model.fixed_attachments, body_q, attach)
        fx, fy = spring_force(ax, ay, bx, by, k_s, rest, stiffness)
        leg_force[leg_a, 0] += fx
        leg_force[leg_a, 2] += fy
        if leg_b >= 0:
            leg_force[leg_b, 0] -= fx
            leg_force[leg_b, 2] -= fy
        elif free_body:
            # the reaction -F on the attachment point B has dF_B/dB = K as well
            add_point_force_on_body(
                body_q, offsets[attach, 0], offsets[attach, 1],
                -fx, -fy, stiffness, body_force, interface_dq.corner, with_jacobian,
            )
        if with_jacobian:
            # leg-leg terms sit in the band, leg-body terms in the border (written directly:
            # this runs for every entry of every spring)
            band, kl = interface_dq.band, interface_dq.kl
            for i in range(2):
                row_a = base_position_slot(p, leg_a, i)
                for j in range(2):
                    col_a = base_position_slot(p, leg_a, j)
                    band[row_a, col_a - row_a + kl] += stiffness[i, j]
                    if leg_b >= 0:
                        row_b = base_position_slot(p, leg_b, i)
                        col_b = base_position_slot(p, leg_b, j)
                        band[row_a, col_b - row_a + kl] -= stiffness[i, j]
                        band[row_b, col_a - row_b + kl] -= stiffness[i, j]
                        band[row_b, col_b - row_b + kl] += stiffness[i, j]
            if leg_b < 0 and free_body:
                # force on the leg depends on the body through the attachment point:
                # dF_leg/dq_b = -K dB/dq_b, and the reaction on the body: dQ/dp_leg = -(dB/dq_b)^T K
                for i in range(2):
                    row = base_position_slot(p, leg_a, i)
                    interface_dq.cols[row, 0] -= stiffness[i, 0]
                    interface_dq.cols[row, 1] -= stiffness[i, 1]
                    interface_dq.cols[row, 2] -= stiffness[i, 0] * drx + stiffness[i, 1] * dry
                    interface_dq.rows[0, row] -= stiffness[0, i]
                    interface_dq.rows[1, row] -= stiffness[1, i]
                    interface_dq.rows[2, row] -= drx * stiffness[0, i] + dry * stiffness[1, i]


@njit(cache=True)
def add_basal_torsion(model, q_legs, leg_force, interface_dq, with_jacobian):
    """Torsion springs between the basal angles of legs i and i + 1 (physics/torsion.py).

    The forces land on the base slopes X'(0), Y'(0) of both legs; the derivatives go to the
    interface band, which neighbouring legs' base unknowns share.
    """
    p = model.interface.shape[0]
    sx, sy = BASE_SLOPES
    force = np.empty(4)
    stiffness = np.empty((4, 4))
    band, kl = interface_dq.band, interface_dq.kl
    for k in range(model.legs - 1):
        force[:] = 0.0
        stiffness[:, :] = 0.0
        torsion_spring(q_legs[k, sx], q_legs[k, sy], q_legs[k + 1, sx], q_legs[k + 1, sy], model.torsion_stiffness,
                       model.torsion_lag, force, stiffness, with_jacobian)
        leg_force[k, sx] += force[0]
        leg_force[k, sy] += force[1]
        leg_force[k + 1, sx] += force[2]
        leg_force[k + 1, sy] += force[3]
        if with_jacobian:
            slots = (k * p + sx, k * p + sy, (k + 1) * p + sx, (k + 1) * p + sy)
            for i in range(4):
                for j in range(4):
                    band[slots[i], slots[j] - slots[i] + kl] += stiffness[i, j]


@njit(cache=True)
def leg_accelerations(model, leg_force, leg_gradients):
    """Solve (rho M + lambda G G^T) a = F on each leg's free unknowns (see
    :func:`woodbury_accelerations`, :func:`banded_accelerations` and
    :func:`rank_one_accelerations`)."""
    if model.rank_one_penalty:
        return rank_one_accelerations(model, leg_force, leg_gradients)
    if model.leg_band >= 0:
        return banded_accelerations(model, leg_force, leg_gradients)
    return woodbury_accelerations(model, leg_force, leg_gradients)


@njit(cache=True)
def rank_one_accelerations(model, leg_force, leg_gradients):
    """Banded legs with one constraint over the whole leg (``model.rank_one_penalty``):
    (rho M + lambda g g^T) a = F by Sherman-Morrison on the constant band LDL^T of rho M
    (``model.free_mass_ldl``), a = u - z lambda (g.u) / (1 + lambda g.z) with u = (rho M)^-1 F,
    z = (rho M)^-1 g: the same formula as :func:`woodbury_accelerations` at C = 1, in O(n)."""
    m = model.leg_unknowns
    f0 = model.first_dof
    free = model.free_unknowns
    band = model.leg_band
    acceleration = np.zeros((model.legs, m))
    z = np.empty(free)
    for k in range(model.legs):
        g = leg_gradients[k, 0, f0:]
        u = acceleration[k, f0:]
        u[:] = leg_force[k, f0:]
        band_ldl_solve(model.free_mass_ldl, band, u)
        z[:] = g
        band_ldl_solve(model.free_mass_ldl, band, z)
        gu = 0.0
        gz = 0.0
        for i in range(free):
            gu += g[i] * u[i]
            gz += g[i] * z[i]
        beta = model.penalty_lambda * gu / (1.0 + model.penalty_lambda * gz)
        for i in range(free):
            u[i] -= beta * z[i]
    return acceleration


@njit(cache=True)
def banded_accelerations(model, leg_force, leg_gradients):
    """Legs factored in band storage (``model.leg_band`` >= 0, the local penalty): each
    lambda g_c g_c^T lies within its element, so the whole (symmetric positive definite) mass
    matrix is banded and one band LDL^T per leg, O(n), solves it (the Woodbury form costs
    O(n^2) for the dense (rho M)^-1 and O(n^3) for its C x C system at C = n - 1
    constraints). A pivot that is not positive (a non-finite state) gives NaN accelerations,
    which the integrator's Newton iteration treats as a failure (it then tries a smaller step)."""
    m = model.leg_unknowns
    f0 = model.first_dof
    free = model.free_unknowns
    band = model.leg_band
    acceleration = np.zeros((model.legs, m))
    lower = np.empty((free, band + 1))
    for k in range(model.legs):
        lower[:, :] = 0.0
        for i in range(free):
            for j in range(max(0, i - band), i + 1):
                lower[i, band + j - i] = model.density * model.leg_mass[f0 + i, f0 + j]
        for c in range(leg_gradients.shape[1]):
            g = leg_gradients[k, c]
            first = max(model.constraint_support[c, 0] - f0, 0)
            end = max(model.constraint_support[c, 1] - f0, 0)
            for i in range(first, end):
                for j in range(first, i + 1):
                    lower[i, band + j - i] += model.penalty_lambda * g[f0 + i] * g[f0 + j]
        a = acceleration[k, f0:]
        if not band_ldl_factor(lower, band):
            a[:] = np.nan
            continue
        a[:] = leg_force[k, f0:]
        band_ldl_solve(lower, band, a)
    return acceleration


@njit(cache=True)
def woodbury_accelerations(model, leg_force, leg_gradients):
    """Solve (rho M + lambda G G^T) a = F on each leg's free unknowns by the Woodbury
    identity with the precomputed (rho M)^-1: O(C m^2) per leg instead of an LU.
    Returns full (N, 4n) accelerations (zero on clamped unknowns).

    (rho M)^-1 is stored column-major and its products are formed column by column: each
    entry is summed in the same order as in a row-by-row dot product (the same result to the
    bit), without a chain of dependent additions, and both products share one pass. Sums
    with a gradient g_c run over its support only (``model.constraint_support``: one
    element's unknowns in the local mode), which skips exact zeros and keeps the bits."""
    m = model.leg_unknowns
    f0 = model.first_dof
    free = model.free_unknowns
    constraints = leg_gradients.shape[1]
    inverse = model.free_mass_inverse
    acceleration = np.zeros((model.legs, m))
    u = np.empty(free)
    w = np.empty((constraints, free))
    small = np.empty((constraints, constraints))
    pivots = np.empty(constraints, dtype=np.int64)
    rhs_small = np.empty(constraints)
    support = np.empty((constraints, 2), dtype=np.int64)  # [first, end) in free indices
    for c in range(constraints):
        support[c, 0] = max(model.constraint_support[c, 0] - f0, 0)
        support[c, 1] = max(model.constraint_support[c, 1] - f0, 0)
    for k in range(model.legs):
        g = leg_gradients[k]
        u[:] = 0.0
        w[:, :] = 0.0
        for j in range(free):
            force_j = leg_force[k, f0 + j]
            for i in range(free):
                u[i] += inverse[i, j] * force_j
            for c in range(constraints):
                if support[c, 0] <= j < support[c, 1]:
                    gradient_j = g[c, f0 + j]
                    for i in range(free):
                        w[c, i] += inverse[i, j] * gradient_j
        # (I / lambda + G^T A^-1 G) beta = G^T A^-1 F
        for c in range(constraints):
            acc = 0.0
            for i in range(support[c, 0], support[c, 1]):
                acc += g[c, f0 + i] * u[i]
            rhs_small[c] = acc
            for d in range(constraints):
                acc = 0.0
                for i in range(support[c, 0], support[c, 1]):
                    acc += g[c, f0 + i] * w[d, i]
                small[c, d] = acc
            small[c, c] += 1.0 / model.penalty_lambda
        lu_factor(small, pivots)
        lu_solve(small, pivots, rhs_small)
        for i in range(free):
            acc = u[i]
            for c in range(constraints):
                acc -= w[c, i] * rhs_small[c]
            acceleration[k, f0 + i] = acc
    return acceleration


@njit(cache=True)
def body_inertia(mass, inertia, a):
    """Entry a of the body's diagonal mass matrix (m, m, I)."""
    return inertia if a == 2 else mass


@njit(cache=True)
def free_contacts(model):
    """Contact mode array meaning 'decide every contact from the state'."""
    return np.full(model.legs + 2, -1, dtype=np.int8)


@njit(cache=True)
def rhs(model, inputs, y):
    """y' = (qdot, M(q)^-1 F(q, qdot)) for the state layout of this module."""
    return rhs_in_mode(model, inputs, y, free_contacts(model))


@njit(cache=True)
def rhs_in_mode(model, inputs, y, contact_mode):
    """:func:`rhs` with the contact set held as given by ``contact_mode``."""
    free, body, nq = model.free_unknowns, model.body_unknowns, model.position_unknowns
    f0 = model.first_dof
    evaluation = evaluate(model, inputs, y, False, contact_mode)
    acceleration = leg_accelerations(model, evaluation.leg_force, evaluation.leg_gradients)
    out = np.empty(2 * nq)
    out[:nq] = y[nq:]
    for k in range(model.legs):
        for i in range(free):
            out[nq + k * free + i] = acceleration[k, f0 + i]
    if body == 3:
        for a in range(3):
            out[nq + model.legs * free + a] = evaluation.body_force[a] / body_inertia(model.body_mass, model.body_inertia, a)
    return out


class BaseActuationJacobian(NamedTuple):
    """Derivatives of the base moments and the P-law over each leg's base slopes
    (X'(0), Y'(0)) (Eqs. 3.21, 3.25): on the slopes' own equations, and on the body's
    rotation through the reaction -M0 |r'(0)|^2 (zero without ``reaction_on_body``)."""

    dq: np.ndarray  # (N, 2, 2) dF_slopes / d slopes
    dv: np.ndarray  # (N, 2, 2) dF_slopes / d slope rates
    reaction_dq: np.ndarray  # (N, 2) dF_theta / d slopes
    reaction_dv: np.ndarray  # (N, 2) dF_theta / d slope rates


class PenaltyRankOne(NamedTuple):
    """The global penalty's Jacobian terms lambda g (.)^T on banded legs
    (``model.rank_one_penalty``; Eq. 3.42, see physics/inextensibility.py): the leg blocks of
    :class:`NewtonBlocks` are M_band + g mass^T, D_band + g dv^T, K_band + g stiffness^T.
    Each (N, mf) on the free unknowns, or (N, 0) without the rank-one mode."""

    left: np.ndarray  # g
    mass: np.ndarray  # lambda g
    dv: np.ndarray  # -lambda (2 H v + 2 eta mu g)
    stiffness: np.ndarray  # -lambda (2 eta mu H v + eta^2 g + H a)


class NewtonBlocks(NamedTuple):
    """The Jacobian of the explicit ODE in the form the structured solver uses.

    The ODE Jacobian is [[0, I], [M^-1 K, M^-1 D]] with ``K = dF/dq - d(M a)/dq`` (the
    stiffness) and ``D = dF/dv``; here M, D, K are split into dense leg blocks on each
    leg's free unknowns, the interface terms (springs, body), and the base actuation on the
    base slopes X'(0), Y'(0) (the P-law and base moments), which :func:`refresh_factor`
    re-evaluates inside the Newton iteration.
    """

    leg_mass: np.ndarray  # (N, mf, mf)
    leg_dv: np.ndarray
    leg_stiffness: np.ndarray
    body_dv: np.ndarray  # (b, b), b = body unknowns
    interface_stiffness: BorderedBand
    base: BaseActuationJacobian
    penalty: PenaltyRankOne


@njit(cache=True)
def newton_blocks(model, inputs, y, contact_mode):
    """:class:`NewtonBlocks` at the state y."""
    f0 = model.first_dof
    evaluation = evaluate(model, inputs, y, True, contact_mode)
    leg_dq = evaluation.leg_dq
    acceleration = leg_accelerations(model, evaluation.leg_force, evaluation.leg_gradients)
    hessian_accelerations = np.empty_like(evaluation.leg_gradient_rates)
    for k in range(model.legs):
        subtract_mass_derivative(
            acceleration[k], evaluation.leg_gradients[k], model.x_dofs, model.y_dofs, model.qp_weight, model.dphi,
            model.slope_element, model.constraint_elements, model.constraint_support, model.penalty_lambda, leg_dq[k],
            model.rank_one_penalty, hessian_accelerations[k],
        )
    border = model.body_unknowns
    return NewtonBlocks(
        np.ascontiguousarray(evaluation.leg_mass[:, f0:, f0:]),
        np.ascontiguousarray(evaluation.leg_dv[:, f0:, f0:]),
        np.ascontiguousarray(leg_dq[:, f0:, f0:]),
        np.ascontiguousarray(evaluation.body_dv[:border, :border]),
        evaluation.interface_dq,
        base_actuation_jacobian(model, inputs, y),
        penalty_rank_one(model, evaluation.leg_gradients, evaluation.leg_gradient_rates, hessian_accelerations),
    )


@njit(cache=True)
def penalty_rank_one(model, leg_gradients, gradient_rates, hessian_accelerations):
    """:class:`PenaltyRankOne` from the constraint's g, H v and H a of each leg (the terms
    physics/inextensibility.py leaves out with ``rank_one_apart``)."""
    legs, f0 = model.legs, model.first_dof
    width = model.free_unknowns if model.rank_one_penalty else 0
    left = np.empty((legs, width))
    mass = np.empty((legs, width))
    dv = np.empty((legs, width))
    stiffness = np.empty((legs, width))
    lam, eta, mu = model.penalty_lambda, model.penalty_eta, model.penalty_mu
    for k in range(legs):
        for i in range(width):
            g = leg_gradients[k, 0, f0 + i]
            hv = gradient_rates[k, f0 + i]
            left[k, i] = g
            mass[k, i] = lam * g
            dv[k, i] = -lam * (2.0 * hv + 2.0 * eta * mu * g)
            stiffness[k, i] = -lam * (2.0 * eta * mu * hv + eta * eta * g + hessian_accelerations[k, f0 + i])
    return PenaltyRankOne(left, mass, dv, stiffness)


@njit(cache=True)
def has_reaction_jacobian(model):
    return model.reaction_on_body and model.body_mode == BODY_FREE and (model.has_base_moment or model.has_rate_control)


@njit(cache=True)
def base_actuation_jacobian(model, inputs, y):
    """:class:`BaseActuationJacobian` at the state y. Zero for a clamped base."""
    legs = model.legs
    dq = np.zeros((legs, 2, 2))
    dv = np.zeros((legs, 2, 2))
    reaction_dq = np.zeros((legs, 2))
    reaction_dv = np.zeros((legs, 2))
    if model.first_dof != 0 or not (model.has_base_moment or model.has_rate_control):
        return BaseActuationJacobian(dq, dv, reaction_dq, reaction_dv)
    free, nq = model.free_unknowns, model.position_unknowns
    reaction = has_reaction_jacobian(model)
    force = np.zeros(4)
    local_dq = np.zeros((4, 4))
    local_dv = np.zeros((4, 4))
    for k in range(legs):
        # the kernels read only the base node's unknowns: views, no copies
        q = y[k * free:k * free + 4]
        v = y[nq + k * free:nq + k * free + 4]
        local_dq[:, :] = 0.0
        local_dv[:, :] = 0.0
        if model.has_base_moment:
            add_base_moment(q, inputs.base_moment[k], force, local_dq, True)
        if model.has_rate_control and inputs.rate_gain[k] != 0.0:
            add_rate_controller(q, v, inputs.rate_target[k], inputs.rate_gain[k], force, local_dq, local_dv, True)
        for a in range(2):
            for b in range(2):
                dq[k, a, b] = local_dq[BASE_SLOPES[a], BASE_SLOPES[b]]
                dv[k, a, b] = local_dv[BASE_SLOPES[a], BASE_SLOPES[b]]
        if reaction:
            # F_theta = -M0 r2 with r2 = X'(0)^2 + Y'(0)^2 (base_moment_reaction)
            moment = inputs.base_moment[k] if model.has_base_moment else 0.0
            r2 = q[1] * q[1] + q[3] * q[3]
            gain = inputs.rate_gain[k] if model.has_rate_control else 0.0
            if gain != 0.0:
                # the P-law's M0 = Kp (target - psidot): dM0 = -Kp dpsidot
                moment += gain * (inputs.rate_target[k] - basal_angle_rate(q, v))
                d_xs, d_ys, d_xs_dot, d_ys_dot = basal_rate_gradient(q, v)
                reaction_dq[k, 0] = gain * d_xs * r2
                reaction_dq[k, 1] = gain * d_ys * r2
                reaction_dv[k, 0] = gain * d_xs_dot * r2
                reaction_dv[k, 1] = gain * d_ys_dot * r2
            reaction_dq[k, 0] -= 2.0 * moment * q[1]
            reaction_dq[k, 1] -= 2.0 * moment * q[3]
    return BaseActuationJacobian(dq, dv, reaction_dq, reaction_dv)


class NewtonFactor(NamedTuple):
    """A factorization of E(c) = c^2 M - c D - K (see :func:`newton_factor`)."""

    e_legs: np.ndarray  # (N, mf, mf) leg blocks of E(c)
    legs: LegElimination
    interface_without_actuation: BorderedBand  # interface Schur complement before the base actuation
    interface: BorderedFactor
    base: BaseActuationJacobian  # the base actuation used in this factor (newton_solve needs its D)
    ok: bool


@njit(cache=True)
def leg_newton_blocks(blocks, c, band, rank_one, penalty_lambda):
    """c^2 M - c D - K of every leg, in one pass (no temporaries); with ``band`` >= 0 (the
    model's leg_band: M, D, K are zero outside it) only the band is formed.

    With ``rank_one`` (``model.rank_one_penalty``) the blocks are E_band + g w^T with
    w = c^2 mass - c dv - stiffness (:class:`PenaltyRankOne`), and each is returned bordered
    by one unknown mu = w.x / lambda, [[E_band, lambda g], [w^T / lambda, -1]] (size mf + 1):
    eliminating the banded interior then leaves a Schur complement without the rank-one
    term's large entries, where folding g w^T into the block would make it cancel them."""
    legs, m, _ = blocks.leg_mass.shape
    size = m + 1 if rank_one else m
    e_legs = np.full((legs, size, size), 0.0 * c)  # real or complex like c
    c2 = c * c
    reach = m if band < 0 else band
    for k in range(legs):
        for i in range(m):
            # rows as views from the band's first column: loops over indices >= 0 vectorise
            lo, hi = max(0, i - reach), min(m, i + reach + 1)
            e_row, mass_row = e_legs[k, i, lo:hi], blocks.leg_mass[k, i, lo:hi]
            dv_row, stiffness_row = blocks.leg_dv[k, i, lo:hi], blocks.leg_stiffness[k, i, lo:hi]
            for j in range(hi - lo):
                e_row[j] = c2 * mass_row[j] - c * dv_row[j] - stiffness_row[j]
        if rank_one:
            terms = blocks.penalty
            scale = 1.0 / penalty_lambda
            for i in range(m):
                e_legs[k, i, m] = penalty_lambda * terms.left[k, i]
                e_legs[k, m, i] = scale * (c2 * terms.mass[k, i] - c * terms.dv[k, i] - terms.stiffness[k, i])
            e_legs[k, m, m] = -1.0
    return e_legs


@njit(cache=True)
def newton_factor(model, blocks, c):
    """Factor E(c) = c^2 M - c D - K, the Newton matrix (c I - J) of the first-order
    system reduced to the positions (multiplied by M): each leg's interior by its own LU,
    then the banded-plus-border interface system (:mod:`cilia_gym.linalg`)."""
    e_legs = leg_newton_blocks(blocks, c, model.leg_band, model.rank_one_penalty, model.penalty_lambda)
    legs = eliminate_interiors(e_legs, model.interface, model.interior, model.leg_band)
    stiffness = blocks.interface_stiffness
    interface = BorderedBand(-(0.0 * c + stiffness.band), -(0.0 * c + stiffness.cols), -(0.0 * c + stiffness.rows),
                             -(0.0 * c + stiffness.corner), stiffness.kl, stiffness.ku)
    add_leg_schur(interface, legs)
    if interface.corner.shape[0] > 0:
        for a in range(3):
            interface.corner[a, a] += c * c * body_inertia(model.body_mass, model.body_inertia, a)
            for b in range(3):
                interface.corner[a, b] -= c * blocks.body_dv[a, b]
    return factor_interface(model, e_legs, legs, interface, c, blocks.base)


@njit(cache=True)
def factor_interface(model, e_legs, legs, interface_without_actuation, c, base):
    """Add the base actuation's -c D - K (a :class:`BaseActuationJacobian`) on the base
    slopes and the body's rotation, and factor the interface."""
    matrix = interface_without_actuation
    if model.has_base_moment or model.has_rate_control:
        reaction = has_reaction_jacobian(model)
        rows = matrix.rows.copy() if reaction else matrix.rows
        matrix = BorderedBand(matrix.band.copy(), matrix.cols, rows, matrix.corner, matrix.kl, matrix.ku)
        p = model.interface.shape[0]
        for k in range(model.legs):
            for b in range(2):
                col = k * p + BASE_SLOPES[b]
                for a in range(2):
                    row = k * p + BASE_SLOPES[a]
                    matrix.band[row, col - row + matrix.kl] -= c * base.dv[k, a, b] + base.dq[k, a, b]
                if reaction:
                    rows[2, col] -= c * base.reaction_dv[k, b] + base.reaction_dq[k, b]
    factor = bordered_factor(matrix)
    return NewtonFactor(e_legs, legs, interface_without_actuation, factor, base, legs.ok and factor.ok)


@njit(cache=True)
def refresh_factor(model, inputs, factor, c, y):
    """The factor with the base actuation's Jacobian re-evaluated at the state y: a
    refactorization of the interface system only (O(N)), the legs' eliminations reused.

    The P-law's stiff direction (Kp on the base slopes) turns with the leg, and a Jacobian
    frozen at the start of the step makes the simplified Newton iteration converge slowly or
    not at all (thesis Eq. 3.21); the integrator calls this at every Newton iterate."""
    if not model.has_rate_control:
        return factor
    base = base_actuation_jacobian(model, inputs, y)
    return factor_interface(model, factor.e_legs, factor.legs, factor.interface_without_actuation, c, base)


@njit(cache=True)
def add_penalty_rank_one_rhs(terms, k, c, b_q, b_v, rhs_leg):
    """rhs_leg += g (mass.(b_v + c b_q) - dv.b_q): leg k's share of the rank-one penalty
    (:class:`PenaltyRankOne`) in M (b_v + c b_q) - D b_q."""
    acc = 0.0 * c
    for j in range(b_q.shape[0]):
        acc += terms.mass[k, j] * (b_v[j] + c * b_q[j]) - terms.dv[k, j] * b_q[j]
    for i in range(b_q.shape[0]):
        rhs_leg[i] += terms.left[k, i] * acc


@njit(cache=True)
def newton_solve(model, blocks, factor, c, b):
    """Solve (c I - J) x = b for the first-order system, b = [b_q, b_v] (state layout).

    With J = [[0, I], [A_q, A_v]]: E(c) x_q = M (b_v + c b_q) - D b_q, x_v = c x_q - b_q.
    """
    free, body, nq = model.free_unknowns, model.body_unknowns, model.position_unknowns
    legs = model.legs
    p, n_band, _ = interface_size(model)
    dtype = factor.e_legs.dtype
    rhs_legs = np.zeros((legs, factor.e_legs.shape[1]), dtype=dtype)  # + mu with the rank-one penalty
    rhs_interface = np.zeros(n_band + body, dtype=dtype)
    reach = free if model.leg_band < 0 else model.leg_band  # M and D are zero outside the legs' band
    for k in range(legs):
        o = k * free
        # M (b_v + c b_q) - D b_q column by column: each entry summed in the order of a
        # row-by-row dot product, without its chain of dependent additions
        for j in range(free):
            velocity_part = b[nq + o + j] + c * b[o + j]
            position_part = b[o + j]
            lo, hi = max(0, j - reach), min(free, j + reach + 1)  # views from lo: see leg_newton_blocks
            rhs_part, mass_col, dv_col = rhs_legs[k, lo:hi], blocks.leg_mass[k, lo:hi, j], blocks.leg_dv[k, lo:hi, j]
            for i in range(hi - lo):
                rhs_part[i] += mass_col[i] * velocity_part - dv_col[i] * position_part
        if model.rank_one_penalty:
            add_penalty_rank_one_rhs(blocks.penalty, k, c, b[o:o + free], b[nq + o:nq + o + free], rhs_legs[k])
        if model.has_rate_control:
            for a in range(2):
                for d in range(2):
                    rhs_legs[k, BASE_SLOPES[a]] -= factor.base.dv[k, a, d] * b[o + BASE_SLOPES[d]]
        for j in range(p):
            rhs_interface[k * p + j] = rhs_legs[k, model.interface[j]]
    if body == 3:
        o = legs * free
        for a in range(3):
            acc = body_inertia(model.body_mass, model.body_inertia, a) * (b[nq + o + a] + c * b[o + a])
            for j in range(3):
                acc -= blocks.body_dv[a, j] * b[o + j]
            rhs_interface[n_band + a] = acc
        if has_reaction_jacobian(model):
            for k in range(legs):
                for d in range(2):
                    rhs_interface[n_band + 2] -= factor.base.reaction_dv[k, d] * b[k * free + BASE_SLOPES[d]]
    structured_solve(factor.e_legs, model.interface, model.interior, factor.legs, factor.interface,
                     rhs_legs, rhs_interface)
    x = np.empty(2 * nq, dtype=dtype)
    for k in range(legs):
        for i in range(free):
            x[k * free + i] = rhs_legs[k, i]
    if body == 3:
        for a in range(3):
            x[legs * free + a] = rhs_interface[n_band + a]
    for i in range(nq):
        x[nq + i] = c * x[i] - b[i]
    return x


@njit(cache=True)
def dense_jacobian(model, inputs, y):  # noqa: C901 (assembles every block of NewtonBlocks)
    """Full Jacobian of y' = rhs(y) as a dense matrix (for scipy's solvers and tests).

    M^-1 is applied column by column with the same Woodbury solve as :func:`rhs`: the
    penalty mass makes cond(M) ~ 1e10, and a dense solve would not agree with rhs to
    round-off."""
    free, body, nq = state_sizes(model)
    contact_mode = free_contacts(model)
    blocks = newton_blocks(model, inputs, y, contact_mode)
    leg_gradients = evaluate(model, inputs, y, False, contact_mode).leg_gradients
    legs = model.legs
    p, n_band, _ = interface_size(model)
    d_q = np.zeros((nq, nq))
    d_v = np.zeros((nq, nq))
    index = np.empty(n_band + body, dtype=np.int64)
    for k in range(legs):
        o = k * free
        d_q[o:o + free, o:o + free] = blocks.leg_stiffness[k]
        d_v[o:o + free, o:o + free] = blocks.leg_dv[k]
        if model.rank_one_penalty:
            terms = blocks.penalty
            d_q[o:o + free, o:o + free] += np.outer(terms.left[k], terms.stiffness[k])
            d_v[o:o + free, o:o + free] += np.outer(terms.left[k], terms.dv[k])
        for a in range(2):
            for b in range(2):
                if model.first_dof == 0:
                    d_q[o + BASE_SLOPES[a], o + BASE_SLOPES[b]] += blocks.base.dq[k, a, b]
                    d_v[o + BASE_SLOPES[a], o + BASE_SLOPES[b]] += blocks.base.dv[k, a, b]
        if body == 3:
            for b in range(2):
                d_q[legs * free + 2, o + BASE_SLOPES[b]] += blocks.base.reaction_dq[k, b]
                d_v[legs * free + 2, o + BASE_SLOPES[b]] += blocks.base.reaction_dv[k, b]
        for j in range(p):  # -1: the rank-one penalty's mu, not a state unknown
            index[k * p + j] = o + model.interface[j] if model.interface[j] < free else -1
    for a in range(body):
        index[n_band + a] = legs * free + a
    interface_stiffness = bordered_to_dense(blocks.interface_stiffness)
    for i in range(index.shape[0]):
        for j in range(index.shape[0]):
            if index[i] >= 0 and index[j] >= 0:
                d_q[index[i], index[j]] += interface_stiffness[i, j]
    for a in range(body):
        for b in range(body):
            d_v[index[n_band + a], index[n_band + b]] += blocks.body_dv[a, b]
    jac = np.zeros((2 * nq, 2 * nq))
    for i in range(nq):
        jac[i, nq + i] = 1.0
    f0 = model.first_dof
    column_force = np.zeros((legs, model.leg_unknowns))
    for half in range(2):
        source = d_q if half == 0 else d_v
        for col in range(nq):
            for k in range(legs):
                for i in range(free):
                    column_force[k, f0 + i] = source[k * free + i, col]
            acceleration = leg_accelerations(model, column_force, leg_gradients)
            for k in range(legs):
                for i in range(free):
                    jac[nq + k * free + i, half * nq + col] = acceleration[k, f0 + i]
            for a in range(body):
                row = legs * free + a
                jac[nq + row, half * nq + col] = source[row, col] / body_inertia(model.body_mass, model.body_inertia, a)
    return jac


@njit(cache=True)
def contact_gaps(model, y):
    """Signed depth of every contact candidate (N leg tips, then P1, P2): >= 0 means in
    contact (Eqs. 3.22, 3.52). The integrator holds the contact set fixed within a step and
    locates sign changes of these gaps (events) on the dense output.

    Deviation from Eq. 3.52: a body corner touches whenever it is below the terrain; the
    thesis' extra condition (P1 only for theta <= 0, P2 only for theta >= 0) is dropped.
    On the flat terrain the lower corner is the one that penetrates anyway, and the
    condition made the contact set jump at theta = 0: a body lying flat switched P1/P2 at
    every step (benchmarks/results/stability.md)."""
    gaps = np.full(model.legs + 2, -1.0)
    if not model.has_tip_contact:
        return gaps
    free = model.free_unknowns
    tip = model.leg_unknowns - 4 - model.first_dof
    for k in range(model.legs):
        depth, _, _ = penetration(y[k * free + tip], y[k * free + tip + 2], model.terrain)
        gaps[k] = depth
    if model.has_body_contact:
        body_q = y[model.legs * free:model.legs * free + 3]
        for c in range(2):
            px, py, _, _ = body_point(body_q, model.contact_point_offsets[c, 0], model.contact_point_offsets[c, 1])
            depth, _, _ = penetration(px, py, model.terrain)
            gaps[model.legs + c] = depth
    return gaps


@njit(cache=True)
def contact_flags(model, y):
    """In-contact flags (int8) of the leg tips (N) and body corners P1, P2 (2)."""
    gaps = contact_gaps(model, y)
    flags = np.zeros(gaps.shape[0], dtype=np.int8)
    for i in range(gaps.shape[0]):
        flags[i] = gaps[i] >= 0.0
    return flags


register_system(Model, rhs=rhs_in_mode, jacobian=newton_blocks, factor=newton_factor, refresh=refresh_factor,
                solve=newton_solve, gaps=contact_gaps, modes=contact_flags)


@njit(cache=True, nogil=True)
def integrate_robot_into(model, inputs, t, y, t_end, t_out, options, h_abs, progress, y_end, outputs, counts):
    """:func:`cilia_gym.radau.integrate` on the robot's equations, for :func:`integrate_robot`:
    the end state into ``y_end``, the outputs into ``outputs``, the RadauStats into
    ``counts`` ((STATS_FIELDS,) int64, added); returns (status, t, h_abs, filled)."""
    result = integrate(model, inputs, t, y, t_end, t_out, options, h_abs, progress)
    y_end[:] = result.y
    outputs[:, :] = result.outputs
    for i in range(len(result.stats)):
        counts[i] += result.stats[i]
    return result.status, result.t, result.h_abs, result.filled


def integrate_robot(model, inputs, t, y, t_end, t_out, options, h_abs, progress) -> RadauResult:
    """:func:`cilia_gym.radau.integrate` on the robot's equations, called from Python (a
    kernel calls ``integrate`` itself).

    The kernel writes its arrays into arrays made here and returns scalars only: numba boxes
    a NamedTuple or an array that a kernel returns with calls into Python code, and a
    Python signal handler runs at the first Python code after its signal. A Ctrl-C during a
    long kernel then raised its ``KeyboardInterrupt`` inside numba's boxing, which went on
    with a NULL object: a segmentation fault (a NamedTuple) or a ``SystemError`` (an array;
    numba 0.68). Boxing numbers runs no Python code, so the interrupt now lands after the
    call, with the caller's state as it was before it."""
    y_end = np.empty_like(y)
    outputs = np.empty((len(t_out), y.shape[0]))
    counts = np.zeros(len(RadauStats._fields), dtype=np.int64)
    status, t_reached, h_next, filled = integrate_robot_into(model, inputs, t, y, t_end, t_out, options, h_abs,
                                                             progress, y_end, outputs, counts)
    return RadauResult(status, t_reached, y_end, h_next, outputs, filled, RadauStats(*counts.tolist()))
