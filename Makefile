# `make test` and `make demo` create .venv when it is missing, install graspbo into it, then run.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: test test-fast typecheck demo bench lint clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev,dask,service,dashboard-test]'
	touch $(STAMP)

THREADS := OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1

test: $(STAMP)
	$(THREADS) $(BIN)/python -m pytest -q

# Everything but the tests marked slow (long simulations and optimizations, subprocess runs).
test-fast: $(STAMP)
	$(THREADS) $(BIN)/python -m pytest -q -m "not slow"

# Settings in pyproject.toml ([tool.mypy]): strict on bo, grasp, objective and store.
typecheck: $(STAMP)
	$(BIN)/mypy src

lint: $(STAMP)
	$(BIN)/ruff check src tests bench scripts examples

demo: $(STAMP)
	$(BIN)/graspbo demo

# The grasp benchmark writes docs/benchmarks.md (and docs/images/bench_*.png); its dense search and
# completed runs are cached under out/bench/, so a rerun with the same code only redoes the rest.
bench: $(STAMP)
	$(BIN)/python -m pip install -q -e '.[dev,compare]'
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=bench \
		$(BIN)/python -m grasp_peers --output docs/benchmarks.md
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 $(BIN)/python bench/bo_engine.py
	OMP_NUM_THREADS=1 $(BIN)/python bench/sim.py
	OMP_NUM_THREADS=1 $(BIN)/python bench/grasp_metrics.py

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache build dist
