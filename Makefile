# Two commands do all set-up on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

RAY_VENV := .venv-ray

.PHONY: demo test test-ray install bench clean clean-cache

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(PY) -m cilia_gym simulate thesis --out runs/thesis

test: $(STAMP)
	$(PY) -m ruff check .
	$(PY) -m pytest -q

# The optional Ray extra in its own venv (it pins gymnasium 1.2.2 and is ~2 GB), and the
# tests that need it; `make test` skips them
test-ray:
	test -x $(RAY_VENV)/bin/python || $(PYTHON) -m venv $(RAY_VENV)
	$(RAY_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(RAY_VENV)/bin/python -m pip install --quiet -e ".[test,ray]"
	$(RAY_VENV)/bin/python -m pytest -q -rs tests/envs/test_rllib.py tests/envs/test_vector.py tests/agents/test_rllib_train.py tests/agents/test_tune.py

bench: $(STAMP)
	$(PY) -m benchmarks perf

clean:
	rm -rf runs .pytest_cache

# numba does not notice edits to kernels that a cached kernel calls from another module
clean-cache:
	find cilia_gym -name "*.nbi" -delete -o -name "*.nbc" -delete
