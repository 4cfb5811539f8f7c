# dastar — every command the README, CI and developers use. `make help` lists them.
.DEFAULT_GOAL := help
SHELL := /bin/bash

VENV    ?= .venv
PYTHON  ?= python3
PY      := $(VENV)/bin/python
DATA    ?= ../shared/data/voxel-benchmarks
CARGO   ?= cargo

.PHONY: help run test test-rust test-python python lint fmt bench bench-build ci verify-benchmarks clean

help: ## List the targets
	@grep -hE '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-18s %s\n", $$1, $$2}'

run: ## The main job: plan, smooth, certify and fly A* and DA* on the paper's default scene (writes dastar-out/)
	$(CARGO) run --release --bin dastar -- fly --out dastar-out

test: test-rust test-python ## Every Rust and Python test (installs what it needs)

test-rust: ## Rust unit, property, integration and doc tests
	$(CARGO) test --workspace --exclude dastar-py

$(VENV)/.installed: crates/py/pyproject.toml Makefile
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "maturin>=1.16,<2" "numpy>=2,<3" "pytest>=8" "hypothesis>=6" "mcap>=1.2,<2" "mcap-protobuf-support>=0.5" "scipy>=1.11"
	touch $@

python: $(VENV)/.installed ## Build dastar_rs into the local virtualenv (.venv)
	VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH \
		$(VENV)/bin/maturin develop --quiet --release -m crates/py/Cargo.toml

test-python: python ## Python tests of dastar_rs (pytest + hypothesis)
	$(PY) -m pytest crates/py/tests -q

lint: ## rustfmt and clippy (warnings are errors)
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

fmt: ## Format all Rust code
	$(CARGO) fmt --all

bench: ## Criterion benchmarks (slow; not part of CI)
	$(CARGO) bench --bench planner

bench-build: ## Build the benchmarks without running them
	$(CARGO) bench --no-run

verify-benchmarks: ## Every 10th scenario of all five voxel benchmark maps (5,000 queries), release build
	$(CARGO) test --release --test it -- --ignored --nocapture every_tenth

ci: lint test bench-build ## What CI runs

clean: ## Remove build outputs and the virtualenv
	$(CARGO) clean
	rm -rf $(VENV)
