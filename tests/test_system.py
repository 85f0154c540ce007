"""The robot's equations of thesis Ch. 3-4 (system.py): Jacobian and symmetry."""

import numpy as np
import pytest

from cilia_gym import build_scene
from cilia_gym.scene import tip_positions
from cilia_gym.solver import RadauSolver
from cilia_gym.system import (
    contact_flags, contact_gaps, dense_jacobian, evaluate, leg_accelerations, newton_blocks, newton_factor, newton_solve,
)
from cilia_gym.testing import dense_leg_model, finite_difference_jacobian


def robot_states(thesis):
    solver = RadauSolver(thesis.model, thesis.inputs, 0.0, thesis.y0, rtol=1e-3, atol=1e-6)
    moving = solver.advance(0.7, [0.7])[0]
    tilted = moving.copy()
    nq = thesis.n_positions
    tilted[nq - 3] += 1.0  # push the body into the terrain: P1 / P2 contact
    tilted[nq - 1] = -0.01  # theta < 0: P1 is the lower corner
    return {"moving": moving, "body_contact": tilted}


@pytest.mark.parametrize("state", ["moving", "body_contact"])
def test_robot_jacobian_matches_finite_differences(thesis, state):
    y = robot_states(thesis)[state]
    gaps = contact_gaps(thesis.model, y)
    assert np.min(np.abs(gaps[gaps != -1.0])) > 1e-4, "too close to a contact switch for differences"
    if state == "body_contact":
        assert contact_flags(thesis.model, y)[9] == 1
    analytic = dense_jacobian(thesis.model, thesis.inputs, y)
    numeric = finite_difference_jacobian(thesis.model, thesis.inputs, y)
    scale = np.abs(numeric).max(axis=1, keepdims=True) + 1e-6
    assert np.max(np.abs(analytic - numeric) / scale) < 1e-4


def test_robot_jacobian_on_the_friction_ramp_matches_finite_differences(thesis):
    """Every tip in contact lies on the ramp of ``contact.friction_depth`` (set to 1.5x the
    deepest tip), where the friction depends on the depth too."""
    y = robot_states(thesis)["moving"]
    tips = contact_gaps(thesis.model, y)[:thesis.legs]
    assert np.count_nonzero(tips > 1e-4) >= 2
    model = thesis.model._replace(contact_friction_depth=1.5 * tips.max())
    analytic = dense_jacobian(model, thesis.inputs, y)
    numeric = finite_difference_jacobian(model, thesis.inputs, y)
    scale = np.abs(numeric).max(axis=1, keepdims=True) + 1e-6
    assert np.max(np.abs(analytic - numeric) / scale) < 1e-4
    stepped = dense_jacobian(thesis.model, thesis.inputs, y)
    assert np.max(np.abs(analytic - stepped) / scale) > 1e-3  # the ramp's terms are in it


@pytest.mark.parametrize("penalty", ["global", "local"])
def test_robot_jacobian_with_torsion_springs_matches_finite_differences(penalty):
    """The torsion springs' terms couple neighbouring legs' base slopes in the interface band."""
    overrides = ["springs.torsion_lag=60", f"penalty.mode={penalty}", "leg.nodes=9"]
    scene = build_scene("thesis", overrides + ["springs.torsion=20"])
    y = robot_states(scene)["moving"]
    analytic = dense_jacobian(scene.model, scene.inputs, y)
    numeric = finite_difference_jacobian(scene.model, scene.inputs, y)
    scale = np.abs(numeric).max(axis=1, keepdims=True) + 1e-6
    assert np.max(np.abs(analytic - numeric) / scale) < 1e-4
    without = build_scene("thesis", overrides).model
    assert np.max(np.abs(analytic - dense_jacobian(without, scene.inputs, y)) / scale) > 1e-3


