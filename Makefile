# Every target works on a fresh clone: it creates and uses a local virtual environment.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# Test workers: the suite runs in parallel processes (pytest-xdist), one per core.
JOBS   ?= auto

.PHONY: install lint format test test-fast demo bench clean distclean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check semnet_cli tests bench demos
	$(BIN)/ruff format --check semnet_cli tests bench demos
	$(BIN)/mypy

format: $(STAMP)
	$(BIN)/ruff check --fix semnet_cli tests bench demos
	$(BIN)/ruff format semnet_cli tests bench demos

test: lint
	$(BIN)/python -m pytest -n $(JOBS)

# The edit loop's tier: no lint, no end-to-end scripts, no slow tests (pyproject's markers).
test-fast: $(STAMP)
	$(BIN)/python -m pytest -n $(JOBS) -m "not slow and not e2e"

demo: $(STAMP)
	PATH="$(CURDIR)/$(BIN):$$PATH" bash demos/moving_object/run.sh
	PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/python demos/negation/run.py

bench: $(STAMP)
	$(BIN)/python bench/bench.py

# What the commands of README.md, make demo, make test and make bench leave in the checkout
# (the virtual environment stays: make distclean removes it too).
clean:
	rm -rf out report bench/out build *.egg-info .pytest_cache .hypothesis .mypy_cache .ruff_cache
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV)
