"""The robot of thesis Ch. 3-4: geometry, component signs, Jacobian, symmetry, energy."""

import numpy as np
import pytest

from cilia_gym import build_scene
from cilia_gym.energy import mechanical_energy
from cilia_gym.physics.contact import tip_contact_force
from cilia_gym.physics.filament import add_gravity
from cilia_gym.physics.springs import spring_force
from cilia_gym.solver import RadauSolver
from cilia_gym.scene import basal_angles, body_geometry, tip_positions
from cilia_gym.system import contact_flags, contact_gaps, dense_jacobian
from cilia_gym.testing import finite_difference_jacobian

THESIS = build_scene("thesis")


def test_thesis_scene_has_183_odes_and_the_stated_centre_of_mass():
    assert THESIS.n_positions == 4 * 5 * 9 + 3 == 183
    geometry = THESIS.body
    assert geometry.centre_of_mass[0] == pytest.approx(-0.9112, abs=5e-5)  # Eq. 3.2a and Ch. 4
    assert geometry.length == 12.0 and geometry.breadth == pytest.approx(1.7) and geometry.area == pytest.approx(13.4)
    # Eq. 3.45 as written
    assert geometry.inertia == pytest.approx(0.01 / 12 * ((144 + 1.7**2) - (100 + 0.7**2)))
    # B_1 at (0, -5) and B_2 at (-L_beta, -4): the springs start undeformed (Eq. 3.4)
    com = np.array(geometry.centre_of_mass)
    np.testing.assert_allclose(geometry.attachment_offsets[0] + com, [0.0, -5.0], atol=1e-12)
    np.testing.assert_allclose(geometry.attachment_offsets[1] + com, [-0.5, -4.0], atol=1e-12)
    np.testing.assert_allclose(geometry.attachment_offsets[-1] + com, [0.0, 5.0], atol=1e-12)


def test_initial_state_is_eq_4_1_with_three_legs_on_the_terrain():
    q_legs = THESIS.legs_state(THESIS.y0)[0]
    tips = tip_positions(q_legs)
    expected_tips = [(1, -4), (0, -4), (-1, -2), (0, 0), (1, 0), (0, 0), (-1, 2), (0, 4), (1, 4)]
    np.testing.assert_allclose(tips, expected_tips, atol=1e-14)
    np.testing.assert_allclose(np.degrees(basal_angles(q_legs)), [0, -90, 180, 90, 0, -90, 180, 90, 0], atol=1e-12)
    flags = contact_flags(THESIS.model, THESIS.y0)
    assert list(np.flatnonzero(flags)) == [0, 4, 8]
    assert np.all(THESIS.y0[THESIS.n_positions:] == 0.0)


def test_body_geometry_rejects_nothing_silently():
    geometry = body_geometry(THESIS.config)
    assert geometry.contact_point_offsets[0, 0] == pytest.approx(0.9112 + 0.2, abs=5e-5)


def test_component_signs():
    k = np.empty((2, 2))
    fx, fy = spring_force(1.0, 0.0, 0.0, 0.0, 500.0, 0.5, k)
    assert fx < 0 and fy == 0  # a stretched spring pulls its end back
    fx, fy = spring_force(0.2, 0.0, 0.0, 0.0, 500.0, 0.5, k)
    assert fx > 0  # a compressed one pushes it out
    dpos, dvel = np.empty((2, 2)), np.empty((2, 2))
    fx, fy, touching = tip_contact_force(1.1, 0.0, 0.0, 0.3, np.array([1.0]), 1000.0, 200.0, -1, dpos, dvel)
    assert touching and fx == pytest.approx(-100.0)  # eps (X_terr - X_tip): pushed out of the terrain
    assert fy == pytest.approx(-60.0)  # nu (-Ydot): friction opposes the tip velocity
    assert tip_contact_force(0.9, 0.0, 0.0, 0.3, np.array([1.0]), 1000.0, 200.0, -1, dpos, dvel)[2] is False
    force = np.zeros(THESIS.mesh.dofs)
    add_gravity(THESIS.mesh.gravity_load, 1.0, 9.81, force)
    assert np.all(force[0::4] > 0) and np.all(force[2::4] == 0)  # gravity pulls along +X only


