# litholab: two commands on a fresh machine -- `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

# Landlab's OpenMP kernels slow down badly on a busy 2-core machine.
export OMP_NUM_THREADS ?= 1
export NUMBA_CACHE_DIR ?= $(CURDIR)/.numba_cache

.PHONY: venv demo test verify verify-quick bench clean

venv: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip
	$(PY) -m pip install -e ".[test]"
	-$(PY) -m pip install -e ".[fast]"
	touch $(STAMP)

demo: $(STAMP)
	$(PY) -m litholab.cli run default --out out

test: $(STAMP)
	$(PY) -m pytest -m "not slow" -n 2 -q

verify: $(STAMP)
	$(PY) -m pytest -m slow -q
	$(PY) -m litholab.cli verify --json out/verify.json --plot out/verify

verify-quick: $(STAMP)
	$(PY) -m litholab.cli verify --quick --json out/verify-quick.json --plot out/verify-quick

bench: $(STAMP)
	$(PY) -m litholab.cli bench --json out/bench.json

clean:
	rm -rf out .numba_cache .pytest_cache
