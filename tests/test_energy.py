"""Mechanical energy of a state (energy.py): conserved without dissipation, decaying with it."""

import numpy as np
import pytest

from cilia_gym import build_scene
from cilia_gym.energy import mechanical_energy
from cilia_gym.solver import RadauSolver


@pytest.mark.parametrize("damping, mu, torsion", [(0.0, 0.0, 0.0), (5.0, 0.0, 0.0), (0.0, 50.0, 0.0), (0.0, 0.0, 20.0)])
def test_energy_is_conserved_without_dissipation_and_decays_with_it(damping, mu, torsion):
    """Springs, body and gravity on; terrain, actuation off. Viscous damping and the
    penalty dissipator 2 eta mu (Eq. 3.42) are the only losses. The torsion springs
    (physics/torsion.py) start 30 deg off their rest lag, so they do work."""
    scene = build_scene(
        "thesis",
        [f"leg.damping={damping}", f"penalty.mu={mu}", "terrain.enabled=false", "controller.mode=none",
         "robot.initial_state=metachronal", "robot.legs=3", "leg.nodes=3", "initial.perturbation=0.05",
         f"springs.torsion={torsion}", "springs.torsion_lag=60"],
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
