"""Penalty contact with the terrain (physics/contact.py), and the sign of gravity."""

import numpy as np
import pytest

from cilia_gym.physics.contact import tip_contact_force
from cilia_gym.physics.filament import add_gravity


def test_component_signs(thesis):
    dpos, dvel = np.empty((2, 2)), np.empty((2, 2))
    fx, fy, touching = tip_contact_force(1.1, 0.0, 0.0, 0.3, np.array([1.0]), 1000.0, 200.0, 0.0, -1, dpos, dvel)
    assert touching and fx == pytest.approx(-100.0)  # eps (X_terr - X_tip): pushed out of the terrain
    assert fy == pytest.approx(-60.0)  # nu (-Ydot): friction opposes the tip velocity
    assert tip_contact_force(0.9, 0.0, 0.0, 0.3, np.array([1.0]), 1000.0, 200.0, 0.0, -1, dpos, dvel)[2] is False
    force = np.zeros(thesis.mesh.dofs)
    add_gravity(thesis.mesh.gravity_load, 1.0, 9.81, force)
    assert np.all(force[0::4] > 0) and np.all(force[2::4] == 0)  # gravity pulls along +X only


@pytest.mark.parametrize("depth", [2e-5, 5e-5, 3e-4])
def test_friction_ramp_and_its_derivatives(depth):
    """``friction_depth`` ramps the friction in over the first 1e-4 m of depth; the analytic
    2x2 derivatives match central differences on and beyond the ramp."""
    terrain, ramp = np.array([1.0]), 1e-4
    dpos, dvel = np.empty((2, 2)), np.empty((2, 2))
    state = np.array([1.0 + depth, 0.0, 0.01, 0.3])
    fx, fy, touching = tip_contact_force(*state, terrain, 1000.0, 200.0, ramp, -1, dpos, dvel)
    assert touching
    s = min(depth / ramp, 1.0)
    assert fy == pytest.approx(-200.0 * s * s * (3 - 2 * s) * 0.3)
    assert fx == pytest.approx(-1000.0 * depth)
    analytic = np.hstack([dpos, dvel])
    numeric = np.empty((2, 4))
    scratch = np.empty((2, 2)), np.empty((2, 2))
    for j in range(4):
        step = 1e-7 if j >= 2 else 1e-9
        plus, minus = state.copy(), state.copy()
        plus[j] += step
        minus[j] -= step
        f_plus = np.array(tip_contact_force(*plus, terrain, 1000.0, 200.0, ramp, 1, *scratch)[:2])
        f_minus = np.array(tip_contact_force(*minus, terrain, 1000.0, 200.0, ramp, 1, *scratch)[:2])
        numeric[:, j] = (f_plus - f_minus) / (2 * step)
    assert np.allclose(analytic, numeric, rtol=1e-5, atol=1e-6)  # columns x, y, vx, vy


def test_friction_ramp_is_continuous_at_the_surface():
    """With the ramp the force is continuous as a tip enters the terrain (with the thesis'
    step the friction jumps from 0 to nu * |v_t|)."""
    terrain = np.array([1.0])
    dpos, dvel = np.empty((2, 2)), np.empty((2, 2))
    ramped = tip_contact_force(1.0 + 1e-12, 0.0, 0.0, 0.3, terrain, 1000.0, 200.0, 1e-4, -1, dpos, dvel)
    stepped = tip_contact_force(1.0 + 1e-12, 0.0, 0.0, 0.3, terrain, 1000.0, 200.0, 0.0, -1, dpos, dvel)
    assert abs(ramped[1]) < 1e-6
    assert stepped[1] == pytest.approx(-60.0)
