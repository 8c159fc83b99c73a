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

# One pytest worker a core (pytest-xdist); each worker has its own model cache (conftest.py).
WORKERS := -n auto

test: $(STAMP)
	$(THREADS) $(BIN)/python -m pytest -q $(WORKERS)

# Everything but the tests marked slow (long simulations and optimizations, subprocess runs).
test-fast: $(STAMP)
	$(THREADS) $(BIN)/python -m pytest -q $(WORKERS) -m "not slow"

# Settings in pyproject.toml ([tool.mypy]): src and bench, strict on bo, grasp, objective and
# store.
typecheck: $(STAMP)
	$(BIN)/mypy

lint: $(STAMP)
	$(BIN)/ruff check src tests bench scripts examples

demo: $(STAMP)
	$(BIN)/graspbo demo

# The grasp benchmarks: search_strategies (graspbo's gated BO against the paper's BO and every peer
# gated by rejection, and the dense limit, five objects, 20 seeds; about 65 min on 2 cores) writes
# docs/benchmarks.md; grasp_peers (the first release's un-gated comparison, throughput,
# determinism, profile) docs/bench_ungated.md and docs/images/bench_*.png.
# Finished runs are cached under out/bench/, so a rerun with the same code only does the rest.
bench: $(STAMP)
	$(BIN)/python -m pip install -q -e '.[dev,compare]'
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=bench \
		$(BIN)/python bench/search_strategies.py --seeds 20 --workers 2 --output docs/benchmarks.md
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 PYTHONPATH=bench \
		$(BIN)/python -m grasp_peers --output docs/bench_ungated.md
	OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1 $(BIN)/python bench/bo_engine.py
	OMP_NUM_THREADS=1 $(BIN)/python bench/sim.py
	OMP_NUM_THREADS=1 $(BIN)/python bench/grasp_metrics.py

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache build dist
