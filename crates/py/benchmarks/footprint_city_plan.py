"""Benchmark: the density-aware default Density-A* against octile jump point search on a city of
blocks built from a real OpenStreetMap footprint export.

The export (GeoJSON in longitude/latitude) is projected about its own centre and extruded at
``--resolution`` metres (buildings without a height get ``--default-height``), the grid is
inflated by the 0.5 m default UAV radius, and both planners search it at ground level: corner to
corner (between the free cells nearest the grid's south-west and north-east corners), from the
west edge to the east edge along the row through the buildings' centroid, and between
``--random`` seeded pairs of free ground cells at least 500 m apart.
``Planner(heuristic="density")`` is the default Density-A* (edge-cost penalties, weight 1.5);
``Planner(heuristic="octile")`` runs jump point search (``algorithm="auto"``). Each time is the
best of ``--repeat`` queries, the planner built (and its workspace allocated) beforehand. Not
part of the test suite.

Run from the repository root after ``make python``::

    .venv/bin/python crates/py/benchmarks/footprint_city_plan.py FILE.geojson [--resolution 1]
        [--default-height 10] [--repeat 2] [--random 20] [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import dastar_rs as ds

#: The UAV radius ``dastar compare`` and ``dastar plan`` use by default, m.
UAV_RADIUS_M = 0.5


def lonlat_centre(path: Path) -> tuple[float, float]:
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)

    def walk(value: object) -> None:
        nonlocal lo, hi
        if isinstance(value, list) and len(value) >= 2 and all(isinstance(v, (int, float)) for v in value):
            lo, hi = np.minimum(lo, value[:2]), np.maximum(hi, value[:2])
        elif isinstance(value, list):
            for v in value:
                walk(v)

    for feature in json.loads(path.read_text())["features"]:
        walk(feature["geometry"]["coordinates"])
    return float(lo[0] + hi[0]) / 2, float(lo[1] + hi[1]) / 2


def nearest_free(free_i: np.ndarray, free_j: np.ndarray, target: tuple[float, float]) -> tuple[int, int, int]:
    """The free ground-layer cell nearest ``target`` (i, j)."""
    n = int(np.argmin((free_i - target[0]) ** 2 + (free_j - target[1]) ** 2))
    return int(free_i[n]), int(free_j[n]), 0


def best_of(planner: ds.Planner, start: tuple[int, int, int], goal: tuple[int, int, int], repeat: int) -> ds.PlannedPath:
    best = None
    for _ in range(repeat):
        path = planner.plan_cells(start, goal)
        if best is None or path.elapsed_s < best.elapsed_s:
            best = path
    assert best is not None
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("file", type=Path)
    parser.add_argument("--resolution", type=float, default=1.0)
    parser.add_argument("--default-height", type=float, default=10.0)
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--random", type=int, default=20, help="seeded random queries besides the two fixed ones")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    origin = lonlat_centre(args.file)
    t0 = time.perf_counter()
    grid = ds.VoxelGrid.load(args.file, resolution=args.resolution, origin_lonlat=origin, default_height_m=args.default_height)
    inflated = grid.inflate(UAV_RADIUS_M)
    built = time.perf_counter() - t0
    ground = inflated.occupancy[:, :, 0]
    cells = int(np.prod(inflated.shape))
    nx, ny = ground.shape
    free_i, free_j = np.nonzero(~ground)
    taken_i, taken_j = np.nonzero(ground)
    # Corner to corner, and from the west edge to the east edge along the row through the
    # buildings' centroid, which crosses the densest blocks.
    cj = float(taken_j.mean())
    queries = {
        "corner to corner": (nearest_free(free_i, free_j, (0, 0)), nearest_free(free_i, free_j, (nx - 1, ny - 1))),
        "across the centre": (nearest_free(free_i, free_j, (0, cj)), nearest_free(free_i, free_j, (nx - 1, cj))),
    }
    rng = np.random.default_rng(args.seed)
    min_apart_cells = 500.0 / args.resolution
    while len(queries) < 2 + args.random:
        a, b = rng.integers(len(free_i), size=2)
        if np.hypot(free_i[a] - free_i[b], free_j[a] - free_j[b]) >= min_apart_cells:
            start, goal = (int(free_i[a]), int(free_j[a]), 0), (int(free_i[b]), int(free_j[b]), 0)
            queries[f"random {len(queries) - 1}"] = (start, goal)
    del ground, free_i, free_j, taken_i, taken_j
    print(
        f"{args.file.name}: {inflated.shape} cells of {args.resolution} m = {cells / 1e6:.0f} M cells, loaded and inflated in {built:.1f} s"
    )
    planners = {}
    for name, heuristic in (("DA* (density, edge costs, weight 1.5)", "density"), ("octile JPS", "octile")):
        t0 = time.perf_counter()
        planners[name] = ds.Planner(inflated, heuristic=heuristic)
        print(f"{name}: planner built in {time.perf_counter() - t0:.1f} s")
    ratios, totals = [], np.zeros(2)
    for query, (start, goal) in queries.items():
        print(f"{query}: cell {start} to cell {goal}")
        paths = []
        for name, planner in planners.items():
            path = best_of(planner, start, goal, args.repeat)
            paths.append(path)
            print(f"  {name}: {path.elapsed_s * 1e3:.1f} ms, {path.expanded} expanded, {path.generated} generated, {path.length_m:.0f} m")
        dastar, jps = paths
        ratios.append(dastar.elapsed_s / jps.elapsed_s)
        totals += (dastar.elapsed_s, jps.elapsed_s)
        print(f"  DA* / JPS time: {ratios[-1]:.2f}x; length {dastar.length_m / jps.length_m:.3f}x")
    q = np.quantile(ratios, [0.0, 0.5, 0.9, 1.0])
    print(
        f"all {len(queries)} queries: DA* {totals[0]:.2f} s, JPS {totals[1]:.2f} s, DA* / JPS {totals[0] / totals[1]:.2f}x; "
        f"per query min {q[0]:.2f}x, median {q[1]:.2f}x, p90 {q[2]:.2f}x, max {q[3]:.2f}x"
    )


if __name__ == "__main__":
    main()
