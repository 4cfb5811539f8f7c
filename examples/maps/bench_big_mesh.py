"""Loads a 1.3 M-triangle mesh (trimesh icosphere, subdivisions 8, radius 50 m) from binary STL,
binary PLY and OBJ at 1 m cells, each in a fresh process, and prints the file size, the load
time and the process's peak resident memory (before and after the load) in MB.

    .venv/bin/python examples/maps/bench_big_mesh.py

Not a test: a measurement for docs/performance.md (the readers keep the vertices and faces,
not the file).
"""

import tempfile
from pathlib import Path

from load_probe import load_in_fresh_process


def main() -> None:
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=8, radius=50.0)
    print(f"{len(sphere.faces)} triangles, {len(sphere.vertices)} vertices")
    with tempfile.TemporaryDirectory() as tmp:
        for name in ["big.stl", "big.ply", "big.obj"]:
            path = Path(tmp) / name
            sphere.export(path)
            r = load_in_fresh_process(path)
            size = path.stat().st_size / 1e6
            print(
                f"{name}: file {size:.1f} MB, load {r['s']:.2f} s, peak RSS {r['rss_before']:.0f} -> "
                f"{r['rss_after']:.0f} MB, grid {tuple(r['shape'])}, {r['occupied']} occupied"
            )


if __name__ == "__main__":
    main()
