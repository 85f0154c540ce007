"""Penalty contact with the terrain (physics/contact.py), with the other components' signs."""

import numpy as np
import pytest

from cilia_gym.physics.contact import tip_contact_force
from cilia_gym.physics.filament import add_gravity
from cilia_gym.physics.springs import spring_force


def test_component_signs(thesis):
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
    force = np.zeros(thesis.mesh.dofs)
    add_gravity(thesis.mesh.gravity_load, 1.0, 9.81, force)
    assert np.all(force[0::4] > 0) and np.all(force[2::4] == 0)  # gravity pulls along +X only
