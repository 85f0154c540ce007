"""Static equilibrium by Newton's method (statics.py)."""

import numpy as np

from cilia_gym import build_scene
from cilia_gym.statics import static_equilibrium


def test_the_equilibrium_is_at_rest_with_vanishing_accelerations():
    """F(q, 0) = 0: the returned state has zero velocities and accelerations that vanish
    against those of the unloaded start, and the tip load has really bent the leg."""
    scene = build_scene("cantilever_tip_load")
    nq = scene.n_positions
    start = np.max(np.abs(scene.rhs(scene.y0)[nq:]))
    y = static_equilibrium(scene, load_steps=5)
    assert np.all(y[nq:] == 0.0)
    assert np.max(np.abs(scene.rhs(y)[nq:])) < 1e-8 * start
    assert np.max(np.abs(y[:nq] - scene.y0[:nq])) > 0.1
