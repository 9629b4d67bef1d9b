# dart_drake — build, run and test entry points.
PY ?= python3.11
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run train test test-slow lint bench install clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --upgrade pip setuptools wheel

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/pip install -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

## run: the main job on its defaults (currently: scripted station motion + Meshcat HTML replay)
run: $(STAMP)
	$(BIN)/python scripts/simulate.py --object toilet/seen/000 --record out/simulate.html

## train: DART on Laptop with the committed config (a long run: hours; Ctrl-C checkpoints,
## `scripts/train.py --config configs/dart/laptop.yaml --out runs/laptop --resume` continues)
train: $(STAMP)
	$(BIN)/python scripts/train.py --config configs/dart/laptop.yaml --out runs/laptop

## test: the default suite (everything not marked slow)
test: $(STAMP)
	$(BIN)/python -m pytest -q

## test-slow: only the long tests
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

lint: $(STAMP)
	$(BIN)/ruff check .

clean:
	rm -rf $(VENV) build dist *.egg-info out
