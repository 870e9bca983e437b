# The whole set-up: `make run`, `make test` and `make validate`. Each creates .venv
# when needed.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run test validate lint bench clean browser

# uv (a PyPI package) installs the same packages as pip in a fraction of the time (a fresh
# .venv here: 14-21 s against pip's 3-4 min, at load 3-7); pip when uv cannot be had
# or fails
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	{ $(BIN)/python -m pip install --quiet uv && \
	  $(BIN)/uv pip install --quiet --python $(BIN)/python -e ".[test]"; } || \
	{ echo "uv failed: installing with pip"; \
	  $(BIN)/python -m pip install --quiet --upgrade pip && \
	  $(BIN)/python -m pip install --quiet -e ".[test]"; }
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/rotorrandom figure2 --out out/figure2 --overwrite

# The summary-page tests render pages in a real browser: Debian's chromium, installed
# here when missing (as root, else through sudo).
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  echo "installing Debian's chromium for the summary-page tests"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq chromium >/dev/null; }

# `make test`: ruff and every test but the validation-grade checks marked slow, in one
# process per core (pytest-xdist). loadgroup: the tests of a file with a module fixture
# stay on one process (the fixture is built once), those of one command run too
# (tests/commands.py), and every other test goes to whichever process is free
# (tests/conftest.py). `make validate`: those slow checks (long Monte Carlo, the
# evolutionary spectrum, turbulence boxes, quadratures; tens of minutes).
test: $(STAMP) browser
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/python -m pytest -m "not slow" -n auto --dist loadgroup

validate: $(STAMP)
	$(BIN)/python -m pytest -m slow --durations=20 --timeout=3600

bench: $(STAMP)
	$(BIN)/python -m benchmarks

clean:
	rm -rf $(VENV) out .pytest_cache
