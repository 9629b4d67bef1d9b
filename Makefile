# dart_drake — build, run and test entry points.
PY ?= python3.11
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run simulate train test test-slow lint bench install clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --upgrade pip setuptools wheel

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/pip install -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

## run: the main job — the committed DART Laptop policy (results/train/dart_laptop/policy.pt)
## evaluated inside the Drake diagram (PolicySystem) on 2 seen + 2 unseen instances, a success
## table with the episode seeds, and a Meshcat replay of the first episode in out/
RUN_INSTANCES := laptop/seen/000 laptop/seen/001 laptop/unseen/000 laptop/unseen/001
run: $(STAMP)
	OMP_NUM_THREADS=1 $(BIN)/python scripts/evaluate.py \
	    --checkpoint results/train/dart_laptop/policy.pt --instances $(RUN_INSTANCES) \
	    --episodes-per-instance 1 --in-diagram --record out/dart_laptop.html \
	    --out out/dart_laptop_eval.json

## simulate: the station alone: a scripted reach-and-close motion over a toilet lid
simulate: $(STAMP)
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
