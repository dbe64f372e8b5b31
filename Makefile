# auvmodel — set-up, demo, tests and benchmarks.  Every target creates the virtual
# environment it needs (.venv) and installs the project with all its extras (test, plot,
# control, dist; bem in .venv-bem).  `make test` runs the whole suite in .venv and the BEM
# and fast tests in .venv-bem; `make quick` runs .venv without the tests marked slow.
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

.PHONY: demo test quick bench bench-uncertainty bench-identify fixtures goldens clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip "setuptools>=64" wheel
	$(PY) -m pip install --quiet -e ".[test,plot,control,dist,logs]"
	@touch $(STAMP)

$(BEMSTAMP): pyproject.toml
	$(PYTHON) -m venv $(BEMVENV)
	$(BEMPY) -m pip install --quiet --upgrade pip "setuptools>=64" wheel
	$(BEMPY) -m pip install --quiet -e ".[test,plot,control,bem,logs]"
	@touch $(BEMSTAMP)

# The main job on the bundled example: CISCREA (seed 000) built end to end from its manifest
# (STAR-CCM+ sweeps, published CFX and pool fits, WAMIT added mass, rigid body, compensator).
demo: $(STAMP)
	$(VENV)/bin/auvmodel build $(CIS)/manifest.yaml --outdir $(OUT)
	@echo "spec: $(OUT)/CISCREA.yaml  report: $(OUT)/CISCREA_report.md"

# Every test runs at least once in an environment that can run it: the whole suite in .venv
# (the BEM solves skip there, saying why), then in .venv-bem the BEM solves and every fast
# test again under pandas 2.  Tests run on all cores (pytest-xdist); files stay whole on one
# worker in .venv-bem so that capytaine's tabulation cache has one writer at a time.
test: $(STAMP) $(BEMSTAMP)
	$(PY) -m pytest -n auto
	$(BEMPY) -m pytest -n auto --dist loadfile -m "bem or not slow"

# Everything but the tests marked slow (simulations, Monte Carlo, builds, wheels, BEM solves).
quick: $(STAMP)
	$(PY) -m pytest -n auto -m "not slow"

bench: $(STAMP) $(BEMSTAMP)
	$(PY) benchmarks/bench_parse.py
	$(PY) benchmarks/bench_help.py
	$(PY) benchmarks/bench_wamit.py
	$(PY) benchmarks/bench_batch.py
	$(PY) benchmarks/bench_uncertainty.py
	$(PY) benchmarks/bench_identify.py
	$(BEMPY) benchmarks/bench_bem.py

# 10,000 sampled 6-DOF step responses, vectorised RK4 against a loop of solve_ivp (>= 20x).
bench-uncertainty: $(STAMP)
	$(PY) benchmarks/bench_uncertainty.py

# A 30-minute 6-DOF log at 50 Hz (90,000 samples) identified: wall time and peak memory.
bench-identify: $(STAMP)
	$(PY) benchmarks/bench_identify.py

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
