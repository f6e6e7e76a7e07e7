# aeroflut: set-up, tests, figures, benchmark.  `make install` then `make test`.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
# the exact versions development and CI install (`make lock` refreshes it)
LOCK   := requirements/dev.txt
# the venv of `make test-latest`: the newest releases the ranges of pyproject.toml admit
LATEST := .venv-latest
# pytest's workers: one per core
PYTEST := pytest -q -n auto

.PHONY: install test test-all test-latest lock lint figures bench clean

install:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --no-deps -r $(LOCK)
	$(BIN)/pip install -q --no-deps --no-build-isolation -e .
	$(BIN)/pip check
	$(BIN)/python -m compileall -q aeroflut  # bytecode once: where Python writes none (PYTHONDONTWRITEBYTECODE), every command compiled the package
	$(BIN)/python -c "from aeroflut.numerics import kernels; kernels.warm_up()"  # compile numba kernels once

# the working-day suite: every test but those marked slow
test: lint
	$(BIN)/$(PYTEST) -m "not slow"

# every test (CI runs this)
test-all: lint
	$(BIN)/$(PYTEST)

# the whole suite against today's newest releases, in a venv of its own: drift shows here
# before users find it
test-latest:
	rm -rf $(LATEST)
	$(PYTHON) -m venv $(LATEST)
	$(LATEST)/bin/pip install -q --upgrade pip
	$(LATEST)/bin/pip install -q --upgrade -e ".[dev,cluster]"
	$(LATEST)/bin/pip list --format=freeze | grep -iE '^(numpy|scipy|numba|pandas|matplotlib)='
	$(LATEST)/bin/python -c "from aeroflut.numerics import kernels; kernels.warm_up()"
	$(LATEST)/bin/$(PYTEST)

# re-resolve the lock to the newest releases, for every supported Python (>= 3.10)
lock:
	$(BIN)/pip install -q uv
	$(BIN)/uv pip compile pyproject.toml --extra dev --extra cluster --universal \
		--python-version 3.10 --upgrade --quiet -o $(LOCK)

lint:
	$(BIN)/ruff check aeroflut tests benchmarks

figures:
	$(BIN)/aeroflut figures --out results/ --overwrite
	$(BIN)/aeroflut study configs/studies/tailoring.yaml --out results/ --overwrite
	$(BIN)/aeroflut study configs/studies/store_position.yaml --out results/ --overwrite
	$(BIN)/aeroflut study configs/studies/taper.yaml --out results/ --overwrite
	$(BIN)/aeroflut boundary configs/goland.yaml --altitude 0:15000:16 --dive-speed 100 \
		--dive-mach 0.45 --set aero.compressibility=prandtl-glauert --set structure.damping=0.02 \
		--out results/goland_boundary.csv --plot results/goland_boundary.png --overwrite
	$(BIN)/aeroflut optimize configs/studies/optimal_tailoring.yaml --out results/optimal_tailoring \
		--quiet --overwrite

# the cost tables, then the sweep's cost growth (fresh `aeroflut sweep` processes)
bench:
	$(BIN)/python -m compileall -q aeroflut  # the start-up a user has after `make install`, also where modules changed since
	$(BIN)/python -m benchmarks.bench
	$(BIN)/python -m benchmarks.growth

clean:
	rm -rf $(VENV) $(LATEST) .pytest_cache build *.egg-info
