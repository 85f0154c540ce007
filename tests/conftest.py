"""Test layout, shared scenes and tiers.

``tests/`` mirrors the packages: ``tests/test_<module>.py`` holds the tests of
``cilia_gym/<module>.py``, ``tests/physics/test_<module>.py`` those of
``cilia_gym/physics/<module>.py``, ``tests/envs/test_<module>.py`` those of
``cilia_gym/envs/<module>.py`` and ``tests/agents/test_<module>.py`` those of
``agents/<module>.py``. A test sits with the module whose function or class it
exercises and asserts on (``test_system.py``: the robot's equations in ``system.py``;
``test_scene.py``: the scenes ``build_scene`` composes, their geometry and initial state);
a typed error for bad input sits with the module that checks that input. One file is
not named after a module:

* ``test_stability.py``: stiff and extreme cases of the whole simulator, the fast cases of
  ``benchmarks/validation/stability.py`` run through its ``run_case``; each needs scene,
  equations, contact and integrator together, so no single module owns them.

``physics/springs.py`` has no file of its own: the signs of its spring force are checked by
``physics/test_contact.py::test_component_signs``, together with those of the contact and
gravity forces.

The fixtures ``thesis`` and ``cantilever_gravity`` are the scenes of those names, built once
per session; tests must not modify them.

``make test`` runs every test. ``pytest -m "not slow"`` is the fast tier: tests marked
``slow`` take more than ~1.5 s each once the numba kernels are compiled.
"""

import pytest

from cilia_gym import build_scene
from cilia_gym.solver import is_cached
from cilia_gym.system import integrate_robot


def pytest_report_header(config):
    if is_cached(integrate_robot):
        return "cilia_gym: numba kernels load from the cache"
    return "cilia_gym: the numba kernels compile on first use (a few minutes, once per checkout)"


@pytest.fixture(scope="session")
def thesis():
    """The thesis robot, ``build_scene("thesis")``."""
    return build_scene("thesis")


@pytest.fixture(scope="session")
def cantilever_gravity():
    """A clamped leg under its own weight, ``build_scene("cantilever_gravity")``."""
    return build_scene("cantilever_gravity")
