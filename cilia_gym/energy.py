"""Mechanical energy and angular momentum of a state (conservation checks, energy balance).

E = sum over legs [ 1/2 rho qdot^T M qdot + K_M/2 q^T B q - rho g int X ds (Eq. 3.11)
                    + lambda/2 (Vdot^2 + eta^2 V^2) (the penalty oscillator, Eq. 3.41) ]
    + 1/2 m |r_C dot|^2 + 1/2 I thetadot^2 - m g X_body (Eqs. 3.44, 3.46)
    + sum over springs 1/2 k (gamma - L)^2 + contact penalty energy eps/2 depth^2
    (+ the basal torsion springs' k_t (1 - cos(psi_i - psi_{i+1} - phi_t)), physics/torsion.py).

Without damping, friction, actuation and the 2 eta mu dissipator this is conserved; the
internal shear energy -a int F kappa is included when the scene has shear.
"""

from __future__ import annotations

import numpy as np

from .scene import Scene, attachment_points
from .system import BODY_FREE, contact_gaps


def mechanical_energy(scene: Scene, y: np.ndarray) -> float:
    model, mesh = scene.model, scene.mesh
    q_legs, v_legs, body_q, body_v = scene.legs_state(y)
    energy = 0.0
    for q, v in zip(q_legs, v_legs):
        energy += 0.5 * model.density * v @ mesh.mass @ v
        energy += 0.5 * model.bending_rigidity * q @ mesh.bending @ q
        if model.has_gravity:
            energy -= model.density * model.gravity * (mesh.gravity_load @ q)
        for c in range(len(model.constraint_elements) - 1):
            e0, e1 = model.constraint_elements[c], model.constraint_elements[c + 1]
            xs = q[mesh.x_dofs[e0:e1]] @ mesh.dphi.T
            ys = q[mesh.y_dofs[e0:e1]] @ mesh.dphi.T
            xsd = v[mesh.x_dofs[e0:e1]] @ mesh.dphi.T
            ysd = v[mesh.y_dofs[e0:e1]] @ mesh.dphi.T
            measure = np.sum((xs**2 + ys**2 - 1.0) * mesh.qp_weight)
            rate = np.sum(2.0 * (xs * xsd + ys * ysd) * mesh.qp_weight)
            energy += 0.5 * model.penalty_lambda * (rate**2 + model.penalty_eta**2 * measure**2)
        if model.has_tip_load:
            energy -= model.tip_force @ np.array([q[-4], q[-2]])
    if model.has_shear:
        for k, q in enumerate(q_legs):
            xs = q[mesh.x_dofs] @ mesh.dphi.T
            ys = q[mesh.y_dofs] @ mesh.dphi.T
            xc = q[mesh.x_dofs] @ mesh.ddphi.T
            yc = q[mesh.y_dofs] @ mesh.ddphi.T
            kappa = xs * yc - ys * xc
            energy -= model.filament_spacing * np.sum(scene.inputs.shear_resultant[k] * kappa * mesh.qp_weight)
    if model.body_mode == BODY_FREE:
        energy += 0.5 * model.body_mass * (body_v[0] ** 2 + body_v[1] ** 2) + 0.5 * model.body_inertia * body_v[2] ** 2
        if model.has_gravity:
            energy -= model.body_mass * model.gravity * body_q[0]
    if model.has_springs:
        energy += spring_energy(scene, q_legs, body_q)
    if model.has_torsion:
        psi = np.arctan2(q_legs[:, 3], q_legs[:, 1])
        energy += model.torsion_stiffness * np.sum(1.0 - np.cos(psi[:-1] - psi[1:] - model.torsion_lag))
    if model.has_tip_contact:
        gaps = contact_gaps(model, np.ascontiguousarray(y))
        energy += 0.5 * model.contact_epsilon * np.sum(np.maximum(gaps, 0.0) ** 2)
    return float(energy)


def spring_energy(scene: Scene, q_legs: np.ndarray, body_q: np.ndarray) -> float:
    model = scene.model
    bases = np.stack([q_legs[:, 0], q_legs[:, 2]], axis=1)
    points = attachment_points(scene, body_q)
    chain = np.vstack([points[:1], bases, points[-1:]])
    alpha_lengths = np.linalg.norm(np.diff(chain, axis=0), axis=1)
    beta_lengths = np.linalg.norm(bases - points[1:-1], axis=1)
    return float(
        0.5 * model.alpha * np.sum((alpha_lengths - model.alpha_length) ** 2)
        + 0.5 * model.beta * np.sum((beta_lengths - model.beta_length) ** 2)
    )


def angular_momentum(scene: Scene, y: np.ndarray) -> float:
    """Total angular momentum about the origin [kg m^2/s]: sum over legs of
    rho int (X Ydot - Y Xdot) ds (the FE interpolation, exact with the consistent mass
    matrix) plus the body's m (X_C Ydot_C - Y_C Xdot_C) + I thetadot.

    Without external forces (terrain, gravity, viscous damping, tip loads) only external
    moments change it: the base moments, unless ``actuation.reaction_on_body`` makes them
    internal (physics/actuation.py)."""
    model, mesh = scene.model, scene.mesh
    q_legs, v_legs, body_q, body_v = scene.legs_state(y)
    x_dofs = np.flatnonzero(np.arange(mesh.dofs) % 4 < 2)  # (X, X') of every node
    y_dofs = x_dofs + 2  # (Y, Y')
    scalar_mass = mesh.mass[np.ix_(x_dofs, x_dofs)]
    momentum = 0.0
    for q, v in zip(q_legs, v_legs):
        momentum += model.density * (q[x_dofs] @ scalar_mass @ v[y_dofs] - q[y_dofs] @ scalar_mass @ v[x_dofs])
    if model.body_mode == BODY_FREE:
        momentum += model.body_mass * (body_q[0] * body_v[1] - body_q[1] * body_v[0]) + model.body_inertia * body_v[2]
    return float(momentum)
