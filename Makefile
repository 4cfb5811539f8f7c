# dastar — every command the README, CI and developers use. `make help` lists them.
.DEFAULT_GOAL := help
SHELL := /bin/bash

VENV    ?= .venv
PYTHON  ?= python3
PY      := $(VENV)/bin/python
CARGO   ?= cargo
# The benchmark data (the MovingAI maps in voxel-benchmarks/); a relative path is from the
# repository. A test that needs missing data skips with one line naming the path, or fails under
# DASTAR_REQUIRE_DATA=1 (which .ci/run sets).
DASTAR_DATA ?= ../shared/data
export DASTAR_DATA

# The virtualenv's packages: what dastar_rs, its build, its extras and its lints need...
PY_CORE = "maturin>=1.16,<2" "numpy>=2,<3" "pytest>=8" "pytest-xdist>=3.6,<4" "hypothesis>=6" "mcap>=1.2,<2" "mcap-protobuf-support>=0.5" \
	"pandas>=2" "pyarrow>=14" "tqdm>=4.60" "ray>=2.40" "matplotlib>=3.8" "mypy>=1.10" "ruff>=0.8"
# ...and the other implementations the tests check ours against.
PY_ORACLES = "scipy>=1.13" "pyoctomap==1.2.2" "plyfile>=1.1" "pypcd4>=1.5" "laspy>=2.7" "lazrs>=0.6" "trimesh>=4,<6" \
	"rtree>=1" "mapbox-earcut>=1" "shapely>=2,<3" "pyproj>=3" \
	"rasterio>=1.4" "pymavlink>=2.4" "jsonschema>=4" "mavsdk>=4.1,<5"
# What ruff lints and format-checks.
PY_SOURCES = crates/py/python crates/py/tests crates/py/benchmarks
# The slow suites, which `make test` runs last: every benchmark map, and the Ray cluster.
SLOW_RUST = benchmarks::
SLOW_PYTHON = crates/py/tests/test_sweep_ray.py
# The checks on real files outside the repository, which only `make verify-real-maps` runs.
REAL_PYTHON = crates/py/tests/test_real_maps.py

.PHONY: help run check test test-rust test-python test-stubs test-wheel test-slow python wheel lint fmt bench bench-build ci verify-benchmarks verify-benchmarks-all verify-flight verify-city-flights verify-real-maps fuzz clean

help: ## List the targets
	@grep -hE '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-18s %s\n", $$1, $$2}'

run: ## The main job: plan, smooth, certify and fly A* and DA* on the paper's default scene (writes dastar-out/)
	$(CARGO) run --release --bin dastar -- compare --out dastar-out

check: ## Quick feedback, no Python: rustfmt, clippy and the unit and integration tests of the default members
	$(CARGO) fmt --all --check
	$(CARGO) clippy --all-targets -- -D warnings
	$(CARGO) test --lib --bins --tests

test: test-rust test-python test-stubs test-wheel test-slow ## Every Rust and Python test, the slow suites last (installs what it needs)

# The tests build in release with the whole workspace's features, which are exactly those of the
# Python module's build: the dependencies compile once for both (Cargo.toml says how).
CARGO_TEST = $(CARGO) test --release --workspace

test-rust: ## Rust unit, property, integration and doc tests (but the slow suites)
	$(CARGO_TEST) -- --skip $(SLOW_RUST)

# uv installs the virtualenv's packages: it downloads and unpacks in parallel and leaves the
# bytecode to the first import, several times faster than pip on a fresh machine. pip itself
# installs only uv.
UV := $(VENV)/bin/uv
UV_PIP := $(UV) pip install --quiet --python $(PY)

$(VENV)/.core: crates/py/pyproject.toml Makefile
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check "uv>=0.9,<1"
	$(UV_PIP) $(PY_CORE)
	touch $@

$(VENV)/.oracles: $(VENV)/.core
	$(UV_PIP) $(PY_ORACLES)
	touch $@

python: $(VENV)/.core ## Build dastar_rs (release) into the local virtualenv (.venv)
	VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH \
		$(VENV)/bin/maturin develop --quiet --uv --release -m crates/py/Cargo.toml

# The Python tests are independent of each other, so they share the cores (pytest-xdist).
PYTEST_WORKERS ?= auto

test-python: python $(VENV)/.oracles ## Python tests of dastar_rs (pytest + hypothesis; but the slow suites and the real files)
	$(PY) -m pytest crates/py/tests -q -rs -n $(PYTEST_WORKERS) --ignore=$(SLOW_PYTHON) --ignore=$(REAL_PYTHON)

test-stubs: python ## The .pyi stubs against the built module (mypy stubtest)
	$(PY) -m mypy.stubtest dastar_rs

test-slow: python ## The slow suites: every benchmark map (Rust) and the Ray cluster (Python)
	$(CARGO_TEST) --test it -- $(SLOW_RUST)
	$(PY) -m pytest $(SLOW_PYTHON) -q -rs

WHEEL_VENV ?= .venv-wheel

