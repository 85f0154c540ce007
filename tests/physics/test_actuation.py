"""Base moments and the P-law (physics/actuation.py): the sign of a base moment and the
reaction on the body."""

import numpy as np
import pytest

from cilia_gym import build_scene
from cilia_gym.energy import angular_momentum
from cilia_gym.scene import basal_angles
from cilia_gym.solver import RadauSolver
from cilia_gym.system import contact_gaps, dense_jacobian
from cilia_gym.testing import finite_difference_jacobian


def test_positive_base_moment_increases_the_basal_angle():
    scene = build_scene("thesis", ["controller.mode=none", "body.mode=clamped", "terrain.enabled=false", "gravity.g=0"])
    model = scene.model._replace(has_base_moment=True)
    inputs = scene.inputs._replace(base_moment=np.full(9, 2.0))
    solver = RadauSolver(model, inputs, 0.0, scene.y0, rtol=1e-6, atol=1e-9)
    y = solver.advance(0.05, [0.05])[0]
    change = np.angle(np.exp(1j * (basal_angles(scene.legs_state(y)[0]) - basal_angles(scene.legs_state(scene.y0)[0]))))
    assert np.all(change > 1e-4)


# a free robot in the air: no terrain, gravity or viscous damping, so only the base
# moments can change its angular momentum
IN_THE_AIR = ["terrain.enabled=false", "gravity.g=0", "leg.damping=0", "leg.internal_damping=1e-3"]


def held_moment_run(reaction: bool, controller: str):
    scene = build_scene("thesis", IN_THE_AIR + [f"actuation.reaction_on_body={str(reaction).lower()}",
                                                f"controller.mode={controller}"])
    model, inputs = scene.model, scene.inputs
    moments = np.linspace(-1.0, 3.0, scene.legs)
    if controller == "none":
        model = model._replace(has_base_moment=True)
        inputs = inputs._replace(base_moment=moments)
    solver = RadauSolver(model, inputs, 0.0, scene.y0, rtol=1e-8, atol=1e-10)
    times = np.linspace(0.0, 0.2, 5)
    states = solver.advance(times[-1], times)
    return scene, times, np.array([angular_momentum(scene, y) for y in states]), moments


@pytest.mark.slow
@pytest.mark.parametrize("controller", ["none", "p_law"])
def test_with_the_reaction_on_the_body_a_held_moment_keeps_the_angular_momentum(controller):
    scene, times, momentum, moments = held_moment_run(True, controller)
    _, _, momentum_without, _ = held_moment_run(False, controller)
    change_without = momentum_without[-1] - momentum_without[0]
    if controller == "none":
        # without the reaction the moments are external: dL/dt = sum M0 |r'(0)|^2, where
        # |r'(0)|^2 - 1 is the penalty's stretch of the base (~1e-4)
        assert change_without == pytest.approx(moments.sum() * times[-1], rel=1e-3)
    assert abs(change_without) > 0.05
    assert np.max(np.abs(momentum - momentum[0])) < 1e-6 * abs(change_without)


@pytest.mark.parametrize("controller", ["none", "p_law"])
def test_the_jacobian_with_the_reaction_matches_finite_differences(controller):
    scene = build_scene("thesis", ["actuation.reaction_on_body=true", f"controller.mode={controller}"])
    model, inputs = scene.model, scene.inputs
    if controller == "none":
        model = model._replace(has_base_moment=True)
        inputs = inputs._replace(base_moment=np.linspace(-5.0, 5.0, scene.legs))
    y = RadauSolver(model, inputs, 0.0, scene.y0, rtol=1e-3, atol=1e-6).advance(0.3, [0.3])[0]
    gaps = contact_gaps(model, y)
    assert np.min(np.abs(gaps[gaps != -1.0])) > 1e-4, "too close to a contact switch for differences"
    analytic = dense_jacobian(model, inputs, y)
    numeric = finite_difference_jacobian(model, inputs, y)
    theta_row = scene.n_positions + scene.n_positions - 1
    if controller == "p_law":
        assert np.max(np.abs(numeric[theta_row, :scene.n_positions - 3])) > 1.0  # the reaction couples the legs
    scale = np.abs(numeric).max(axis=1, keepdims=True) + 1e-6
    assert np.max(np.abs(analytic - numeric) / scale) < 1e-4
