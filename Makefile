# Two entry points (README): `make run` (main job on its defaults) and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test lint derive bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/geoflap reproduce --out results/ross2006

test: $(STAMP)
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q

derive: $(STAMP)
	$(VENV)/bin/geoflap derive

bench: $(STAMP)
	$(PY) experiments/bench_displacement.py
	$(PY) experiments/bench_evaluate.py

clean:
	rm -rf $(VENV) results .pytest_cache
