# fswgen — every target creates and uses the project's own virtual environment (.venv).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.fswgen-installed

.PHONY: setup test demo bench lint clean

setup: $(STAMP)

# Re-installs only when pyproject.toml changes; a second `make setup` is a no-op.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $(STAMP)

# pytest exit code 5 means "no tests collected": treat it as a failure, not a pass.
test: setup
	$(PY) -m ruff check fswgen tests
	$(PY) -m pytest -q tests; rc=$$?; \
	if [ $$rc -eq 5 ]; then echo "make test: no tests were collected" >&2; exit 1; fi; \
	exit $$rc

demo: setup
	$(VENV)/bin/fswgen simplify --kt 0.05 --kp 0.01 --json generated/kr500_2mt/report.json --markdown generated/kr500_2mt/report.md

bench: setup
	$(PY) -m pip install --quiet --disable-pip-version-check cmeel-eigen || echo "cmeel-eigen unavailable: Pinocchio is timed through its Python API"
	$(PY) tests/benchmarks/run.py

lint: setup
	$(PY) -m ruff check fswgen tests

clean:
	rm -rf $(VENV) build *.egg-info
