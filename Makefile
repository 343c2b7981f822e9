# Set-up is part of every target: a fresh clone needs only python3 (3.10+) with venv and pip.
# `make demo` installs stridyn and MuJoCo (its last step runs a study on MuJoCo); `make test` adds the
# test extras (pytest, hypothesis, mujoco, playwright, ...). Both compile the numba kernels first
# (`stridyn warmup`), so that no call inside pays a first-call compilation; the caches live beside the
# sources and in the venv's cache folder.
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.stridyn-installed
TEST_STAMP := $(VENV)/.stridyn-test-installed
# The generated equations' cache (stridyn.symbolic) inside the venv, unless the caller chose one.
export STRIDYN_CACHE_DIR ?= $(abspath $(VENV))/cache/stridyn
# Two pytest workers (pytest-xdist) on the 2-core machines this project runs on (PYTEST_WORKERS=0: one
# process); --dist loadfile keeps each test file on one worker, so a module's shared fixtures (a
# regenerated demo, a loaded robot) are built once, not once per worker.
PYTEST_WORKERS ?= 2
PYTEST_ARGS ?=

.PHONY: demo test warmup bench thorough errata clean

$(PY):
	python3 -m venv $(VENV)

$(STAMP): $(PY) pyproject.toml
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e .
	touch $(STAMP)

$(TEST_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(TEST_STAMP)

warmup: $(STAMP)  ## compile and cache the numba kernels (a fresh environment: minutes; then seconds)
	$(VENV)/bin/stridyn warmup

PEERS_STAMP := $(VENV)/.stridyn-peers-installed

$(PEERS_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -e '.[peers]'
	touch $(PEERS_STAMP)

demo: warmup $(PEERS_STAMP)  ## reproduce both papers (figures -> docs/figures, scenes -> stridyn-out/), then STriDER's posture change observed in MuJoCo (stridyn-out/mujoco/)
	$(VENV)/bin/stridyn reproduce --figures docs/figures
	$(VENV)/bin/stridyn study mujoco-strider -o stridyn-out/mujoco

test: $(TEST_STAMP) warmup  ## the test suite (CI runs this)
	$(PY) -m pytest -n $(PYTEST_WORKERS) --dist loadfile $(PYTEST_ARGS)

thorough: $(TEST_STAMP) warmup  ## property-based tests with >= 10 000 examples per property
	$(PY) -m pytest tests --hypothesis-profile=thorough -q $(PYTEST_ARGS)

bench: $(STAMP) warmup  ## full benchmark run; results in benchmarks/results.json and results_scaling.png
	$(PY) -m pip install --quiet -e '.[peers]'
	$(VENV)/bin/stridyn bench --json benchmarks/results.json

errata: $(STAMP)  ## regenerate docs/errata/
	$(VENV)/bin/stridyn errata wright --out docs/errata
	$(VENV)/bin/stridyn errata strider --out docs/errata

clean:
	rm -rf $(VENV) build dist .pytest_cache .hypothesis
