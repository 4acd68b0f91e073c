# feeler — the two set-up commands. Both create .venv when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
OUT ?= report

.PHONY: run test lint bench results clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade --quiet pip

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $@ $(VENV)/.installed

## make run: the main job — reproduce both papers on the built-in synthetic data.
run: $(VENV)/.installed
	$(BIN)/feeler reproduce all --out $(OUT)

## make test: lint, then the whole test suite.
test: $(VENV)/.installed-test lint
	$(BIN)/python -m pytest src tests

lint: $(VENV)/.installed-test
	$(BIN)/ruff check src tests benchmarks

## make results: rerun every experiment behind a README number (records in docs/results/,
## each in its own process, as many at a time as there are cores: about an hour of commands
## on two cores), then render the README's result blocks from them. Only what is stale:
## `feeler results --rerun-stale`; the benchmarks too: `feeler results --benchmarks`.
results: $(VENV)/.installed
	$(BIN)/feeler results

bench: $(VENV)/.installed-test
	$(BIN)/python -m pip install --quiet -e ".[test,bench]"
	$(BIN)/python benchmarks/features.py

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache
