# auvmodel — set-up, demo, tests and benchmarks.  Every target creates the virtual
# environment it needs and installs the project into it: .venv (pandas 3; extras test, plot,
# control, dist, logs) for the tests, .venv-bem (pandas 2 as capytaine needs; every extra,
# bem included) for the demo, the BEM tests and the user who wants every command.
# `make test` runs the whole suite in .venv and the BEM and fast tests in .venv-bem;
# `make quick` runs .venv without the tests marked slow.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
# The bem extra (capytaine, which pins pandas < 3) gets an environment of its own, so the
# suite runs twice: pandas 3 without capytaine, pandas 2 with it.  That one has every extra
# and runs every README example, the --mesh ones included: `make demo` uses it.
BEMVENV ?= .venv-bem
BEMPY  := $(BEMVENV)/bin/python
BEMSTAMP := $(BEMVENV)/.installed
export CAPYTAINE_CACHE_DIR ?= $(CURDIR)/.cache/capytaine
OUT    ?= demo-out
CIS    := fixtures/ciscrea

.PHONY: demo test quick fuzz bench bench-uncertainty bench-identify bench-scale fixtures \
	goldens clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip "setuptools>=64" wheel
	$(PY) -m pip install --quiet -e ".[test,plot,control,dist,logs]"
	@touch $(STAMP)

$(BEMSTAMP): pyproject.toml
	$(PYTHON) -m venv $(BEMVENV)
	$(BEMPY) -m pip install --quiet --upgrade pip "setuptools>=64" wheel
	$(BEMPY) -m pip install --quiet -e ".[test,plot,control,bem,logs,dist]"
	@touch $(BEMSTAMP)

# The main job on the bundled example: CISCREA (seed 000) built end to end from its manifest
# (STAR-CCM+ sweeps, published CFX and pool fits, WAMIT added mass, rigid body, compensator),
# in the environment with every extra, so that every README example runs there afterwards.
demo: $(BEMSTAMP)
	$(BEMVENV)/bin/auvmodel build $(CIS)/manifest.yaml --outdir $(OUT)
	@echo "spec: $(OUT)/CISCREA.yaml  report: $(OUT)/CISCREA_report.md"
	@echo "auvmodel on your PATH: . $(BEMVENV)/bin/activate  (or call $(BEMVENV)/bin/auvmodel)"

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

# Many more mutated inputs than `make test` runs, with the counts printed.
fuzz: $(STAMP)
	$(PY) tools/fuzz.py

# Every benchmark at the machine's default thread settings, each target checked in the run;
# all of them run, and the target fails (exit 1) after printing MISSED when any was missed.
# The parse runs in both environments (pandas 3 and pandas 2), the BEM solves in .venv-bem.
# About 3 minutes on an idle 2-core machine (171 s measured).
BENCHES := "$(PY) benchmarks/bench_parse.py" "$(BEMPY) benchmarks/bench_parse.py" \
	"$(PY) benchmarks/bench_startup.py" "$(PY) benchmarks/bench_wamit.py" \
	"$(PY) benchmarks/bench_batch.py" "$(PY) benchmarks/bench_uncertainty.py" \
	"$(PY) benchmarks/bench_identify_short.py" "$(BEMPY) benchmarks/bench_bem.py"
bench: $(STAMP) $(BEMSTAMP)
	@start=$$(date +%s); missed=""; \
	for b in $(BENCHES); do \
	  echo "== $$b"; $$b || missed="$$missed\n  $$b"; \
	done; \
	echo "make bench: $$(( $$(date +%s) - start )) s"; \
	if [ -n "$$missed" ]; then printf "MISSED in:$$missed\n"; exit 1; fi

# 10,000 sampled 6-DOF step responses, vectorised RK4 against a loop of solve_ivp (>= 20x).
bench-uncertainty: $(STAMP)
	$(PY) benchmarks/bench_uncertainty.py

# A 30-minute 6-DOF log at 50 Hz (90,000 samples) identified: wall time and peak memory
# (`make bench` runs a 5-minute log).
bench-identify: $(STAMP)
	$(PY) benchmarks/bench_identify.py

# Sweep tables of millions of rows: fit time and peak memory.
bench-scale: $(STAMP)
	$(PY) benchmarks/bench_sweep_scale.py

# Regenerate the CISCREA and bad-input fixtures (deterministic) and the exact-text goldens.
fixtures: $(STAMP)
	$(PY) tools/make_fixtures.py
	$(PY) tools/make_added_mass_fixtures.py
	$(PY) tools/make_experiment_fixtures.py
	$(PY) tools/make_mesh_fixtures.py
	$(PY) tools/make_ciscrea_pool.py
	$(PY) tools/make_ciscrea_thrusters.py
	$(PY) tools/make_example_meshes.py

goldens: $(STAMP)
	$(PY) tools/make_goldens.py

clean:
	rm -rf $(VENV) $(BEMVENV) $(OUT) bench-out build *.egg-info .pytest_cache .cache
