"""Basal torsion springs between neighbouring legs (physics/torsion.py, system.add_basal_torsion)."""

import numpy as np
import pytest

from cilia_gym import build_scene
from cilia_gym.config import ConfigError
from cilia_gym.energy import angular_momentum
from cilia_gym.scene import basal_angles
from cilia_gym.solver import RadauSolver
from cilia_gym.physics.torsion import torsion_spring
from cilia_gym.system import add_basal_torsion, empty_interface, unpack_state

STIFFNESS, LAG = 20.0, np.radians(90.0)


def spring(slopes, with_jacobian=False):
    force, jacobian = np.zeros(4), np.zeros((4, 4))
    energy = torsion_spring(*slopes, STIFFNESS, LAG, force, jacobian, with_jacobian)
    return energy, force, jacobian


def central_difference(function, x, h=1e-6):
    columns = []
    for i in range(x.size):
        step = np.zeros_like(x)
        step[i] = h
        columns.append((np.asarray(function(x + step)) - np.asarray(function(x - step))) / (2 * h))
    return np.array(columns).T


# (X'_a, Y'_a, X'_b, Y'_b): unit and slightly stretched slopes, deflections of both signs
SLOPES = [(1.0, 0.0, 0.0, -1.0), (0.3, 0.9, 1.05, 0.2), (-0.7, 0.72, 0.1, 0.98), (0.0, -1.02, -0.95, 0.1)]


@pytest.mark.parametrize("slopes", SLOPES)
def test_the_forces_are_minus_the_energy_gradient_and_the_jacobian_their_derivative(slopes):
    slopes = np.array(slopes)
    _, force, jacobian = spring(slopes, with_jacobian=True)
    gradient = central_difference(lambda s: spring(s)[0], slopes)
    np.testing.assert_allclose(force, -gradient, rtol=1e-6, atol=1e-8 * STIFFNESS)
    by_differences = central_difference(lambda s: spring(s)[1], slopes)
    np.testing.assert_allclose(jacobian, by_differences, rtol=1e-5, atol=1e-6 * STIFFNESS)


