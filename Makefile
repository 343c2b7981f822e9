# Set-up is part of every target: a fresh clone needs only python3 (3.10+) with venv and pip.
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.stridyn-installed
PYTEST_ARGS ?=

.PHONY: demo test bench thorough errata clean

$(PY):
	python3 -m venv $(VENV)

$(STAMP): $(PY) pyproject.toml
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)  ## reproduce both papers on the bundled robots (figures -> docs/figures, scenes -> stridyn-out/)
	$(VENV)/bin/stridyn reproduce --figures docs/figures

test: $(STAMP)  ## the test suite (CI runs this)
	$(PY) -m pytest $(PYTEST_ARGS)

thorough: $(STAMP)  ## property-based tests with >= 10 000 examples per property
	$(PY) -m pytest tests --hypothesis-profile=thorough -q $(PYTEST_ARGS)

bench: $(STAMP)  ## full benchmark run; results in benchmarks/results.json
	$(VENV)/bin/stridyn bench --json benchmarks/results.json

errata: $(STAMP)  ## regenerate docs/errata/
	$(VENV)/bin/stridyn errata wright --out docs/errata
	$(VENV)/bin/stridyn errata strider --out docs/errata

clean:
	rm -rf $(VENV) build dist .pytest_cache .hypothesis
