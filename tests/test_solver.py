"""The robot's integrator as a Python object (solver.py): a bad state or bad inputs get a
clear, typed error, and a failed run says where and why."""

import numpy as np
import pytest

from cilia_gym.solver import RadauSolver, SimulationDiverged


def test_nan_state_on_restart_is_rejected(cantilever_gravity):
    scene = cantilever_gravity
    y = scene.y0.copy()
    y[3] = np.nan
    with pytest.raises(ValueError, match="non-finite entries at indices \\[3\\]"):
        RadauSolver(scene.model, scene.inputs, 0.0, y)
    with pytest.raises(ValueError, match="expected shape"):
        RadauSolver(scene.model, scene.inputs, 0.0, y[:-1])


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("base_moment", np.full(2, 1.0), "shape"),
        ("base_moment", np.array([np.inf]), "finite"),
        ("shear_resultant", np.zeros((1, 3, 4)), "shape"),
        ("shear_resultant", np.full((1, 4, 4), np.nan), "finite"),
    ],
)
def test_wrong_shaped_or_non_finite_actuation(cantilever_gravity, field, value, message):
    scene = cantilever_gravity
    inputs = scene.inputs._replace(**{field: value})
    solver = RadauSolver(scene.model, inputs, 0.0, scene.y0)
    with pytest.raises(ValueError, match=f"inputs.{field}.*{message}"):
        solver.advance(0.1)


def test_failed_run_says_where_and_why(cantilever_gravity):
    scene = cantilever_gravity
    solver = RadauSolver(scene.model, scene.inputs, 0.0, scene.y0, max_steps=3)
    with pytest.raises(SimulationDiverged, match="max steps") as caught:
        solver.advance(1.0)
    assert 0.0 < caught.value.time < 1.0 and caught.value.cause == "max steps"
    with pytest.raises(ValueError, match="t_end"):
        solver.advance(solver.t)


@pytest.mark.slow
def test_ctrl_c_during_advance_raises_keyboard_interrupt_and_keeps_the_solver(run_interrupted):
    result = run_interrupted("""
        from cilia_gym import build_scene
        from cilia_gym.solver import RadauSolver
        scene = build_scene("thesis")
        solver = RadauSolver(scene.model, scene.inputs, 0.0, scene.y0)
        def step():
            solver.advance(solver.t + 0.05)
    """)
    assert result.returncode == 0, result.stdout + result.stderr[-2000:]
    assert "interrupted after" in result.stdout and "stepped again" in result.stdout
