"""Benchmark: peak memory (and time) of planning across a procedural city from Python.

Builds ``Scene.city(size_m=(S, S, H), seed=0)``, voxelizes it at 1 m, inflates it by the
0.5 m UAV radius and plans corner to corner at 30.5 m altitude with the density-aware
default (``heuristic="density"``), then prints each stage's wall time and the process's peak
resident set size (``ru_maxrss``, which includes the interpreter and numpy, about 40 MB).
The 2 km × 2 km × 200 m city (800 M cells) is meant to plan in under 1 GB peak RSS.
Not part of the test suite; run one size per process so the peak is that size's alone::

    .venv/bin/python crates/py/benchmarks/city_memory.py --size 2000 --height 200
"""

from __future__ import annotations

import argparse
import resource
import time

import dastar_rs as ds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=float, default=2000.0, help="city side, metres")
    parser.add_argument("--height", type=float, default=200.0, help="city height, metres")
    parser.add_argument("--heuristic", default="density", help="planner heuristic")
    args = parser.parse_args()
    s, h = args.size, args.height
    clock = time.perf_counter()
    scene = ds.Scene.city(size_m=(s, s, h), seed=0)
    raw = scene.voxelize(1.0)
    t_voxelize = time.perf_counter() - clock
    clock = time.perf_counter()
    grid = raw.inflate(0.5)
    del raw
    t_inflate = time.perf_counter() - clock
    clock = time.perf_counter()
    planner = ds.Planner(grid, heuristic=args.heuristic)
    path = planner.plan((2.5, 2.5, 30.5), (s - 2.5, s - 2.5, 30.5))
    t_plan = time.perf_counter() - clock
    peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"city {s:g}x{s:g}x{h:g} m ({grid.shape}), voxelize {t_voxelize:.2f} s, "
        f"inflate {t_inflate:.2f} s, plan ({args.heuristic}) {t_plan:.2f} s, "
        f"{path!r}; peak RSS {peak_mib:.0f} MiB"
    )


if __name__ == "__main__":
    main()
