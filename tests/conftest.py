"""Test layout and tiers.

``tests/`` mirrors the packages: ``tests/physics/`` holds the tests of
``cilia_gym/physics/``, ``tests/envs/`` those of ``cilia_gym/envs/``, ``tests/test_<module>.py``
those of ``cilia_gym/<module>.py`` (``test_system.py``: the robot's equations in
``system.py``), ``tests/test_agents.py`` those of the ``agents`` package.

``make test`` runs every test. ``pytest -m "not slow"`` is the fast tier: tests marked
``slow`` take more than ~1.5 s each once the numba kernels are compiled.
"""

from cilia_gym.solver import is_cached
from cilia_gym.system import integrate_robot


def pytest_report_header(config):
    if is_cached(integrate_robot):
        return "cilia_gym: numba kernels load from the cache"
    return "cilia_gym: the numba kernels compile on first use (a few minutes, once per checkout)"
