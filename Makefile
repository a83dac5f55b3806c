# eeslam — the two commands a newcomer needs are `make tables` and `make test`.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
export NUMBA_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1
export MPLBACKEND ?= Agg
export RAY_USAGE_STATS_ENABLED ?= 0
SEEDS ?= 3

.PHONY: install test test-slow lint bench tables audit clean

$(STAMP): pyproject.toml requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -c requirements.lock -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

lint: install
	$(BIN)/ruff check eeslam baselines tests
	$(BIN)/mypy

test: lint
	$(BIN)/pytest -q -n 2 --dist loadfile
	@# CI sweep: Env-1, one seed, every method, oracle mapping (one multirun, scored), then the gate
	rm -rf results/ci
	$(BIN)/eeslam-run -m +experiment=ci hydra.launcher.n_jobs=2; \
	  $(BIN)/eeslam-check results/ci

test-slow: install
	$(BIN)/pytest -q -m slow

bench: install
	$(BIN)/eeslam-bench

audit: install
	$(BIN)/eeslam-audit

# runs (one multirun, resumable) -> scores -> Tables 3-4 + claims -> audit -> figures -> REPORT.md
tables: install
	$(BIN)/python -m eeslam.make_tables --experiment $(or $(EXPERIMENT),paper) --seeds $(SEEDS) \
	  --workers $(or $(WORKERS),2)

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