def test_positive_base_moment_increases_the_basal_angle():
    scene = build_scene("thesis", ["controller.mode=none", "body.mode=clamped", "terrain.enabled=false", "gravity.g=0"])
    model = scene.model._replace(has_base_moment=True)
    inputs = scene.inputs._replace(base_moment=np.full(9, 2.0))
    solver = RadauSolver(model, inputs, 0.0, scene.y0, rtol=1e-6, atol=1e-9)
    y = solver.advance(0.05, [0.05])[0]
    change = np.angle(np.exp(1j * (basal_angles(scene.legs_state(y)[0]) - basal_angles(scene.legs_state(scene.y0)[0]))))
    assert np.all(change > 1e-4)


def robot_states():
    solver = RadauSolver(THESIS.model, THESIS.inputs, 0.0, THESIS.y0, rtol=1e-3, atol=1e-6)
    moving = solver.advance(0.7, [0.7])[0]
    tilted = moving.copy()
    nq = THESIS.n_positions
    tilted[nq - 3] += 1.0  # push the body into the terrain: P1 / P2 contact
    tilted[nq - 1] = -0.01  # theta < 0: P1 is the lower corner
    return {"moving": moving, "body_contact": tilted}


@pytest.mark.parametrize("state", ["moving", "body_contact"])
def test_robot_jacobian_matches_finite_differences(state):
    y = robot_states()[state]
    gaps = contact_gaps(THESIS.model, y)
    assert np.min(np.abs(gaps[gaps != -1.0])) > 1e-4, "too close to a contact switch for differences"
    if state == "body_contact":
        assert contact_flags(THESIS.model, y)[9] == 1
    analytic = dense_jacobian(THESIS.model, THESIS.inputs, y)
    numeric = finite_difference_jacobian(THESIS.model, THESIS.inputs, y)
    scale = np.abs(numeric).max(axis=1, keepdims=True) + 1e-6
    assert np.max(np.abs(analytic - numeric) / scale) < 1e-4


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


@pytest.mark.parametrize("damping, mu", [(0.0, 0.0), (5.0, 0.0), (0.0, 50.0)])
def test_energy_is_conserved_without_dissipation_and_decays_with_it(damping, mu):
    """Springs, body and gravity on; terrain, actuation off. Viscous damping and the
    penalty dissipator 2 eta mu (Eq. 3.42) are the only losses."""
    scene = build_scene(
        "thesis",
        [f"leg.damping={damping}", f"penalty.mu={mu}", "terrain.enabled=false", "controller.mode=none",
         "robot.initial_state=metachronal", "robot.legs=3", "leg.nodes=3", "initial.perturbation=0.05"],
    )
    solver = RadauSolver(scene.model, scene.inputs, 0.0, scene.y0, rtol=1e-6, atol=1e-9)
    states = solver.advance(0.5, np.linspace(0, 0.5, 11))
    energies = np.array([mechanical_energy(scene, y) for y in states])
    nq = scene.n_positions
    at_rest = states.copy()
    at_rest[:, nq:] = 0.0
    kinetic = energies - np.array([mechanical_energy(scene, y) for y in at_rest])
    assert kinetic.max() > 1.0  # energy really changes form: the check is not trivial
    if damping == 0.0 and mu == 0.0:
        assert np.max(np.abs(energies - energies[0])) < 1e-3 * kinetic.max()
    else:
        assert np.all(np.diff(energies) < 0)
        assert energies[0] - energies[-1] > 1e-3 * kinetic.max()


def test_short_thesis_run_matches_the_stored_reference():
    """2 s of the thesis run at the default tolerance against the stored rtol 1e-6
    reference (python -m benchmarks.validation.reference thesis --t-final 2 --rtol 1e-6)."""
    from benchmarks.validation.reference import load

    reference = load("thesis", 2.0, 1e-6)
    assert reference["meta"]["check_body_max_deviation"] < 1e-6  # the reference is converged
    from cilia_gym.simulate import simulate

    result = simulate("thesis", t_final=2.0, dt_out=0.05)
    body = result.diagnostics()["body"]
    distance = reference["body"][-1, 1] - reference["body"][0, 1]
    assert distance > 0.5  # it walks forward along +Y
    assert np.max(np.abs(body[:, :2] - reference["body"][:, :2])) < 1e-3 * distance


def test_the_summary_reports_rejected_steps_by_cause():
    from cilia_gym.simulate import simulate

    summary = simulate(THESIS, t_final=2.0, dt_out=0.5).summary()
    causes = summary["rejected_by_cause"]
    assert summary["rejected"] == sum(causes.values()) > 0
    assert causes["events"] > 0  # legs touch down in the first two seconds
    assert summary["newton_iterations"] >= summary["steps"]
