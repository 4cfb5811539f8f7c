"""Loads a 10^8-point binary PLY cloud (1.2 GB of float32 x y z, uniform in a 1000 x 1000 x 100 m
box) at 1 m cells in a fresh process and prints the file size, the load time and the
process's peak resident memory before and after the load, in MB.

    .venv/bin/python examples/maps/bench_big_cloud.py [--points N] [--dir DIR]

Not a test: a measurement for docs/performance.md. The reader streams the file twice (bounds, then
binning), so the peak should be the grid's bits and the interpreter, not the points.
The file is written in 10^7-point slices, so writing it does not hold the cloud either.
"""

import argparse
import tempfile
from pathlib import Path

import numpy as np
from load_probe import load_in_fresh_process

def write_cloud(path: Path, points: int) -> None:
    header = f"ply\nformat binary_little_endian 1.0\nelement vertex {points}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    rng = np.random.default_rng(0)
    scale = np.array([1000.0, 1000.0, 100.0], dtype=np.float32)
    with path.open("wb") as f:
        f.write(header.encode())
        done = 0
        while done < points:
            n = min(10_000_000, points - done)
            (rng.random((n, 3), dtype=np.float32) * scale).astype("<f4").tofile(f)
            done += n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=100_000_000)
    parser.add_argument("--dir", default=None, help="where to write the temporary file")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(dir=args.dir) as tmp:
        path = Path(tmp) / "big.ply"
        write_cloud(path, args.points)
        r = load_in_fresh_process(path)
        print(
            f"{path.name}: {r['points']} points, file {path.stat().st_size / 1e6:.0f} MB, load {r['s']:.2f} s, "
            f"peak RSS {r['rss_before']:.0f} -> {r['rss_after']:.0f} MB, grid {tuple(r['shape'])}, {r['occupied']} occupied"
        )


if __name__ == "__main__":
    main()
