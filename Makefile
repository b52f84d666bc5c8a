# semifoot_gen: every target creates .venv and installs what it needs.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test docs derive check-generated bench clean

$(STAMP): pyproject.toml setup.py
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	@# compile the kernels into numba's cache on every core (not fatal: they compile on first use otherwise)
	$(VENV)/bin/semifoot warm || echo "semifoot warm failed: the kernels will compile on first use"
	touch $(STAMP)

## the main job: reproduce the paper into out/
run: $(STAMP)
	$(VENV)/bin/semifoot paper --out out

## the whole test suite (includes the generated-code check), one test file per core at a time
test: $(STAMP)
	$(PY) -m pytest -q -n auto --dist loadfile

## the documentation site into docs/_build/html (notebooks executed, cached; warnings are errors)
docs: $(STAMP)
	$(VENV)/bin/sphinx-build -W --keep-going -b html docs docs/_build/html

## re-derive the kernels into generated/ (deterministic; < 60 s)
derive: $(STAMP)
	$(PY) -m derive

## fail with a diff if generated/ is not what derive/ writes now
check-generated: $(STAMP)
	$(PY) -m derive --check

## throughput against lambdify/numpy baselines, measured in the same run
bench: $(STAMP)
	$(PY) bench/run.py

clean:
	rm -rf $(VENV) out build dist docs/_build docs/examples docs/reference/api.md docs/reference/generated src/*.egg-info .pytest_cache .hypothesis
