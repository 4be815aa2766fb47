# step-sim: every target sets itself up (venv + pinned deps) on a fresh machine.
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DIST_STAMP := $(VENV)/.installed-dist
TORCH_WHEEL := $(wildcard /opt/wheels/torch-2.13.0+cpu-cp311-*.whl)
export MUJOCO_GL ?= egl

.PHONY: setup setup-dist demo test test-slow bench lint clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	# torch pinned to the CPU build (a plain `torch` pulls a CUDA build of several GB)
	$(BIN)/pip install -q $(if $(TORCH_WHEEL),$(TORCH_WHEEL),torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu)
	$(BIN)/pip install -q -e '.[dev]'
	touch $(STAMP)

setup: $(STAMP)

# the optional Ray backend (--ray local|ADDRESS); the test suite runs its tests too
$(DIST_STAMP): $(STAMP)
	$(BIN)/pip install -q -e '.[dev,dist]'
	touch $(DIST_STAMP)

setup-dist: $(DIST_STAMP)

demo: $(STAMP)
	$(BIN)/step-sim demo --out out/demo

# loadgroup: the Ray tests share one local cluster in one worker (xdist_group "ray")
test: $(DIST_STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadgroup

test-slow: $(DIST_STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadgroup -m slow

bench: $(STAMP)
	mkdir -p out/bench
	$(BIN)/step-sim bench packing --json out/bench/packing.json
	$(BIN)/step-sim bench policy --json out/bench/policy.json
	$(BIN)/step-sim bench sim --json out/bench/sim.json
	$(BIN)/step-sim bench physics --json out/bench/physics.json

lint: $(STAMP)
	$(BIN)/ruff check step_sim tests experiments notebooks
	$(BIN)/ruff format --check step_sim tests experiments notebooks

clean:
	rm -rf $(VENV) out .pytest_cache
