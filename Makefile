# layline: two commands do all the set-up on a fresh machine.
#   make demo  - create .venv, install layline and everything it needs, run the main job into out/
#   make test  - the same set-up, then the whole test suite
#   make bench - every benchmark, one JSON of their figures in out/bench.json (make bench-quick: a smoke run)
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.layline-installed

.PHONY: demo test install lint bench bench-quick targets clean

$(STAMP): pyproject.toml web/package.json web/package-lock.json web/build.mjs $(wildcard web/src/*.js)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,grib]'
	npm --prefix web ci --no-audit --no-fund
	npm --prefix web run build
	touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	mkdir -p out
	$(BIN)/layline race -o out --replay
	$(BIN)/layline polar yd41 -o out/yd41-polar.csv --plot out/yd41-polar.png
	@echo "demo outputs in $(CURDIR)/out: results.nc (the race), race.html (3D replay), yd41-polar.csv and .png"

test: $(STAMP)
	$(BIN)/python -m pytest -q -rfE --durations=10

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks examples tools

bench: $(STAMP)
	$(BIN)/python -m benchmarks -o out/bench.json

bench-quick: $(STAMP)
	$(BIN)/python -m benchmarks --quick -o out/bench-quick.json

targets: $(STAMP)
	$(BIN)/python tools/write_targets.py

clean:
	rm -rf $(VENV) out build src/*.egg-info
