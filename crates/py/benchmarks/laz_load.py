"""Benchmark: loading a LAZ point cloud with ``VoxelGrid.load`` against ``laspy.read`` with the
lazrs backend, side by side on the same files.

laspy decompresses every point into numpy arrays (no grid); ``VoxelGrid.load`` decompresses
and bins them into cells. The files are LAZ tiles that laspy writes with lazrs at benchmark
time (seeded, airborne-like: a bumpy ground with roofs, UTM-sized coordinates), plus any real
LAZ files given with ``--file``. Each time is the best of ``--repeat`` loads (default 5) after
one warm-up. The grid is checked against numpy floor binning of laspy's points, so both sides
read the same points. ``--plain`` loads with ``resolution`` alone, for builds of ``dastar_rs``
that predate the ``ground``, ``headroom_m`` and ``units`` keywords. Not part of the test suite.

Run from the repository root after ``make python``::

    .venv/bin/python crates/py/benchmarks/laz_load.py [--repeat N] [--points N ...] [--file PATH ...]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import laspy
import numpy as np

import dastar_rs as ds

RESOLUTION_M = 1.0


def write_tile(path: Path, points: int, seed: int) -> None:
    """An airborne-like LAZ tile of ``points`` returns over 500 m x 500 m, written by laspy+lazrs."""
    rng = np.random.default_rng(seed)
    xy = rng.random((points, 2)) * 500.0
    z = 100.0 + 5.0 * np.sin(xy[:, 0] / 40.0) + np.where(rng.random(points) < 0.2, rng.random(points) * 25.0, 0.0)
    header = laspy.LasHeader(point_format=1, version="1.2")
    header.scales = np.array([0.01, 0.01, 0.01])
    header.offsets = np.array([500000.0, 5400000.0, 0.0])
    las = laspy.LasData(header)
    las.x, las.y, las.z = xy[:, 0] + 500000.0, xy[:, 1] + 5400000.0, z
    las.write(path, laz_backend=laspy.LazBackend.Lazrs)


def best_of(repeat: int, run: Callable[[], object]) -> float:
    run()
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return min(times)


def check(path: Path, options: dict[str, object]) -> None:
    """The grid holds exactly the cells of laspy's points (numpy floor binning)."""
    las = laspy.read(path, laz_backend=laspy.LazBackend.Lazrs)
    pts = np.column_stack([np.asarray(c, dtype=np.float64) for c in (las.x, las.y, las.z)])
    grid = ds.VoxelGrid.load(path, resolution=RESOLUTION_M, **options)
    origin = np.floor(pts.min(axis=0) / RESOLUTION_M) * RESOLUTION_M
    idx = np.floor((pts - origin) / RESOLUTION_M).astype(np.int64)
    shape = tuple(int(v) for v in idx.max(axis=0) + 1)
    expected = np.zeros(shape, dtype=bool)
    expected[tuple(idx.T)] = True
    assert grid.shape == shape, (grid.shape, shape)
    assert np.array_equal(grid.occupancy, expected), "the grid differs from laspy's points"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--points", type=int, nargs="*", default=[1_000_000, 4_000_000])
    parser.add_argument("--file", type=Path, nargs="*", default=[])
    parser.add_argument("--plain", action="store_true")
    args = parser.parse_args()
    # The binning alone: no ground fill, coordinates as they are.
    options: dict[str, object] = {} if args.plain else {"ground": "none", "units": "metres"}
    exact = options if args.plain else {**options, "headroom_m": 0.0}
    with tempfile.TemporaryDirectory() as tmp:
        files = list(args.file)
        for n, points in enumerate(args.points):
            path = Path(tmp) / f"tile_{points}.laz"
            write_tile(path, points, seed=n)
            files.append(path)
        print(f"{'file':<28} {'points':>10} {'laspy+lazrs':>12} {'dastar load':>12} {'ratio':>6}")
        for path in files:
            count = laspy.open(path).header.point_count
            laspy_s = best_of(args.repeat, lambda path=path: laspy.read(path, laz_backend=laspy.LazBackend.Lazrs))
            ours_s = best_of(args.repeat, lambda path=path: ds.VoxelGrid.load(path, resolution=RESOLUTION_M, **options))
            check(path, exact)
            print(f"{path.name:<28} {count:>10} {laspy_s:>11.3f}s {ours_s:>11.3f}s {ours_s / laspy_s:>5.2f}x")


if __name__ == "__main__":
    main()
