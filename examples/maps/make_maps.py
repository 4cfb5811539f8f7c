"""Writes the tiny example maps of examples/maps/, one per format, each with independent
writers: the OctoMap library (pyoctomap), plyfile, pypcd4 and laspy (with lazrs for .laz).

Every file is the same little world: a 20 x 16 x 8 m block with two buildings, the ground at
z = 0, from (1, 1, 1) to (19, 15, 1) clear. Run from the repository:

    .venv/bin/python examples/maps/make_maps.py

Deterministic: the same files on every run.
"""

from pathlib import Path

import laspy
import numpy as np
import pyoctomap
from plyfile import PlyData, PlyElement
from pypcd4 import Encoding, PointCloud

HERE = Path(__file__).resolve().parent
BUILDINGS = [((6.0, 3.0, 0.0), (9.0, 11.0, 6.0)), ((12.0, 6.0, 0.0), (15.0, 15.0, 4.0))]
SIZE = (20.0, 16.0, 8.0)


def surface_points(spacing: float) -> np.ndarray:
    """Points on the ground and on the buildings' walls and roofs, `spacing` metres apart."""
    xs, ys = np.arange(0, SIZE[0], spacing) + spacing / 2, np.arange(0, SIZE[1], spacing) + spacing / 2
    ground = np.array([(x, y, 0.05) for x in xs for y in ys])
    parts = [ground]
    for (x0, y0, z0), (x1, y1, z1) in BUILDINGS:
        gx, gy, gz = (np.arange(a, b + 1e-9, spacing) for a, b in ((x0, x1), (y0, y1), (z0, z1)))
        roof = [(x, y, z1) for x in gx for y in gy]
        walls = [(x, y, z) for z in gz for x in gx for y in (y0, y1)] + [(x, y, z) for z in gz for y in gy for x in (x0, x1)]
        parts.append(np.array(roof + walls))
    return np.concatenate(parts)


def octomap(path: Path) -> None:
    """Free space everywhere the sensor 'saw', occupied ground and buildings, 0.5 m cells."""
    res = 0.5
    tree = pyoctomap.OcTree(res)
    centres = np.stack(np.meshgrid(*[np.arange(0, s, res) + res / 2 for s in SIZE], indexing="ij"), -1).reshape(-1, 3)
    for p in centres:
        inside = p[2] < 0.5 or any(all(lo[a] <= p[a] < hi[a] for a in range(3)) for lo, hi in BUILDINGS)
        tree.updateNode(p, bool(inside))
    tree.writeBinary(str(path))


def main() -> None:
    octomap(HERE / "block.bt")
    pts = surface_points(0.5)
    vertex = np.empty(len(pts), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4")])
    vertex["x"], vertex["y"], vertex["z"] = pts.T
    PlyData([PlyElement.describe(vertex, "vertex")], byte_order="<").write(HERE / "block.ply")
    PointCloud.from_xyz_points(pts.astype(np.float32)).save(HERE / "block.pcd", encoding=Encoding.BINARY_COMPRESSED)
    header = laspy.LasHeader(point_format=1, version="1.2")
    header.scales = np.array([0.001, 0.001, 0.001])
    header.offsets = np.array([0.0, 0.0, 0.0])
    las = laspy.LasData(header)
    las.x, las.y, las.z = pts.T
    las.write(HERE / "block.las")
    las.write(HERE / "block.laz", laz_backend=laspy.LazBackend.Lazrs)  # LASzip-compressed, by lazrs
    for p in sorted(HERE.glob("block.*")):
        print(f"{p.name}: {p.stat().st_size} bytes")


if __name__ == "__main__":
    main()
