"""Compose a scene from its config: geometry, components, initial state (thesis Ch. 3-4).

Only what the config contains is built: a clamped leg base drops the four base unknowns
and the springs, ``body.mode: none`` drops the body, ``terrain.enabled: false`` drops all
contact, ``gravity.g: 0`` drops the weight, ``shear.enabled: false`` the internal shear,
``controller.mode: none`` the P-law.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import ConfigError, SceneConfig, load_config
from .fem import ELEMENT_BAND, HermiteMesh, build_mesh, hermite_shape
from .linalg import band_ldl_factor
from .physics.inextensibility import constraint_supports, local_stretch
from .system import BODY_CLAMPED, BODY_FREE, BODY_NONE, Inputs, Model, rhs, state_sizes, unpack_state

BODY_MODES = {"none": BODY_NONE, "clamped": BODY_CLAMPED, "free": BODY_FREE}


@dataclass(frozen=True)
class BodyGeometry:
    """U-shaped body of Eqs. 3.1-3.4, 3.45, 3.51 (Fig. 3.3)."""

    length: float  # tau_L, Eq. 3.1a
    breadth: float  # tau_B, Eq. 3.1b
    area: float  # Pi_A, Eq. 3.1c
    centre_of_mass: tuple[float, float]  # (X_body(0), Y_body(0)), Eq. 3.2
    inertia: float  # Eq. 3.45
    attachment_offsets: np.ndarray  # (N+2, 2) r_{B_i C}(0), Eq. 3.4
    contact_point_offsets: np.ndarray  # (2, 2) P1, P2 in body coordinates, Eq. 3.51


def body_geometry(config: SceneConfig) -> BodyGeometry:
    legs = config.robot.legs
    la, lb = config.springs.alpha_length, config.springs.beta_length
    thickness, clearance = config.body.thickness, config.body.clearance
    length = 2 * thickness + (legs + 1) * la
    breadth = thickness + lb + clearance
    area = length * thickness + 2 * (breadth - thickness) * thickness
    # Eq. 3.2a. The transcribed code line for xcom has (-Lb - tns)/2 in place of
    # (-Lb - tns/2); the equation (and the stated -0.9112) is the area-weighted centroid.
    x_com = ((-lb - thickness / 2) * length * thickness + 2 * ((-lb + clearance) / 2) * (breadth - thickness) * thickness) / area
    inertia = config.body.mass / 12 * ((length**2 + breadth**2) - ((length - 2 * thickness) ** 2 + (breadth - thickness) ** 2))
    half = (legs + 1) / 2 * la
    offsets = np.zeros((legs + 2, 2))
    offsets[0] = (-x_com, -half)
    for i in range(2, legs + 2):
        offsets[i - 1] = (-x_com - lb, -((legs + 1) / 2 - (i - 1)) * la)
    offsets[legs + 1] = (-x_com, half)
    contact = np.array([[abs(x_com) + clearance, half + thickness], [abs(x_com) + clearance, -half - thickness]])
    return BodyGeometry(length, breadth, area, (x_com, 0.0), inertia, offsets, contact)


# Eq. 4.1: basal tangent angles (psi = atan2(Y', X')) and base positions of the thesis run
THESIS_ANGLES_DEG = (0.0, -90.0, 180.0, 90.0, 0.0, -90.0, 180.0, 90.0, 0.0)


def metachronal_angles(legs: int, start_angle: float, phase_lag: float) -> np.ndarray:
    """Basal angles psi_i = start - (i-1) lag (degrees): clockwise-rotating legs, each one
    lagging its predecessor. The thesis state (Eq. 4.1) is start 0, lag 90, N = 9."""
    return start_angle - phase_lag * np.arange(legs)


def initial_leg_shapes(config: SceneConfig, mesh: HermiteMesh) -> np.ndarray:
    """Straight legs (N, 4n) from base position and angle (Eq. 4.1 or its generalisation)."""
    legs = config.robot.legs
    kind = config.robot.initial_state
    # bases along +Y, L_alpha apart, centred on the origin (Fig. 3.2)
    bases = np.column_stack([np.zeros(legs), config.springs.alpha_length * (np.arange(legs) - (legs - 1) / 2)])
    if config.leg.base == "clamped":
        angles = np.full(legs, config.leg.clamp_angle)
    elif kind == "thesis":
        if legs != 9:
            raise ConfigError(f"robot.initial_state: 'thesis' (Eq. 4.1) needs robot.legs = 9, got {legs}; use 'metachronal'")
        angles = np.array(THESIS_ANGLES_DEG)
    elif kind == "metachronal":
        angles = metachronal_angles(legs, config.robot.start_angle, config.robot.phase_lag)
    else:
        angles = np.full(legs, config.robot.start_angle)
    q = np.empty((legs, mesh.dofs))
    for k in range(legs):
        t = np.array([np.cos(np.radians(angles[k])), np.sin(np.radians(angles[k]))])
        # round exact multiples of 90 degrees so that Eq. 4.1 holds to the last bit
        t = np.where(np.abs(t) < 1e-12, 0.0, t)
        q[k] = mesh.interpolate_shape(lambda s, b=bases[k], t=t: b + s * t, lambda s, t=t: t)
    return q


def perturb_transverse(q_leg: np.ndarray, mesh: HermiteMesh, amplitude: float) -> np.ndarray:
    """Add the static tip-load deflection shape w(s) = A (3 s^2 l - s^3)/(2 l^3) (tip value A)
    perpendicular to a straight leg (normal = tangent turned by -90 degrees); used by the
    free-vibration scene and energy checks."""
    if amplitude == 0.0:
        return q_leg
    l = mesh.length
    s = mesh.node_s
    w = amplitude * (3 * s**2 * l - s**3) / (2 * l**3)
    dw = amplitude * (6 * s * l - 3 * s**2) / (2 * l**3)
    normal = np.array([q_leg[3], -q_leg[1]])
    q = q_leg.copy()
    q[0::4] += w * normal[0]
    q[2::4] += w * normal[1]
    q[1::4] += dw * normal[0]
    q[3::4] += dw * normal[1]
    return q


def shear_resultant(mesh: HermiteMesh, density: np.ndarray) -> np.ndarray:
    """F(s) = -int_s^l f at the quadrature points (E, Q) for a shear density f given by its
    nodal values (piecewise linear), Eq. 3.13. A scalar means uniform f."""
    nodal = np.broadcast_to(np.asarray(density, dtype=float), (mesh.nodes,))
    s = mesh.node_s
    # cumulative integral from the tip: exact for piecewise-linear f
    segment = 0.5 * (nodal[1:] + nodal[:-1]) * np.diff(s)
    tail = np.concatenate([np.cumsum(segment[::-1])[::-1], [0.0]])  # int_{s_k}^l f
    out = np.empty_like(mesh.qp_s)
    for e in range(mesh.elements):
        h = mesh.element_length
        x = mesh.qp_s[e] - s[e]
        f_at = nodal[e] + (nodal[e + 1] - nodal[e]) * x / h
        # int_{s}^{s_{e+1}} f = (f(s) + f_{e+1})/2 * (s_{e+1} - s)
        out[e] = -(tail[e + 1] + 0.5 * (f_at + nodal[e + 1]) * (h - x))
    return out


@dataclass(frozen=True)
class Scene:
    """A compiled scene: config, mesh, numba model, default inputs and initial state."""

    config: SceneConfig
    mesh: HermiteMesh
    model: Model
    inputs: Inputs
    y0: np.ndarray
    body: BodyGeometry | None

    @property
    def legs(self) -> int:
        return self.config.robot.legs

    @property
    def n_positions(self) -> int:
        """Number of second-order ODEs (unknowns q)."""
        return int(state_sizes(self.model)[2])

    def rhs(self, y: np.ndarray, inputs: Inputs | None = None) -> np.ndarray:
        return rhs(self.model, self.inputs if inputs is None else inputs, np.ascontiguousarray(y, dtype=float))

    def legs_state(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(q_legs (N, 4n), v_legs, body_q (3,), body_v (3,)) of a state."""
        return unpack_state(self.model, np.ascontiguousarray(y, dtype=float))

    def with_inputs(self, **changes) -> "Scene":
        return Scene(self.config, self.mesh, self.model, self.inputs._replace(**changes), self.y0, self.body)


