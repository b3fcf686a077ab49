PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# pytest-xdist workers for the test targets: one per core; `make test JOBS=0` runs in one process
JOBS ?= auto

.PHONY: run test test-slow bench certificates clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/kinecert check examples/

test: $(STAMP)
	HYPOTHESIS_PROFILE=ci $(BIN)/python -m pytest -q -n $(JOBS) --dist loadfile

test-slow: $(STAMP)
	HYPOTHESIS_PROFILE=thorough $(BIN)/python -m pytest -q -n $(JOBS) --dist loadfile -m "slow or not slow" tests/properties
	HYPOTHESIS_PROFILE=ci $(BIN)/python -m pytest -q -n $(JOBS) --dist loadfile -m slow tests/unit tests/cli tests/golden tests/adversarial

bench: $(STAMP)
	$(BIN)/python -m pip install -q -e '.[test,bench]'
	$(BIN)/python benchmarks/run_all.py

certificates: $(STAMP)
	$(BIN)/kinecert check examples/ --out certificates/catalog --quiet

clean:
	rm -rf $(VENV) kinecert-out