@pytest.fixture(scope="module", params=[5, 9])
def local_penalty(request):
    """The thesis robot with one penalty constraint per element (the -v1/-v2 envs' mode),
    whose gradients the kernels sum over their elements only (Model.constraint_support):
    with n = 5 nodes (dense leg LUs, Woodbury accelerations) and n = 9 (band storage)."""
    scene = build_scene("thesis", ["penalty.mode=local", "leg.internal_damping=1e-3", f"leg.nodes={request.param}"])
    assert (scene.model.leg_band >= 0) == (request.param == 9)
    return scene, robot_states(scene)["moving"]


def test_local_penalty_accelerations_solve_the_full_mass_matrix(local_penalty):
    scene, y = local_penalty
    model = scene.model
    mode = contact_flags(model, y)
    evaluation = evaluate(model, scene.inputs, y, True, mode)  # its leg_mass holds rho M + lambda sum g g^T
    assert evaluation.leg_gradients.shape[1] == model.x_dofs.shape[0]  # one constraint per element
    acceleration = leg_accelerations(model, evaluation.leg_force, evaluation.leg_gradients)
    f0 = model.first_dof
    for k in range(model.legs):
        matrix, force, a = evaluation.leg_mass[k][f0:, f0:], evaluation.leg_force[k][f0:], acceleration[k][f0:]
        # lambda g g^T against rho M makes the matrix badly conditioned, so the check is the
        # normwise relative residual of a backward-stable solve, not the forward error
        assert np.linalg.cond(matrix) > 1e6
        residual = np.linalg.norm(matrix @ a - force) / (np.linalg.norm(matrix, 2) * np.linalg.norm(a))
        assert residual < 1e-10


def test_local_penalty_robot_jacobian_matches_finite_differences(local_penalty):
    scene, y = local_penalty
    analytic = dense_jacobian(scene.model, scene.inputs, y)
    numeric = finite_difference_jacobian(scene.model, scene.inputs, y)
    scale = np.abs(numeric).max(axis=1, keepdims=True) + 1e-6
    assert np.max(np.abs(analytic - numeric) / scale) < 1e-4


def test_local_penalty_legs_with_more_nodes_are_solved_in_band_storage():
    """With the local penalty every term of a leg's Newton block is element-local: the
    block has no entry outside the scene's band, and the Newton solve with the banded leg
    factorization equals the one with dense leg LUs."""
    scene = build_scene("thesis", ["penalty.mode=local", "leg.internal_damping=1e-3", "leg.nodes=9"])
    model = scene.model
    assert model.leg_band == 7
    y = RadauSolver(model, scene.inputs, 0.0, scene.y0, rtol=1e-3, atol=1e-6).advance(0.3, [0.3])[0]
    mode = contact_flags(model, y)
    blocks = newton_blocks(model, scene.inputs, y, mode)
    interior = model.interior
    i, j = np.meshgrid(interior, interior, indexing="ij")
    outside = np.abs(i - j) > model.leg_band
    for matrix in (blocks.leg_mass, blocks.leg_dv, blocks.leg_stiffness):
        assert np.all(matrix[:, i, j][:, outside] == 0.0)
        assert np.count_nonzero(matrix[:, i, j][:, ~outside]) > 0
    rhs = np.random.default_rng(3).standard_normal(y.shape[0])
    dense_model = dense_leg_model(model)
    for c in (3.6378 / 0.003, (2.681 + 3.0504j) / 0.003):  # the real and complex Radau IIA shifts
        b = rhs + 0.0 * c  # real or complex like c
        banded = newton_solve(model, blocks, newton_factor(model, blocks, c), c, b)
        dense = newton_solve(dense_model, blocks, newton_factor(dense_model, blocks, c), c, b)
        np.testing.assert_allclose(banded, dense, rtol=1e-9, atol=1e-12 * np.abs(dense).max())


@pytest.fixture(scope="module")
def long_legs():
    """The thesis robot (one global penalty constraint per leg) with n = 9 nodes: banded
    legs with the penalty's lambda g (.)^T terms kept apart as a rank-one term
    (Model.rank_one_penalty), and the same model on the dense path (dense leg LUs with the
    term folded in, Woodbury accelerations)."""
    scene = build_scene("thesis", ["leg.nodes=9"])
    model = scene.model
    assert model.leg_band == 7 and model.rank_one_penalty
    assert model.interface[-1] == model.free_unknowns  # the bordering unknown
    dense = dense_leg_model(model)
    y = RadauSolver(dense, scene.inputs, 0.0, scene.y0, rtol=1e-3, atol=1e-6).advance(0.3, [0.3])[0]
    return scene, dense, y


