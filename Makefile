# Two commands a newcomer needs (README "Quick start"):
#   make lab    install into .venv and open JupyterLab on notebooks/
#   make test   install into .venv and run the whole test suite
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
PORT   ?= 8888
STAMP  := $(VENV)/.installed

.PHONY: lab test install lint format bench bench-widgets doctor clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

lab: $(STAMP)
	$(BIN)/python -m rlnotes lab --port $(PORT)

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks $(wildcard notebooks/*.ipynb)
	$(BIN)/ruff format --check src tests benchmarks

format: $(STAMP)
	$(BIN)/ruff format src tests benchmarks
	$(BIN)/ruff check --fix src tests benchmarks

# Two workers (the CI machine has 2 cores): one runs the browser suite (one JupyterLab, one
# Chromium), both share the unit tests and the notebooks (each notebook in one worker).
test: lint
	$(BIN)/python -m pytest -n 2 --dist loadgroup

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

bench-widgets: $(STAMP)
	$(BIN)/python benchmarks/widgets.py

doctor: $(STAMP)
	$(BIN)/python -m rlnotes doctor

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .hypothesis
