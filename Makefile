# litholab: two commands on a fresh machine -- `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

# Landlab's OpenMP kernels slow down badly on a busy 2-core machine.
export OMP_NUM_THREADS ?= 1
# numba caches its compiled kernels beside the package's sources (__pycache__), where every
# process that imports litholab finds them: make demo, make test and a user's own scripts.

.PHONY: venv demo test lint docs verify verify-quick bench clean

venv: $(STAMP)

# The install prints one line per step; pip's full output goes to $(VENV)/install.log.
INSTALL_LOG := $(VENV)/install.log

$(STAMP): pyproject.toml
	@echo "setting up $(VENV) (log: $(INSTALL_LOG))"
	@$(PYTHON) -m venv $(VENV)
	@$(PY) -m pip install --upgrade pip > $(INSTALL_LOG) 2>&1 || { tail -20 $(INSTALL_LOG); exit 1; }
	@$(PY) -m pip install -e ".[test]" >> $(INSTALL_LOG) 2>&1 || { tail -20 $(INSTALL_LOG); exit 1; }
	@echo "installed litholab and its dependencies"
	@if $(PY) -m pip install -e ".[fast]" >> $(INSTALL_LOG) 2>&1; then \
		echo "installed the optional fast back end (pypardiso)"; \
	else \
		echo "the optional fast back end (pypardiso) did not install; SuperLU will be used (see $(INSTALL_LOG))"; \
	fi
	@touch $(STAMP)

demo: $(STAMP)
	$(PY) -m litholab.cli run default --out out --overwrite

test: lint
	$(PY) -m pytest -m "not slow" -n 2 -q

lint: $(STAMP)
	$(VENV)/bin/ruff check .

# The API reference and the Markdown pages of docs/ -> out/docs (a warning is an error).
# The docs extra (Sphinx and its extensions) is installed into $(VENV) the first time.
DOCS_STAMP := $(VENV)/.installed-docs

$(DOCS_STAMP): $(STAMP)
	@echo "installing the docs extra into $(VENV) (log: $(INSTALL_LOG))"
	@$(PY) -m pip install -e ".[docs]" >> $(INSTALL_LOG) 2>&1 || { tail -20 $(INSTALL_LOG); exit 1; }
	@touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	$(VENV)/bin/sphinx-build -W --keep-going -b html docs out/docs

verify: $(STAMP)
	$(PY) -m pytest -m slow -q
	$(PY) -m litholab.cli verify --json out/verify.json --plot out/verify

verify-quick: $(STAMP)
	$(PY) -m litholab.cli verify --quick --json out/verify-quick.json --plot out/verify-quick

bench: $(STAMP)
	$(PY) -m litholab.cli bench --json out/bench.json

clean:
	rm -rf out .pytest_cache docs/reference/generated
	find litholab -name '*.nbi' -o -name '*.nbc' | xargs rm -f
