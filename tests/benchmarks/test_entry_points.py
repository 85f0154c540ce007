"""benchmarks/: every benchmark module imports, its command line parses, and the standard suites
of ``python -m benchmarks`` name modules that exist (the benchmarks themselves are timed runs,
not tests: docs/speed.md)."""

import importlib
import os
import pkgutil
import runpy
import sys
from pathlib import Path

import pytest

from benchmarks.__main__ import SETS

MODULES = sorted(f"benchmarks.{group}.{info.name}" for group in SETS
                 for info in pkgutil.iter_modules(importlib.import_module(f"benchmarks.{group}").__path__))


@pytest.fixture(autouse=True)
def _environment_kept():
    """Some benchmarks set variables at import for the processes they start (ray_scaling:
    NUMBA_NUM_THREADS=1, which must precede numba's import there); here numba is running, and
    a changed NUMBA_NUM_THREADS makes its next parallel launch fail in later tests."""
    saved = os.environ.copy()
    yield
    os.environ.clear()
    os.environ.update(saved)


@pytest.mark.parametrize("name", MODULES)
@pytest.mark.filterwarnings("ignore:.*found in sys.modules:RuntimeWarning")  # runpy after the import
def test_every_benchmark_module_imports_and_its_help_parses(name, monkeypatch, capsys):
    module = importlib.import_module(name)
    if "ArgumentParser" not in Path(module.__file__).read_text():
        return  # a module without options: importing it is all there is to check without running it
    monkeypatch.setattr(sys, "argv", [name, "--help"])
    with pytest.raises(SystemExit) as exit_:
        runpy.run_module(name, run_name="__main__")
    assert exit_.value.code == 0
    assert "usage:" in capsys.readouterr().out


@pytest.mark.parametrize("group", SETS)
def test_the_standard_suites_name_runnable_modules(group):
    for name, arguments in importlib.import_module(f"benchmarks.{group}").SUITE:
        assert f"benchmarks.{group}.{name}" in MODULES
        assert callable(importlib.import_module(f"benchmarks.{group}.{name}").main)
        assert all(isinstance(argument, str) for argument in arguments)
