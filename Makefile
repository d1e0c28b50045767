# Two entry points (README): `make run` (main job on its defaults) and `make test`;
# `make docs` builds the documentation site into site/ (warnings are errors).
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.docs-installed

.PHONY: run test docs lint derive bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/geoflap reproduce --out results/ross2006

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q -n 2

$(DOCS_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -e '.[docs]'
	touch $(DOCS_STAMP)

docs: $(DOCS_STAMP)
	$(VENV)/bin/mkdocs build --strict

derive: $(STAMP)
	$(VENV)/bin/geoflap derive

bench: $(STAMP)
	$(PY) experiments/bench_displacement.py
	$(PY) experiments/bench_evaluate.py

clean:
	rm -rf $(VENV) results site .pytest_cache
