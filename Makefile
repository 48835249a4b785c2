# bipedlab: `make demo` and `make test` work on a fresh machine with Python >= 3.10.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl

.PHONY: demo test test-slow bench firmware viewer clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip

# The compiled walking tick (src/bipedlab/native) is built against the MuJoCo and Pinocchio
# wheels installed here: build requirements first, then the package without build isolation.
BUILD_DEPS := 'setuptools>=77' wheel 'pybind11>=2.12' 'cmeel-eigen>=3.4' 'mujoco>=4.0' 'pin>=3.0' 'eiquadprog>=1.2'
NATIVE_SRC := $(wildcard src/bipedlab/native/*.cpp src/bipedlab/native/*.hpp) setup.py

$(VENV)/.installed: $(PY) pyproject.toml $(NATIVE_SRC)
	bash scripts/system-deps.sh base
	$(PY) -m pip install -q $(BUILD_DEPS)
	$(PY) -m pip install -q --no-build-isolation -e .
	touch $@

$(VENV)/.installed-test: $(PY) pyproject.toml $(NATIVE_SRC)
	bash scripts/system-deps.sh test
	$(PY) -m pip install -q $(BUILD_DEPS)
	$(PY) -m pip install -q --no-build-isolation -e '.[test]'
	touch $@

$(VENV)/.installed-bench: $(VENV)/.installed-test
	$(PY) -m pip install -q -e '.[test,bench]'
	touch $@

# The report's 3D viewer: three.js from npm, bundled once (scripts/build-viewer.sh; skipped without npm).
viewer:
	@bash scripts/build-viewer.sh

firmware:
	@if [ -f firmware/Makefile ]; then $(MAKE) -s -C firmware; fi

demo: $(VENV)/.installed firmware viewer
	$(PY) -m bipedlab.demo --out out/demo

test: $(VENV)/.installed-test firmware viewer
	@if [ -f firmware/Makefile ]; then $(MAKE) -s -C firmware test; fi
	$(PY) -m pytest -q

test-slow: $(VENV)/.installed-test firmware viewer
	$(PY) -m pytest -q -m slow

bench: $(VENV)/.installed-bench firmware
	$(PY) -m benchmarks.run

clean:
	rm -rf $(VENV) out .pytest_cache build src/bipedlab/native/*.so
	@if [ -f firmware/Makefile ]; then $(MAKE) -s -C firmware clean; fi
