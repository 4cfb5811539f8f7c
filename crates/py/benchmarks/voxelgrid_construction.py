"""Benchmark: ``VoxelGrid(occupancy)`` construction from numpy bool arrays.

Measures how long the constructor takes to pack a ``(nx, ny, nz)`` numpy bool array into the
grid's bits, for Fortran-ordered (the grid's own flat order, ``i`` fastest) and C-ordered arrays
of the MovingAI A1 map's size (896 x 390 x 255, 89 M cells), over a few occupancy patterns:

- ``A1``: the A1 map itself (``$DASTAR_DATA/voxel-benchmarks/A1.3dmap``), if present;
- ``random 30 %``: each cell occupied with probability 0.3 (seeded);
- ``alternating``: a 3-D checkerboard, the worst case for run-based packing (every other cell);
- ``all occupied`` and ``all free``: the dense and empty extremes;
- ``random 30 %`` again at 1000 x 1000 x 89, where ``nx`` is not a multiple of 64, so the
  C-order packing writes its 64-bit words at offsets that straddle the grid's words.

Each time is the best of ``--repeat`` constructions (default 5), after one warm-up; the arrays
are built before timing. Every construction is checked against numpy's count of ``True`` cells
and the C- and Fortran-order grids against each other. Not part of the test suite.

Run from the repository root after ``make python``::

    .venv/bin/python crates/py/benchmarks/voxelgrid_construction.py [--repeat N] [--map PATH]
"""

from __future__ import annotations

import argparse
import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import numpy.typing as npt

import dastar_rs as ds

A1_SHAPE = (896, 390, 255)
# About as many cells, but nx = 1000 is not a multiple of 64: most words start mid-word.
UNALIGNED_SHAPE = (1000, 1000, 89)
# $DASTAR_DATA (default ../shared/data, relative paths from the repository), as the tests read it.
DEFAULT_MAP = Path(__file__).resolve().parents[3] / os.environ.get("DASTAR_DATA", "../shared/data") / "voxel-benchmarks/A1.3dmap"


def best_of(repeat: int, build: Callable[[], ds.VoxelGrid]) -> tuple[float, ds.VoxelGrid]:
    """The best wall time of ``repeat`` calls of ``build`` (after one warm-up), and its grid."""
    grid = build()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        grid = build()
        times.append(time.perf_counter() - t0)
    return min(times), grid


def patterns(map_path: Path) -> Iterator[tuple[str, npt.NDArray[np.bool_]]]:
    """``(name, Fortran-ordered array)`` per pattern, one at a time to bound memory."""
    if map_path.is_file():
        yield "A1", np.asfortranarray(ds.VoxelGrid.load_3dmap(map_path).occupancy)
    else:
        print(f"(skipping A1: {map_path} not found)")
    rng = np.random.default_rng(1)
    yield "random 30 %", np.asfortranarray(rng.random(A1_SHAPE) < 0.3)
    i, j, k = np.indices(A1_SHAPE, dtype=np.int32, sparse=True)
    yield "alternating", np.asfortranarray((i + j + k) % 2 == 1)
    yield "all occupied", np.ones(A1_SHAPE, dtype=bool, order="F")
    yield "all free", np.zeros(A1_SHAPE, dtype=bool, order="F")
    yield "random 30 %", np.asfortranarray(rng.random(UNALIGNED_SHAPE) < 0.3)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed constructions per case")
    parser.add_argument("--map", type=Path, default=DEFAULT_MAP, help="the A1 .3dmap file")
    args = parser.parse_args()

    print(f"VoxelGrid(occupancy), best of {args.repeat}, times in ms")
    print(f"{'pattern':<14} {'shape':<14} {'occupied':>9} {'Fortran':>9} {'C':>9}")
    for name, fortran in patterns(args.map.resolve()):
        c_order = np.ascontiguousarray(fortran)
        assert fortran.flags.f_contiguous and c_order.flags.c_contiguous
        expected = int(np.count_nonzero(fortran))
        t_f, grid_f = best_of(args.repeat, lambda occupancy=fortran: ds.VoxelGrid(occupancy))
        t_c, grid_c = best_of(args.repeat, lambda occupancy=c_order: ds.VoxelGrid(occupancy))
        assert grid_f.occupied_count == expected, (name, grid_f.occupied_count, expected)
        assert grid_f == grid_c, f"{name}: the C- and Fortran-order grids differ"
        shape = "x".join(map(str, fortran.shape))
        print(f"{name:<14} {shape:<14} {expected / fortran.size:>8.1%} {t_f * 1e3:>9.1f} {t_c * 1e3:>9.1f}")
        del fortran, c_order, grid_f, grid_c


if __name__ == "__main__":
    main()
