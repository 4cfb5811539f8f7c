# dastar — every command the README, CI and developers use. `make help` lists them.
.DEFAULT_GOAL := help
SHELL := /bin/bash

VENV    ?= .venv
PYTHON  ?= python3
PY      := $(VENV)/bin/python
DATA    ?= ../shared/data/voxel-benchmarks
CARGO   ?= cargo

.PHONY: help run test test-rust test-python test-stubs test-wheel python wheel lint fmt bench bench-build ci verify-benchmarks verify-flight verify-city-flights fuzz clean

help: ## List the targets
	@grep -hE '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-18s %s\n", $$1, $$2}'

run: ## The main job: plan, smooth, certify and fly A* and DA* on the paper's default scene (writes dastar-out/)
	$(CARGO) run --release --bin dastar -- fly --out dastar-out

test: test-rust test-python test-stubs test-wheel ## Every Rust and Python test (installs what it needs)

test-rust: ## Rust unit, property, integration and doc tests
	$(CARGO) test --workspace --exclude dastar-py

$(VENV)/.installed: crates/py/pyproject.toml Makefile
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet "maturin>=1.16,<2" "numpy>=2,<3" "pytest>=8" "hypothesis>=6" "mcap>=1.2,<2" "mcap-protobuf-support>=0.5" \
		"pandas>=2" "pyarrow>=14" "tqdm>=4.60" "ray>=2.40" "matplotlib>=3.8" "mypy>=1.10" "scipy>=1.13" \
		"pyoctomap==1.2.2" "plyfile>=1.1" "pypcd4>=1.5" "laspy>=2.7" "lazrs>=0.6" "trimesh>=4,<6" "rtree>=1" "mapbox-earcut>=1" "shapely>=2,<3" "pyproj>=3"
	touch $@

python: $(VENV)/.installed ## Build dastar_rs into the local virtualenv (.venv)
	VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH \
		$(VENV)/bin/maturin develop --quiet --release -m crates/py/Cargo.toml

test-python: python ## Python tests of dastar_rs (pytest + hypothesis)
	$(PY) -m pytest crates/py/tests -q

test-stubs: python ## The .pyi stubs against the built module (mypy stubtest)
	$(PY) -m mypy.stubtest dastar_rs

WHEEL_VENV ?= .venv-wheel

wheel: $(VENV)/.installed ## The abi3 wheel of dastar_rs into dist/ (release; reuses the build of `make python`)
	rm -f dist/dastar_rs-*.whl
	VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH \
		$(VENV)/bin/maturin build --quiet --release -m crates/py/Cargo.toml --out dist

test-wheel: wheel ## Installs the wheel into a fresh venv holding only numpy and runs the README's Python there
	rm -rf $(WHEEL_VENV)
	$(PYTHON) -m venv $(WHEEL_VENV)
	$(WHEEL_VENV)/bin/python -m pip install --quiet "numpy>=2,<3" dist/dastar_rs-*.whl
	cd /tmp && $(abspath $(WHEEL_VENV))/bin/python $(abspath crates/py/tests/wheel_smoke.py) $(abspath README.md)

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

FUZZ_SECONDS ?= 60
FUZZ_TARGETS = $(sort $(basename $(notdir $(wildcard fuzz/fuzz_targets/*.rs))))

fuzz: ## Every fuzz target for FUZZ_SECONDS each (cargo fuzz + libFuzzer; installs cargo-fuzz)
	command -v cargo-fuzz >/dev/null || $(CARGO) install cargo-fuzz --locked
	set -e; for t in $(FUZZ_TARGETS); do \
		echo "== fuzz $$t ($(FUZZ_SECONDS) s)"; \
		RUSTC_BOOTSTRAP=1 $(CARGO) fuzz run --fuzz-dir fuzz $$t -- \
			-max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=4096 -print_final_stats=1; \
	done

verify-flight: ## Every follower (all four Table-4 variants) keeps the UAV radius on 100 random scenes, release build
	$(CARGO) test --release --test it -- --ignored --nocapture every_follower_keeps_the_uav_radius_on_100

verify-city-flights: ## plan_path and fly on 100 random city queries at least 500 m apart (seeds 0-4), release build
	$(CARGO) test --release --test it -- --ignored --nocapture city_flights_100

ci: lint test bench-build ## What CI runs

clean: ## Remove build outputs and the virtualenv
	$(CARGO) clean
	rm -rf $(VENV) $(WHEEL_VENV) dist
