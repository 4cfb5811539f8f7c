"""Benchmark: ``OccupancyMap.insert_scan`` against OctoMap's ``insertPointCloud`` (pyoctomap).

One 64 × 1024 LiDAR scan (elevations -25° to +15°, 50 m range) from a street crossing of the
1 km ``Scene.city`` (seed 7): hit points by exact ray–box intersection with the buildings and
the ground, rays with no return ending 60 m out (they clear up to the range and mark nothing).
Points are rounded to float32 so both maps read exactly the same scan. At each resolution the
script times the insertion into a fresh map of each (best of ``--repeats``; both single-
threaded: OctoMap's OpenMP is held to one thread), then classifies every cell either map knows
in both and prints the agreement and the kinds of cells that differ. Not part of the test suite.

Run from the repository root after ``make python``::

    .venv/bin/python crates/py/benchmarks/occupancy_vs_octomap.py
"""

from __future__ import annotations

import os

os.environ["OMP_NUM_THREADS"] = "1"  # before OctoMap loads its OpenMP runtime

import argparse
import time

import numpy as np
import pyoctomap

import dastar_rs as ds

RANGE_M = 50.0


def city_scan(origin: np.ndarray, channels: int, azimuths: int) -> np.ndarray:
    """Hit points of the scan: nearest building or ground along each ray, else 60 m out."""
    scene = ds.Scene.city(seed=7)
    boxes = scene.boxes
    el = np.radians(np.linspace(-25.0, 15.0, channels))
    az = np.radians(np.arange(azimuths) * 360.0 / azimuths + 0.37)
    el, az = np.meshgrid(el, az, indexing="ij")
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1).reshape(-1, 3)
    inv = 1.0 / np.where(d == 0, 1e-300, d)
    t = np.full(len(d), 60.0)
    ground = d[:, 2] < 0
    t[ground] = np.minimum(t[ground], -origin[2] / d[ground, 2])
    # Only buildings within reach matter.
    near = np.all((boxes[:, :3] < origin + 60) & (boxes[:, 3:] > origin - 60), axis=1)
    for b in boxes[near]:
        t0 = (b[:3] - origin) * inv
        t1 = (b[3:] - origin) * inv
        t_in = np.minimum(t0, t1).max(1)
        t_out = np.maximum(t0, t1).min(1)
        hit = (t_in <= t_out) & (t_in > 0) & (t_in < t)
        t[hit] = t_in[hit]
    # A return lies just inside the surface it hit.
    t = np.where(t < 60.0, t + 0.01, t)
    return (origin + d * t[:, None]).astype(np.float32).astype(np.float64)


def best_of(repeats: int, run) -> tuple[float, object]:
    best, result = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        best = min(best, time.perf_counter() - start)
    return best, result


def octomap_cells(tree: pyoctomap.OcTree, res: float) -> np.ndarray:
    centres = []
    for leaf in tree.begin_leafs():
        c = np.asarray(leaf.getCoordinate(), dtype=np.float64)
        size = leaf.getSize()
        n = max(1, round(size / res))
        offsets = (np.arange(n) + 0.5) * res - size / 2
        grid = np.stack(np.meshgrid(offsets, offsets, offsets, indexing="ij"), -1).reshape(-1, 3)
        centres.append(c + grid)
    return np.concatenate(centres)


def octomap_classify(tree: pyoctomap.OcTree, points: np.ndarray) -> np.ndarray:
    out = np.empty(len(points), dtype=np.int8)
    for n, p in enumerate(points):
        node = tree.search(p)
        out[n] = -1 if node is None else int(tree.isNodeOccupied(node))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolutions", type=float, nargs="+", default=[0.2, 0.5])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--channels", type=int, default=64)
    parser.add_argument("--azimuths", type=int, default=1024)
    args = parser.parse_args()

    origin = np.array([500.3, 500.2, 12.1], dtype=np.float32).astype(np.float64)
    points = city_scan(origin, args.channels, args.azimuths)
    bounds = (*(origin - 64).tolist(), *(origin + 64).tolist())
    print(f"scan: {len(points)} points from {origin.tolist()}, range {RANGE_M} m")
    for res in args.resolutions:

        def ours_run(res: float = res) -> ds.OccupancyMap:
            m = ds.OccupancyMap(bounds, res, max_range_m=RANGE_M)
            m.insert_scan(origin, points)
            return m

        def octomap_run(res: float = res) -> pyoctomap.OcTree:
            tree = pyoctomap.OcTree(res)
            tree.insertPointCloud(points, origin, max_range=RANGE_M)
            return tree

        t_ours, ours = best_of(args.repeats, ours_run)
        t_octo, tree = best_of(args.repeats, octomap_run)
        theirs_cells = octomap_cells(tree, res)
        # One entry per cell: OctoMap's centres are float32, so the two lists are merged by
        # cell key, not by centre.
        keys = np.unique(np.floor(np.concatenate([ours.observed()[0], theirs_cells]) / res), axis=0)
        cells = (keys + 0.5) * res
        mine = ours.classify(cells)
        theirs = octomap_classify(tree, cells)
        differ = mine != theirs
        kinds = {}
        on_face = face_ends(points, keys[differ & (mine >= 0) & (theirs >= 0)], res)
        for m, t in zip(mine[differ], theirs[differ]):
            kinds[(int(m), int(t))] = kinds.get((int(m), int(t)), 0) + 1
        names = {-1: "unknown", 0: "free", 1: "occupied"}
        print(
            f"res {res} m: dastar {t_ours * 1e3:.1f} ms ({len(points) / t_ours / 1e6:.2f} M pts/s), "
            f"OctoMap {t_octo * 1e3:.1f} ms ({len(points) / t_octo / 1e6:.2f} M pts/s), "
            f"speed-up {t_octo / t_ours:.1f}x; {len(cells)} cells, agreement "
            f"{1 - differ.mean():.5%}; memory {ours.memory_bytes / 2**20:.1f} MiB vs OctoMap "
            f"{tree.memoryUsage() / 2**20:.1f} MiB"
        )
        for (m, t), n in sorted(kinds.items()):
            print(f"    {n} cells dastar {names[m]}, OctoMap {names[t]}")
        print(
            f"    of the free/occupied ones, {on_face} beside a return that lies exactly on a cell "
            "face (OctoMap keys the end point itself; dastar ends the ray in the cell it reaches "
            "the point in)"
        )


def face_ends(points: np.ndarray, keys: np.ndarray, res: float) -> int:
    """How many of the cells ``keys`` touch a return lying exactly on a face between cells."""
    count = 0
    for key in keys:
        lo, hi = key * res, (key + 1) * res
        near = np.all((points >= lo - 1e-9) & (points <= hi + 1e-9), axis=1)
        q = points[near] / res
        count += bool(np.any(np.abs(q - np.round(q)) < 1e-9))
    return count


if __name__ == "__main__":
    main()
