"""Test layout, shared scenes and tiers.

``tests/`` mirrors the packages: ``tests/test_<module>.py`` holds the tests of
``cilia_gym/<module>.py``, ``tests/physics/test_<module>.py`` those of
``cilia_gym/physics/<module>.py``, ``tests/envs/test_<module>.py`` those of
``cilia_gym/envs/<module>.py`` and ``tests/agents/test_<module>.py`` those of
``agents/<module>.py``. A test sits with the module whose function or class it
exercises and asserts on (``test_system.py``: the robot's equations in ``system.py``;
``test_scene.py``: the scenes ``build_scene`` composes, their geometry and initial state);
a typed error for bad input sits with the module that checks that input. Two files are
not named after a module:

* ``test_stability.py``: stiff and extreme cases of the whole simulator, the fast cases of
  ``benchmarks/validation/stability.py`` run through its ``run_case``; each needs scene,
  equations, contact and integrator together, so no single module owns them.
* ``benchmarks/test_entry_points.py``: that every benchmark module imports and its command
  line parses, and that the suites of ``python -m benchmarks`` name existing modules. The
  benchmarks themselves are timed or long runs, which the tests do not run.

``physics/test_contact.py::test_component_signs`` checks the signs of the spring, contact and
gravity forces together.

The fixtures ``thesis`` and ``cantilever_gravity`` are the scenes of those names, built once
per session; tests must not modify them.

``make test`` runs every test. ``pytest -m "not slow"`` is the fast tier: tests marked
``slow`` take more than ~1.5 s each once the numba kernels are compiled.
"""

import subprocess
import sys
import textwrap

import pytest

from cilia_gym import build_scene
from cilia_gym.solver import is_cached
from cilia_gym.system import integrate_robot_into


def pytest_report_header(config):
    if is_cached(integrate_robot_into):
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


_INTERRUPTED_LOOP = """
import faulthandler, os, signal, threading, time
faulthandler.enable()
# a process that a non-interactive shell starts in the background inherits SIGINT as
# ignored, and Python then installs no KeyboardInterrupt handler: the Ctrl-C would be lost
signal.signal(signal.SIGINT, signal.default_int_handler)
{setup}
step()  # compiles or loads the kernels before the clock starts
threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT)).start()
steps = 0
deadline = time.monotonic() + 120.0
try:
    while time.monotonic() < deadline:
        step()
        steps += 1
    print("no KeyboardInterrupt within 120 s after", steps, "steps", flush=True)
    raise SystemExit(3)
except KeyboardInterrupt:
    print("interrupted after", steps, "steps", flush=True)
step()
print("stepped again", flush=True)
"""


@pytest.fixture
def run_interrupted():
    """Run ``setup`` (Python code that defines ``step()``) in a fresh process, call
    ``step()`` in a loop, send that process a SIGINT (Ctrl-C) 0.5 s into the loop and call
    ``step()`` once more after the ``KeyboardInterrupt``: the ``CompletedProcess`` (a crash
    shows as a negative return code and faulthandler's traceback on stderr, a lost signal as
    return code 3 after 120 s)."""
    def run(setup: str) -> subprocess.CompletedProcess:
        script = _INTERRUPTED_LOOP.format(setup=textwrap.dedent(setup))
        return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    return run
