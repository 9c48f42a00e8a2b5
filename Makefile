# Set-up and everyday commands. Each target creates its own virtual environment (.venv).
PY ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: install run test test-slow bench report docs clean

# The package is compiled to bytecode once here: an editable install leaves that to the first
# import, which never writes it where PYTHONDONTWRITEBYTECODE is set (then every command
# recompiles the package at its start: 0.1-0.15 s of `rfbi run`).
$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q -e '.[test]'
	$(BIN)/python -m compileall -q rfbi_cli
	touch $@

install: $(STAMP)

## the main job on the embedded default case: the paper's friction study (Figures 4-5)
run: $(STAMP)
	$(BIN)/rfbi sweep studies/friction.yaml --out results/friction
	@echo "== the worst (max) peak disk acceleration over the friction coefficients, by T_s and configuration"
	$(BIN)/rfbi show results/friction --rows building.period --columns configuration --value peak_disk_acc_g --stat max
	@echo "== the rotor's threshold speed of instability and its margin to the running speed"
	$(BIN)/rfbi eigen --rpm 500:3000 --out results/eigen-rotor.parquet --campbell results/campbell-rotor.csv --quiet

## the default (fast) test suite, on TEST_JOBS processes (pytest-xdist; 0 runs it in this process)
TEST_JOBS ?= 2
test: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow" -n $(TEST_JOBS) --dist worksteal

## every test, the slow studies included
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_JOBS) --dist worksteal

## the benchmark suite (several minutes; writes bench/results.json)
bench: $(STAMP)
	$(BIN)/python bench/run.py

## the paper reproduced: every study and the eigen analysis (resumed from results/report/), figures and findings
report: $(STAMP)
	$(BIN)/rfbi report studies/ --out docs/paper-reproduction/

## the documentation site: generated reference pages, then MkDocs (strict) into site/
docs: $(STAMP)
	$(BIN)/python docs/gen_reference.py
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

clean:
	rm -rf $(VENV) results .pytest_cache site
