"""Bad input gets a clear, typed error naming what is wrong."""

import numpy as np
import pytest

from cilia_gym import ConfigError, build_scene
from cilia_gym.solver import RadauSolver, SimulationDiverged
from cilia_gym.simulate import simulate

SCENE = build_scene("cantilever_gravity")


def test_non_positive_t_final_and_dt_out_beyond_t_final():
    with pytest.raises(ConfigError, match="solver.t_final"):
        simulate(SCENE, t_final=0.0)
    with pytest.raises(ConfigError, match="solver.dt_out"):
        simulate(SCENE, t_final=1.0, dt_out=2.0)


def test_invalid_config_values():
    with pytest.raises(ConfigError, match="leg.nodes"):
        build_scene("thesis", ["leg.nodes=1"])
    with pytest.raises(ConfigError, match="robot.initial_state"):
        build_scene("thesis", ["robot.legs=5"])  # Eq. 4.1 is for nine legs
    with pytest.raises(ConfigError, match="body.mode"):
        build_scene("cantilever_gravity", ["body.mode=free"])


def test_nan_state_on_restart_is_rejected():
    y = SCENE.y0.copy()
    y[3] = np.nan
    with pytest.raises(ValueError, match="non-finite entries at indices \\[3\\]"):
        RadauSolver(SCENE.model, SCENE.inputs, 0.0, y)
    with pytest.raises(ValueError, match="expected shape"):
        RadauSolver(SCENE.model, SCENE.inputs, 0.0, y[:-1])


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("base_moment", np.full(2, 1.0), "shape"),
        ("base_moment", np.array([np.inf]), "finite"),
        ("shear_resultant", np.zeros((1, 3, 4)), "shape"),
        ("shear_resultant", np.full((1, 4, 4), np.nan), "finite"),
    ],
)
def test_wrong_shaped_or_non_finite_actuation(field, value, message):
    inputs = SCENE.inputs._replace(**{field: value})
    solver = RadauSolver(SCENE.model, inputs, 0.0, SCENE.y0)
    with pytest.raises(ValueError, match=f"inputs.{field}.*{message}"):
        solver.advance(0.1)


def test_failed_run_says_where_and_why():
    solver = RadauSolver(SCENE.model, SCENE.inputs, 0.0, SCENE.y0, max_steps=3)
    with pytest.raises(SimulationDiverged, match="max steps") as caught:
        solver.advance(1.0)
    assert 0.0 < caught.value.time < 1.0 and caught.value.cause == "max steps"
    with pytest.raises(ValueError, match="t_end"):
        solver.advance(solver.t)
