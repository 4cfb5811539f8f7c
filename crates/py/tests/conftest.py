"""Shared fixtures of the dastar_rs tests: benchmark data and the hypothesis profile."""

import os
from pathlib import Path

import pytest
from hypothesis import settings

import dastar_rs

# This file is <repo>/crates/py/tests/conftest.py, so parents[3] is the repository. The data
# folder is $DASTAR_DATA (default ../shared/data, relative paths from the repository).
REPOSITORY = Path(__file__).resolve().parents[3]
DATA_DIR = REPOSITORY / os.environ.get("DASTAR_DATA", "../shared/data") / "voxel-benchmarks"

# No example database (nothing written into the work tree) and no deadline (a first call may
# build a planner for a large grid). CI replays the same examples on every run.
settings.register_profile("dastar", database=None, deadline=None, derandomize=bool(os.environ.get("CI")))
settings.load_profile("dastar")


@pytest.fixture(scope="session")
def data_dir() -> Path:
    """The MovingAI voxel benchmarks folder. A test that needs it skips, with the path in its
    reason, when it is missing, except under ``DASTAR_REQUIRE_DATA=1`` (as in CI), where it fails."""
    if not DATA_DIR.is_dir():
        reason = f"benchmark data not found at {DATA_DIR} (set DASTAR_DATA)"
        if os.environ.get("DASTAR_REQUIRE_DATA") == "1":
            pytest.fail(f"{reason}; DASTAR_REQUIRE_DATA=1 forbids skipping")
        pytest.skip(reason)
    return DATA_DIR


@pytest.fixture(scope="session")
def simple_map(data_dir: Path) -> dastar_rs.VoxelGrid:
    """`Simple.3dmap`: 105 x 132 x 105 cells, 512 occupied."""
    return dastar_rs.VoxelGrid.load_3dmap(data_dir / "Simple.3dmap")


@pytest.fixture(scope="session")
def simple_scenarios(data_dir: Path) -> list[tuple[tuple[int, int, int], tuple[int, int, int], float]]:
    """The `(start, goal, optimal cost)` rows of `Simple.3dmap.3dscen`."""
    lines = (data_dir / "Simple.3dmap.3dscen").read_text().splitlines()
    # `version 1`, the map's name, then one `sx sy sz gx gy gz cost ratio` row per scenario.
    assert lines[0].split() == ["version", "1"]
    assert lines[1].strip() == "Simple.3dmap"
    rows = []
    for line in lines[2:]:
        fields = line.split()
        if not fields:
            continue
        assert len(fields) == 8, line
        sx, sy, sz, gx, gy, gz = map(int, fields[:6])
        rows.append(((sx, sy, sz), (gx, gy, gz), float(fields[6])))
    return rows
