"""Scenes composed from their configs (scene.py): the thesis robot's geometry and initial
state (thesis Ch. 3-4), and configs that cannot be built."""

import numpy as np
import pytest

from cilia_gym import ConfigError, build_scene
from cilia_gym.scene import basal_angles, body_geometry, tip_positions
from cilia_gym.system import contact_flags


def test_thesis_scene_has_183_odes_and_the_stated_centre_of_mass(thesis):
    assert thesis.n_positions == 4 * 5 * 9 + 3 == 183
    geometry = thesis.body
    assert geometry.centre_of_mass[0] == pytest.approx(-0.9112, abs=5e-5)  # Eq. 3.2a and Ch. 4
    assert geometry.length == 12.0 and geometry.breadth == pytest.approx(1.7) and geometry.area == pytest.approx(13.4)
    # Eq. 3.45 as written
    assert geometry.inertia == pytest.approx(0.01 / 12 * ((144 + 1.7**2) - (100 + 0.7**2)))
    # B_1 at (0, -5) and B_2 at (-L_beta, -4): the springs start undeformed (Eq. 3.4)
    com = np.array(geometry.centre_of_mass)
    np.testing.assert_allclose(geometry.attachment_offsets[0] + com, [0.0, -5.0], atol=1e-12)
    np.testing.assert_allclose(geometry.attachment_offsets[1] + com, [-0.5, -4.0], atol=1e-12)
    np.testing.assert_allclose(geometry.attachment_offsets[-1] + com, [0.0, 5.0], atol=1e-12)


def test_initial_state_is_eq_4_1_with_three_legs_on_the_terrain(thesis):
    q_legs = thesis.legs_state(thesis.y0)[0]
    tips = tip_positions(q_legs)
    expected_tips = [(1, -4), (0, -4), (-1, -2), (0, 0), (1, 0), (0, 0), (-1, 2), (0, 4), (1, 4)]
    np.testing.assert_allclose(tips, expected_tips, atol=1e-14)
    np.testing.assert_allclose(np.degrees(basal_angles(q_legs)), [0, -90, 180, 90, 0, -90, 180, 90, 0], atol=1e-12)
    flags = contact_flags(thesis.model, thesis.y0)
    assert list(np.flatnonzero(flags)) == [0, 4, 8]
    assert np.all(thesis.y0[thesis.n_positions:] == 0.0)


def test_body_geometry_rejects_nothing_silently(thesis):
    geometry = body_geometry(thesis.config)
    assert geometry.contact_point_offsets[0, 0] == pytest.approx(0.9112 + 0.2, abs=5e-5)


def test_invalid_config_values():
    with pytest.raises(ConfigError, match="leg.nodes"):
        build_scene("thesis", ["leg.nodes=1"])
    with pytest.raises(ConfigError, match="robot.initial_state"):
        build_scene("thesis", ["robot.legs=5"])  # Eq. 4.1 is for nine legs
    with pytest.raises(ConfigError, match="body.mode"):
        build_scene("cantilever_gravity", ["body.mode=free"])
