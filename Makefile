# Entry points used by the README and by CI. Everything runs in a local virtual environment.
#   make demo       set up and run the main job end to end (ARGS="..." passes options to
#                   scripts/run_pipeline.py)
#   make test       set up, lint, and run the default test suite
#   make test-slow  the slow tests (training, long evaluations)
SHELL := /bin/bash
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
# CPU build of PyTorch (a bare `torch` requirement pulls a multi-GB CUDA build).
TORCH ?= torch==2.13.0
export MUJOCO_GL ?= egl
export MPLBACKEND ?= Agg

.PHONY: setup demo test lint test-slow wheel-check clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "$(TORCH)"
	$(PY) -m pip install --quiet -e ".[all]"
	touch $@

setup: $(VENV)/.installed

demo: setup
	$(PY) scripts/run_pipeline.py $(ARGS)

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy predictor icub_collab_env scripts

# pytest exits 5 when the selection is empty: that is not a failure.
test: lint
	$(PY) -m pytest; rc=$$?; if [ $$rc -eq 5 ]; then echo "no tests selected"; exit 0; fi; exit $$rc

test-slow: setup
	$(PY) -m pytest -m slow; rc=$$?; if [ $$rc -eq 5 ]; then exit 0; fi; exit $$rc

# Build a wheel and check that it works outside the checkout (package data included).
wheel-check: setup
	rm -rf build/wheel-check && mkdir -p build/wheel-check
	$(PY) -m pip wheel --quiet --no-deps --wheel-dir build/wheel-check .
	$(PYTHON) -m venv build/wheel-check/venv
	build/wheel-check/venv/bin/python -m pip install --quiet build/wheel-check/*.whl
	cd build/wheel-check && venv/bin/python -c "import icub_collab_env, predictor; print('wheel ok:', icub_collab_env.__file__, predictor.__file__)"
	cd build/wheel-check && venv/bin/python $(CURDIR)/scripts/smoke_installed.py

clean:
	rm -rf build dist *.egg-info .pytest_cache .ruff_cache