wheel: python ## The abi3 wheel of dastar_rs into dist/ (release; packs the build of `make python`, no second build)
	rm -f dist/dastar_rs-*.whl
	VIRTUAL_ENV=$(abspath $(VENV)) PATH=$(abspath $(VENV))/bin:$$PATH \
		$(VENV)/bin/maturin build --quiet --release -m crates/py/Cargo.toml --out dist

test-wheel: wheel ## Installs the wheel into a fresh venv holding only numpy and runs the README's Python there
	rm -rf $(WHEEL_VENV)
	$(PYTHON) -m venv $(WHEEL_VENV)
	$(WHEEL_VENV)/bin/python -m pip install --quiet "numpy>=2,<3" dist/dastar_rs-*.whl
	cd /tmp && $(abspath $(WHEEL_VENV))/bin/python $(abspath crates/py/tests/wheel_smoke.py) $(abspath README.md)

lint: $(VENV)/.core ## rustfmt, clippy and rustdoc (warnings are errors), and ruff's lints and format check on the Python
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps --quiet
	$(PY) -m ruff check $(PY_SOURCES)
	$(PY) -m ruff format --check $(PY_SOURCES)

fmt: ## Format all Rust code
	$(CARGO) fmt --all

bench: ## Criterion benchmarks (slow; not part of CI)
	$(CARGO) bench --workspace --bench planner

bench-build: ## Build the benchmarks without running them
	$(CARGO) bench --workspace --no-run

verify-benchmarks: ## Every 10th scenario of all five voxel benchmark maps (5,000 queries), release build
	$(CARGO_TEST) --test it -- --ignored --nocapture every_tenth

FUZZ_SECONDS ?= 60
FUZZ_TARGETS = $(sort $(basename $(notdir $(wildcard fuzz/fuzz_targets/*.rs))))

fuzz: ## Every fuzz target for FUZZ_SECONDS each (cargo fuzz + libFuzzer; installs cargo-fuzz)
	command -v cargo-fuzz >/dev/null || $(CARGO) install cargo-fuzz --locked
	set -e; for t in $(FUZZ_TARGETS); do \
		echo "== fuzz $$t ($(FUZZ_SECONDS) s)"; \
		RUSTC_BOOTSTRAP=1 $(CARGO) fuzz run --fuzz-dir fuzz $$t -- \
			-max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=4096 -print_final_stats=1; \
	done

# The five voxel benchmark maps, smallest first.
BENCH_MAPS ?= Simple Complex DA1 BC1 A1

verify-benchmarks-all: ## All 50,000 scenarios of the five voxel benchmark maps, default algorithm, 2 threads: a per-map table (minutes; not in CI)
	$(CARGO) build --release --bin dastar
	@set -eo pipefail; \
	echo "| map | scenarios at the listed optimum | wall, 2 threads | peak RSS |"; \
	echo "|---|---:|---:|---:|"; \
	for m in $(BENCH_MAPS); do \
		map=$(DASTAR_DATA)/voxel-benchmarks/$$m.3dmap; \
		out=$$(/usr/bin/time -f 'peak %M' target/release/dastar scen $$map $$map.3dscen --threads 2 2>&1 | grep -E 'scenarios:|^wall time|^peak'); \
		ok=$$(sed -nE 's/^([0-9]+) scenarios: ([0-9]+) match.*/\2 of \1/p' <<< "$$out"); \
		wall=$$(sed -nE 's/^wall time ([0-9.]+) s.*/\1 s/p' <<< "$$out"); \
		peak=$$(sed -nE 's/^peak ([0-9]+)/\1/p' <<< "$$out"); \
		echo "| $$m | $$ok | $$wall | $$((peak / 1024)) MB |"; \
		grep -q ', 0 do not;' <<< "$$out" || { echo "$$m: a cost differs from the listed optimum" >&2; exit 1; }; \
	done

verify-flight: ## Every follower (all four Table-4 variants) keeps the UAV radius on 100 random scenes, release build
	$(CARGO_TEST) --test it -- --ignored --nocapture every_follower_keeps_the_uav_radius_on_100

verify-city-flights: ## plan_path and fly on 100 random city queries at least 500 m apart (seeds 0-4), release build
	$(CARGO_TEST) --test it -- --ignored --nocapture city_flights_100

# Real maps people have (docs/maps.md lists them), not part of the repository: a missing file
# skips its check with one line.
DASTAR_REAL_MAPS ?= ../realdata

verify-real-maps: python $(VENV)/.oracles ## Real maps: readers against pyoctomap, laspy, pypcd4, trimesh, shapely/pyproj; dastar compare on each; release build
	DASTAR_REAL_MAPS=$(abspath $(DASTAR_REAL_MAPS)) $(CARGO_TEST) --test it -- --ignored --nocapture --test-threads 1 real_maps::
	DASTAR_REAL_MAPS=$(abspath $(DASTAR_REAL_MAPS)) $(PY) -m pytest $(REAL_PYTHON) -q -rs

ci: lint test bench-build ## What CI runs

clean: ## Remove build outputs and the virtualenv
	$(CARGO) clean
	rm -rf $(VENV) $(WHEEL_VENV) dist
