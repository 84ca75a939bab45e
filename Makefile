# Two commands a newcomer needs (README "Quick start"):
#   make lab    install into .venv and open JupyterLab on notebooks/
#   make test   install into .venv and run the whole test suite
# For a course: make student (build/student/), make site (build/site/), make headers.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
PORT   ?= 8888
STAMP  := $(VENV)/.installed

.PHONY: lab test install lint format bench bench-widgets doctor clean student site headers notebooks

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	@# uv (from PyPI, into the venv) resolves and installs the ~120 packages in about 5 s;
	@# pip takes 20-45 s here, most of it asking the index one package at a time
	$(BIN)/python -m pip install --quiet uv
	$(BIN)/uv pip install --quiet --python $(BIN)/python -e '.[test,handout]'
	@# byte-compile on every core, once (where PYTHONDONTWRITEBYTECODE is set, no process
	@# would ever write a .pyc); skip the few files of old Python syntax some packages ship
	$(BIN)/python -m compileall -q -j 0 $(VENV)/lib >/dev/null || true
	touch $(STAMP)

install: $(STAMP)

lab: $(STAMP)
	$(BIN)/python -m rlnotes lab --port $(PORT)

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks tools $(wildcard notebooks/*.ipynb)
	$(BIN)/ruff format --check src tests benchmarks tools

format: $(STAMP)
	$(BIN)/ruff format src tests benchmarks tools
	$(BIN)/ruff check --fix src tests benchmarks tools

# Two workers (the CI machine has 2 cores): one runs the browser suite (one JupyterLab, one
# Chromium), both share the unit tests and the notebooks (each notebook in one worker). The
# browser suite is the longest, so it starts first (tests/offline.py orders it first; xdist's
# reorder by size would put the notebooks first and start it some 25 s late).
test: lint
	$(BIN)/python -m pytest -n 2 --dist loadgroup --no-loadscope-reorder

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

bench-widgets: $(STAMP)
	$(BIN)/python benchmarks/widgets.py

# Course handouts (README "For a course"); both write under build/ (ignored by git).
student: $(STAMP)
	$(BIN)/python -m tools.handout student

site: $(STAMP)
	$(BIN)/python -m tools.handout site

headers: $(STAMP)
	$(BIN)/python -m tools.notebook_header

# Re-execute the notebooks in place (fresh kernel, top to bottom) after changing one.
notebooks: $(STAMP)
	$(BIN)/python -m tools.execute_notebooks $(NB)

doctor: $(STAMP)
	$(BIN)/python -m rlnotes doctor

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .hypothesis