def body_to_world(body_q: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """r = r_C + R(theta) r0 (Eq. 3.3) for body-frame offsets r0 (..., 2)."""
    c, s = np.cos(body_q[2]), np.sin(body_q[2])
    rotation = np.array([[c, -s], [s, c]])
    return np.asarray(body_q[:2]) + np.asarray(offsets) @ rotation.T


def attachment_points(scene: "Scene", body_q: np.ndarray) -> np.ndarray:
    """(N+2, 2) spring attachment points B_1..B_{N+2} (Eqs. 3.3-3.4); fixed for a clamped body."""
    if scene.model.body_mode != BODY_FREE:
        return np.asarray(scene.model.fixed_attachments)
    return body_to_world(body_q, scene.model.attachment_offsets)


def tip_positions(q_legs: np.ndarray) -> np.ndarray:
    """(..., N, 2) leg tips r(l) = (X(l), Y(l)) from leg unknowns (..., N, 4n)."""
    return np.stack([q_legs[..., -4], q_legs[..., -2]], axis=-1)


def basal_angles(q_legs: np.ndarray) -> np.ndarray:
    """psi(0) = atan2(Y'(0), X'(0)) (Eq. 3.21; Mathematica's ArcTan[x, y])."""
    return np.arctan2(q_legs[..., 3], q_legs[..., 1])


def basal_rates(q_legs: np.ndarray, v_legs: np.ndarray) -> np.ndarray:
    """psidot(0) = (X'(0) Ydot'(0) - Y'(0) Xdot'(0)) / (X'(0)^2 + Y'(0)^2), the rate the
    P-law feeds back (Eq. 3.21), from leg unknowns and their velocities (..., N, 4n)."""
    xs, ys, xd, yd = q_legs[..., 1], q_legs[..., 3], v_legs[..., 1], v_legs[..., 3]
    return (xs * yd - ys * xd) / (xs * xs + ys * ys)


def inextensibility_measure(mesh: HermiteMesh, q_legs: np.ndarray) -> np.ndarray:
    """Thesis measure V = int (X'^2 + Y'^2 - 1) ds per leg (Eq. 3.40)."""
    x_slopes = q_legs[..., mesh.x_dofs] @ mesh.dphi.T  # (..., E, Q)
    y_slopes = q_legs[..., mesh.y_dofs] @ mesh.dphi.T
    return np.sum((x_slopes**2 + y_slopes**2 - 1.0) * mesh.qp_weight, axis=(-2, -1))


def max_local_stretch(mesh: HermiteMesh, q_legs: np.ndarray) -> float:
    """max over legs and s of | |r'(s)| - 1 | (9 samples per element)."""
    samples = hermite_shape(np.linspace(0.0, 1.0, 9), mesh.element_length)[1]
    flat = q_legs.reshape(-1, q_legs.shape[-1])
    return float(max(local_stretch(np.ascontiguousarray(q), mesh.x_dofs, mesh.y_dofs, samples) for q in flat))


def leg_band(constraint_support: np.ndarray, interior_unknowns: int) -> int:
    """Diagonals of the legs' interior Newton blocks for the structured solver, or -1 for
    dense blocks. Every term of a leg block is element-local (ELEMENT_BAND) except the
    penalty's lambda g (.)^T terms: with the local penalty each g lives on one element, so
    the block is banded, and so is the mass matrix, which system.leg_accelerations then
    factors in band storage too. The global penalty's one g over the whole leg would fill
    both; its terms are kept apart as one rank-one term per leg (:func:`has_rank_one_penalty`).
    Banded storage is used where its LU, ~mi b (2 b + 1) operations, beats the dense
    mi^3 / 3 (mi >= 18 interior unknowns, i.e. n >= 6 nodes): the thesis' n = 5 legs keep
    the dense LU."""
    b = ELEMENT_BAND
    if not (local_constraints(constraint_support) or len(constraint_support) == 1):
        return -1
    if interior_unknowns * b * (2 * b + 1) >= interior_unknowns ** 3 / 3:
        return -1
    return b


def local_constraints(constraint_support: np.ndarray) -> bool:
    """Every constraint's gradient lies within one element's unknowns (the local penalty)."""
    return int(np.max(constraint_support[:, 1] - constraint_support[:, 0])) <= ELEMENT_BAND + 1


def has_rank_one_penalty(constraint_support: np.ndarray, band: int) -> bool:
    """Banded legs whose one constraint spans the leg (the global penalty): system.Model's
    ``rank_one_penalty``."""
    return band >= 0 and not local_constraints(constraint_support)


def mass_band_ldl(mass: np.ndarray, band: int) -> np.ndarray:
    """The band LDL^T (linalg.band_ldl_factor's storage) of a symmetric positive definite
    matrix that is zero outside ``band`` sub- and super-diagonals."""
    n = mass.shape[0]
    lower = np.zeros((n, band + 1))
    for i in range(n):
        for j in range(max(0, i - band), i + 1):
            lower[i, band + j - i] = mass[i, j]
    if not band_ldl_factor(lower, band):
        raise ValueError("the leg mass matrix is not positive definite")
    return lower


def build_scene(config: SceneConfig | str | None = None, overrides=None) -> Scene:
    """Compile a config (object, scene name or path) into a :class:`Scene`."""
    if not isinstance(config, SceneConfig) or overrides:
        config = load_config(config, overrides)
    leg, robot = config.leg, config.robot
    mesh = build_mesh(leg.length, leg.nodes)
    legs = robot.legs
    clamped = leg.base == "clamped"
    body_mode = BODY_MODES[config.body.mode]
    if clamped and body_mode != BODY_NONE:
        raise ConfigError("body.mode: a clamped leg base (leg.base = clamped) has no basal springs; expected 'none'")
    if config.controller.mode == "p_law" and clamped:
        raise ConfigError("controller.mode: the P-law acts on a free leg base; expected 'none' for a clamped base")
    if config.springs.torsion > 0.0 and clamped:
        raise ConfigError("springs.torsion: torsion springs turn a free leg base; expected 0 for a clamped base")

    q_legs = initial_leg_shapes(config, mesh)
    if config.initial.perturbation:
        q_legs = np.array([perturb_transverse(q, mesh, config.initial.perturbation) for q in q_legs])

    geometry = body_geometry(config) if not clamped else None
    if geometry is not None:
        attachment_offsets = geometry.attachment_offsets
        com = np.array(geometry.centre_of_mass)
        fixed_attachments = attachment_offsets + com
        contact_offsets = geometry.contact_point_offsets
        inertia = geometry.inertia
    else:
        attachment_offsets = np.zeros((legs + 2, 2))
        fixed_attachments = np.zeros((legs + 2, 2))
        contact_offsets = np.zeros((2, 2))
        inertia = 1.0

    if config.penalty.mode == "global":
        constraint_elements = np.array([0, mesh.elements], dtype=np.int64)
    else:
        constraint_elements = np.arange(mesh.elements + 1, dtype=np.int64)

    constraint_support = constraint_supports(mesh.x_dofs, mesh.y_dofs, constraint_elements)
    first_dof = 4 if clamped else 0
    free = mesh.dofs - first_dof
    # base position and slope on the interface: see cilia_gym.linalg
    base_interface = [0, 1, 2, 3] if not clamped else []
    interior = np.array([d for d in range(free) if d not in set(base_interface)], dtype=np.int64)
    band = leg_band(constraint_support, len(interior))
    rank_one = has_rank_one_penalty(constraint_support, band)
    # the rank-one penalty's bordering unknown mu after the leg's own (system.leg_newton_blocks)
    interface = np.array(base_interface + ([free] if rank_one else []), dtype=np.int64)
    free_mass = leg.density * mesh.mass[first_dof:, first_dof:]
    angle = np.radians(leg.clamp_angle)
    tip_direction = np.array([np.sin(angle), -np.cos(angle)])  # perpendicular to the clamped leg
    terrain_on = config.terrain.enabled
    slope_element = np.einsum("q,qi,qj->ij", mesh.qp_weight, mesh.dphi, mesh.dphi)

    model = Model(
        x_dofs=mesh.x_dofs.astype(np.int64),
        y_dofs=mesh.y_dofs.astype(np.int64),
        qp_weight=mesh.qp_weight,
        dphi=mesh.dphi,
        ddphi=mesh.ddphi,
        leg_mass=mesh.mass,
        # column-major: see system.leg_accelerations
        free_mass_inverse=np.asfortranarray(np.linalg.inv(free_mass)),
        free_mass_ldl=mass_band_ldl(free_mass, band) if rank_one else np.zeros((0, 0)),
        bending=mesh.bending,
        gravity_load=mesh.gravity_load,
        slope_element=slope_element,
        constraint_elements=constraint_elements,
        constraint_support=constraint_support,
        legs=legs,
        first_dof=first_dof,
        clamped_q=np.ascontiguousarray(q_legs[:, :4]),
        density=leg.density,
        bending_rigidity=leg.bending_rigidity,
        damping=leg.damping,
        internal_damping=leg.internal_damping,
        filament_spacing=leg.filament_spacing,
        penalty_lambda=config.penalty.lambda_,
        penalty_eta=config.penalty.eta,
        penalty_mu=config.penalty.mu,
        has_gravity=config.gravity.g != 0.0,
        gravity=config.gravity.g,
        has_shear=config.shear.enabled,
        has_tip_load=config.load.tip_force != 0.0,
        tip_force=config.load.tip_force * tip_direction,
        has_rate_control=config.controller.mode == "p_law",
        has_base_moment=False,
        reaction_on_body=config.actuation.reaction_on_body and body_mode == BODY_FREE,
        has_tip_contact=terrain_on,
        terrain=np.array([config.terrain.x]),
        contact_epsilon=config.contact.epsilon,
        contact_nu=config.contact.nu,
        contact_friction_depth=config.contact.friction_depth,
        has_springs=not clamped,
        alpha=config.springs.alpha,
        alpha_length=config.springs.alpha_length,
        beta=config.springs.beta,
        beta_length=config.springs.beta_length,
        has_torsion=config.springs.torsion > 0.0,
        torsion_stiffness=config.springs.torsion,
        torsion_lag=float(np.radians(config.springs.torsion_lag)),
        body_mode=body_mode,
        body_mass=config.body.mass,
        body_inertia=inertia,
        attachment_offsets=attachment_offsets,
        fixed_attachments=fixed_attachments,
        has_body_contact=terrain_on and config.contact.body and body_mode == BODY_FREE,
        contact_point_offsets=contact_offsets,
        interface=interface,
        interior=interior,
        leg_band=band,
        rank_one_penalty=rank_one,
        leg_unknowns=mesh.dofs,
        free_unknowns=free,
        body_unknowns=3 if body_mode == BODY_FREE else 0,
        position_unknowns=legs * free + (3 if body_mode == BODY_FREE else 0),
    )
    density = config.shear.density if config.shear.enabled else 0.0
    inputs = Inputs(
        base_moment=np.zeros(legs),
        rate_target=np.full(legs, -config.controller.omega),
        rate_gain=np.full(legs, config.controller.kp if config.controller.mode == "p_law" else 0.0),
        # a C-contiguous copy: a read-only or strided view is a different numba type (recompiles)
        shear_resultant=np.ascontiguousarray(np.broadcast_to(shear_resultant(mesh, density), (legs,) + mesh.qp_s.shape)),
    )
    y_q = [q_legs[k, first_dof:] for k in range(legs)]
    if body_mode == BODY_FREE:
        y_q.append(np.array([geometry.centre_of_mass[0], 0.0, 0.0]))
    q0 = np.concatenate(y_q)
    y0 = np.concatenate([q0, np.zeros_like(q0)])
    return Scene(config=config, mesh=mesh, model=model, inputs=inputs, y0=y0, body=geometry)
