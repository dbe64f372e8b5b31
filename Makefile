# auvmodel — set-up, demo, tests and benchmarks.  Every target creates the virtual
# environment it needs (.venv) and installs the project with all its extras (test, plot,
# control, dist; bem in .venv-bem).  `make test` runs the whole suite in both environments;
# `make quick` runs it in .venv without the tests marked slow, for development.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
# The bem extra (capytaine, which pins pandas < 3) gets an environment of its own, so the
# suite runs twice: pandas 3 without capytaine, pandas 2 with it.
BEMVENV ?= .venv-bem
BEMPY  := $(BEMVENV)/bin/python
BEMSTAMP := $(BEMVENV)/.installed
export CAPYTAINE_CACHE_DIR ?= $(CURDIR)/.cache/capytaine
OUT    ?= demo-out
CIS    := fixtures/ciscrea

.PHONY: demo test quick bench bench-uncertainty fixtures goldens clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip "setuptools>=64" wheel
	$(PY) -m pip install --quiet -e ".[test,plot,control,dist]"
	@touch $(STAMP)

$(BEMSTAMP): pyproject.toml
	$(PYTHON) -m venv $(BEMVENV)
	$(BEMPY) -m pip install --quiet --upgrade pip "setuptools>=64" wheel
	$(BEMPY) -m pip install --quiet -e ".[test,plot,control,bem]"
	@touch $(BEMSTAMP)

# The main job on the bundled example: CISCREA (seed 000) built end to end from its manifest
# (STAR-CCM+ sweeps, published CFX and pool fits, WAMIT added mass, rigid body, compensator).
demo: $(STAMP)
	$(VENV)/bin/auvmodel build $(CIS)/manifest.yaml --outdir $(OUT)
	@echo "spec: $(OUT)/CISCREA.yaml  report: $(OUT)/CISCREA_report.md"

test: $(STAMP) $(BEMSTAMP)
	$(PY) -m pytest
	$(BEMPY) -m pytest

# Everything but the tests marked slow (simulations, Monte Carlo, builds, wheels, BEM solves).
quick: $(STAMP)
	$(PY) -m pytest -m "not slow"

bench: $(STAMP) $(BEMSTAMP)
	$(PY) benchmarks/bench_parse.py
	$(PY) benchmarks/bench_help.py
	$(PY) benchmarks/bench_wamit.py
	$(PY) benchmarks/bench_batch.py
	$(PY) benchmarks/bench_uncertainty.py
	OMP_NUM_THREADS=1 $(BEMPY) benchmarks/bench_bem.py

# 10,000 sampled 6-DOF step responses, vectorised RK4 against a loop of solve_ivp (>= 20x).
bench-uncertainty: $(STAMP)
	$(PY) benchmarks/bench_uncertainty.py

# Regenerate the CISCREA and bad-input fixtures (deterministic) and the exact-text goldens.
fixtures: $(STAMP)
	$(PY) tools/make_fixtures.py
	$(PY) tools/make_added_mass_fixtures.py
	$(PY) tools/make_experiment_fixtures.py
	$(PY) tools/make_mesh_fixtures.py
	$(PY) tools/make_ciscrea_pool.py
	$(PY) tools/make_ciscrea_thrusters.py

goldens: $(STAMP)
	$(PY) tools/make_goldens.py

clean:
	rm -rf $(VENV) $(BEMVENV) $(OUT) bench-out build *.egg-info .pytest_cache .cache
