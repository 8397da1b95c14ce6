# slt: every target installs what it needs first, so each works on a fresh Debian machine.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
YADE_PY := /usr/bin/python3.11
YADE_PYTHONPATH := /usr/lib/x86_64-linux-gnu/yade-double/py
APT_STAMP := $(VENV)/.apt-ok
PIP_STAMP := $(VENV)/.pip-ok
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: setup test test-slow calibrate bench clean

setup: $(APT_STAMP) $(PIP_STAMP)

# Debian's YADE and h5py for the rendered scripts (they run under /usr/bin/python3.11, not the venv),
# and python3-venv for the venv itself.
$(APT_STAMP):
	@mkdir -p $(VENV)
	@if OMP_NUM_THREADS=1 PYTHONPATH=$(YADE_PYTHONPATH) $(YADE_PY) -c "import yade, h5py" >/dev/null 2>&1 \
	    && $(PYTHON) -c "import ensurepip, venv" >/dev/null 2>&1; then \
	  echo "YADE, h5py and venv found"; \
	else \
	  echo "installing Debian's yade and python3-h5py"; \
	  $(SUDO) apt-get update -qq && DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq yade python3-h5py python3-venv >/dev/null; \
	fi
	@touch $@

$(PIP_STAMP): pyproject.toml
	@[ -x $(BIN)/python ] || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[test,cluster]'
	@touch $@

# The fast-profile checks (paper cross-check, loading-rate halving) take minutes each: test-slow runs them.
test: setup
	$(BIN)/python -m pytest -q -m "not slow"

test-slow: setup
	$(BIN)/python -m pytest -q -m slow

calibrate: setup
	$(BIN)/slt calibrate examples/sandstone.yaml

# run.py: per-kind costs, plans extrapolated; accuracy.py: accuracy vs time of the five tests (resumable,
# one run at a time); overhead.py: slt vs bare stepping of each test's fast run; plan_costs.py: the dry
# run's estimate of A..I,BR at fast
bench: setup
	$(BIN)/python benchmarks/run.py --out docs/benchmarks.md
	$(BIN)/python benchmarks/accuracy.py --dir slt-out/bench --markdown docs/benchmarks.md
	$(BIN)/python benchmarks/overhead.py --bench-dir slt-out/bench --markdown docs/benchmarks.md
	$(BIN)/python benchmarks/plan_costs.py --markdown docs/benchmarks.md

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