def test_rank_one_penalty_accelerations_solve_the_full_mass_matrix(long_legs):
    scene, dense, y = long_legs
    model = scene.model
    mode = contact_flags(model, y)
    evaluation = evaluate(dense, scene.inputs, y, True, mode)  # the dense path's leg_mass holds lambda g g^T
    acceleration = leg_accelerations(model, evaluation.leg_force, evaluation.leg_gradients)
    f0 = model.first_dof
    for k in range(model.legs):
        matrix, force, a = evaluation.leg_mass[k][f0:, f0:], evaluation.leg_force[k][f0:], acceleration[k][f0:]
        assert np.linalg.cond(matrix) > 1e6  # see test_local_penalty_accelerations_solve_the_full_mass_matrix
        residual = np.linalg.norm(matrix @ a - force) / (np.linalg.norm(matrix, 2) * np.linalg.norm(a))
        assert residual < 1e-10


def test_rank_one_penalty_jacobian_equals_the_dense_path(long_legs):
    scene, dense, y = long_legs
    banded = dense_jacobian(scene.model, scene.inputs, y)
    reference = dense_jacobian(dense, scene.inputs, y)
    scale = np.abs(reference).max(axis=1, keepdims=True) + 1e-6
    assert np.max(np.abs(banded - reference) / scale) < 1e-8


def test_rank_one_penalty_newton_solve_equals_the_dense_path(long_legs):
    """The leg blocks without the rank-one term are banded, and the bordered solve
    (system.leg_newton_blocks) equals the dense LU's solution of the same system."""
    scene, dense, y = long_legs
    model = scene.model
    mode = contact_flags(model, y)
    blocks = newton_blocks(model, scene.inputs, y, mode)
    i, j = np.meshgrid(model.interior, model.interior, indexing="ij")
    outside = np.abs(i - j) > model.leg_band
    for matrix in (blocks.leg_mass, blocks.leg_dv, blocks.leg_stiffness):
        assert np.all(matrix[:, i, j][:, outside] == 0.0)
    assert np.count_nonzero(blocks.penalty.left) > 0.5 * blocks.penalty.left.size  # g spans the leg
    dense_blocks = newton_blocks(dense, scene.inputs, y, mode)
    rhs = np.random.default_rng(3).standard_normal(y.shape[0])
    for c in (3.6378 / 0.003, (2.681 + 3.0504j) / 0.003):  # the real and complex Radau IIA shifts
        b = rhs + 0.0 * c
        banded = newton_solve(model, blocks, newton_factor(model, blocks, c), c, b)
        reference = newton_solve(dense, dense_blocks, newton_factor(dense, dense_blocks, c), c, b)
        np.testing.assert_allclose(banded, reference, rtol=1e-6, atol=1e-7 * np.abs(reference).max())


@pytest.mark.slow
def test_symmetric_robot_stays_symmetric():
    scene = build_scene(
        "thesis",
        ["robot.legs=3", "robot.initial_state=metachronal", "robot.start_angle=30", "robot.phase_lag=30",
         "controller.mode=none"],
    )
    solver = RadauSolver(scene.model, scene.inputs, 0.0, scene.y0, rtol=1e-7, atol=1e-10)
    y = solver.advance(1.0, [1.0])[0]
    q_legs, _, body_q, _ = scene.legs_state(y)
    tips = tip_positions(q_legs)
    assert abs(body_q[1]) < 1e-7 and abs(body_q[2]) < 1e-7
    np.testing.assert_allclose(tips[0] * [1, -1], tips[2], atol=1e-7)
    assert abs(tips[1, 1]) < 1e-7
    assert np.max(np.abs(tips - tip_positions(scene.legs_state(scene.y0)[0]))) > 1e-3  # it did move