def test_the_spring_is_relaxed_at_its_rest_lag_and_bounded():
    # psi_a = 0, psi_b = -90 deg: psi_a - psi_b = the rest lag
    energy, force, _ = spring(np.array(SLOPES[0]))
    assert energy == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(force, 0.0, atol=1e-12)
    for deflection in (0.3, -0.3, np.pi, 1.5 * np.pi):
        slopes = np.array([np.cos(deflection), np.sin(deflection), 0.0, -1.0])
        assert spring(slopes)[0] == pytest.approx(STIFFNESS * (1 - np.cos(deflection)))
    # periodic: a leg that has slipped by whole turns is relaxed again, the spring never winds up
    assert spring(np.array([np.cos(2 * np.pi), np.sin(2 * np.pi), 0.0, -1.0]))[0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("slopes", SLOPES[1:])
def test_a_rigid_rotation_does_no_work_so_the_moments_are_equal_and_opposite(slopes):
    """E depends on psi_a - psi_b only: the body takes no moment, angular momentum is kept."""
    slopes = np.array(slopes)
    energy, force, _ = spring(slopes)
    assert energy > 1e-3 * STIFFNESS  # a loaded spring
    # dpsi of a rigid rotation dphi moves each slope by (-Y', X') dphi
    rotation = np.array([-slopes[1], slopes[0], -slopes[3], slopes[2]])
    moment_a = force[:2] @ rotation[:2]
    assert abs(moment_a) > 1e-3 * STIFFNESS
    assert force @ rotation == pytest.approx(0.0, abs=1e-12 * STIFFNESS)
    c, s = np.cos(1.1), np.sin(1.1)
    rotated = np.array([c * slopes[0] - s * slopes[1], s * slopes[0] + c * slopes[1],
                        c * slopes[2] - s * slopes[3], s * slopes[2] + c * slopes[3]])
    assert spring(rotated)[0] == pytest.approx(energy, rel=1e-12)


def test_a_turned_leg_pulls_both_neighbours_base_slopes_and_nothing_else():
    """Unlike the basal springs (test_springs.py), the torsion springs turn a leg's neighbours."""
    scene = build_scene("thesis", ["springs.torsion=20"])
    model = scene.model
    q_legs, _, _, _ = unpack_state(model, scene.y0)
    turned = q_legs.copy()
    c, s = np.cos(0.4), np.sin(0.4)  # leg 5's base tangent turned by 0.4 rad
    turned[4, 1], turned[4, 3] = c * q_legs[4, 1] - s * q_legs[4, 3], s * q_legs[4, 1] + c * q_legs[4, 3]

    def torsion_forces(q):
        forces = np.zeros_like(q)
        add_basal_torsion(model, q, forces, empty_interface(model, False, np.float64), False)
        return forces

    np.testing.assert_allclose(torsion_forces(q_legs), 0.0, atol=1e-9)  # the thesis start: every lag at 90 deg
    forces = torsion_forces(turned)
    loaded = np.flatnonzero(np.abs(forces).max(axis=1) > 1.0)
    np.testing.assert_array_equal(loaded, [3, 4, 5])
    assert np.all(forces[:, [0, 2]] == 0.0) and np.all(forces[:, 4:] == 0.0)


def test_a_clamped_base_rejects_torsion_springs():
    with pytest.raises(ConfigError, match="springs.torsion"):
        build_scene("cantilever_gravity", ["springs.torsion=5"])


@pytest.mark.parametrize("torsion", [0.0, 20.0])
def test_one_driven_leg_turns_its_passive_neighbour_only_through_the_torsion_spring(torsion):
    """Two legs in the air, leg 1 driven by the P-law at 1 rad/s, leg 2 passive: without the
    torsion spring leg 2 turns only as far as the shaken body and bases take it (the basal
    springs exert no moment about its pivot, test_springs.py); with it, it follows leg 1."""
    scene = build_scene("thesis", [f"springs.torsion={torsion}", "robot.legs=2", "robot.initial_state=metachronal",
                                   "terrain.enabled=false", "gravity.g=0", "controller.omega=1.0"])
    inputs = scene.inputs._replace(rate_gain=np.array([scene.inputs.rate_gain[0], 0.0]))
    solver = RadauSolver(scene.model, inputs, 0.0, scene.y0, rtol=1e-5, atol=1e-8)
    end = solver.advance(2.0, [2.0])[0]
    q_legs, _, _, _ = unpack_state(scene.model, end)
    start, _, _, _ = unpack_state(scene.model, scene.y0)
    turn = np.unwrap(np.arctan2(np.stack([start[:, 3], q_legs[:, 3]]), np.stack([start[:, 1], q_legs[:, 1]])), axis=0)
    turned = turn[1] - turn[0]
    assert turned[0] == pytest.approx(-2.0, abs=0.1)  # the driven leg: -1 rad/s for 2 s
    if torsion == 0.0:
        assert abs(turned[1]) < 0.2 * abs(turned[0])
    else:
        assert turned[1] < 0.8 * turned[0]


def test_a_robot_in_the_air_keeps_its_angular_momentum_under_loaded_torsion_springs():
    """Every spring starts 30 deg off its rest lag (moments of k_t sin 30 deg = 10 N m on
    each leg); applied to one leg only, such a moment would change L by ~2 kg m^2/s here."""
    scene = build_scene("thesis", ["terrain.enabled=false", "gravity.g=0", "leg.damping=0", "leg.internal_damping=1e-3",
                                   "controller.mode=none", "springs.torsion=20", "springs.torsion_lag=60"])
    times = np.linspace(0.0, 0.2, 5)
    states = RadauSolver(scene.model, scene.inputs, 0.0, scene.y0, rtol=1e-8, atol=1e-10).advance(times[-1], times)
    momentum = np.array([angular_momentum(scene, y) for y in states])
    lags = -np.diff(basal_angles(scene.legs_state(states[-1])[0]))
    assert np.all(np.abs(np.degrees(lags) - 90.0) > 1.0)  # the springs have turned the legs
    assert np.max(np.abs(momentum - momentum[0])) < 1e-6 * 20.0 * np.sin(np.radians(30.0)) * times[-1]
