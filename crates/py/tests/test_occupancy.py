"""OccupancyMap: its API, and its scan updates against the OctoMap library (pyoctomap).

The same scans go into both maps at the same resolution, probabilities and range, and every
cell either map knows is classified by both. The maps agree on all but a few cells, and each
such cell is one of the kinds the tests below show on a single ray:

- a ray that ends exactly on a cell face: OctoMap leaves the cell before the face unknown
  (its traversal stops once the current cell's exit distance passes the ray length, which
  rounding makes true at the face), where dastar frees it, since the ray runs through it;
- a ray through a cell edge or corner: OctoMap steps one axis at a time and frees a side cell
  the ray only touches, where dastar steps diagonally and frees nothing the ray did not enter;
- a ray that passes within rounding of an edge or corner: OctoMap's float32 points and
  accumulated crossing distances may pick the other side of the near-tie.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import dastar_rs as ds

pyoctomap = pytest.importorskip("pyoctomap")


def octomap_classify(tree: pyoctomap.OcTree, points: np.ndarray) -> np.ndarray:
    """-1 unknown, 0 free, 1 occupied at each point, by OctoMap's own search."""
    out = np.empty(len(points), dtype=np.int8)
    for n, p in enumerate(points):
        node = tree.search(p)
        out[n] = -1 if node is None else int(tree.isNodeOccupied(node))
    return out


def octomap_cells(tree: pyoctomap.OcTree, res: float) -> np.ndarray:
    """Centres of every cell OctoMap knows, pruned leaves expanded to cells."""
    centres = []
    for leaf in tree.begin_leafs():
        c = np.asarray(leaf.getCoordinate(), dtype=np.float64)
        size = leaf.getSize()
        n = max(1, round(size / res))
        offsets = (np.arange(n) + 0.5) * res - size / 2
        grid = np.stack(np.meshgrid(offsets, offsets, offsets, indexing="ij"), -1).reshape(-1, 3)
        centres.append(c + grid)
    return np.concatenate(centres) if centres else np.zeros((0, 3))


def one_ray(origin, end, res=0.5):
    """Both maps after a single ray, and their classes at the cells either knows."""
    origin = np.asarray(origin, dtype=np.float64)
    end = np.asarray([end], dtype=np.float64)
    ours = ds.OccupancyMap((-10, -10, -10, 10, 10, 10), res)
    ours.insert_scan(origin, end)
    tree = pyoctomap.OcTree(res)
    tree.insertPointCloud(end, origin, max_range=-1.0)
    cells = np.unique(np.concatenate([ours.observed()[0], octomap_cells(tree, res)]), axis=0)
    return cells, ours.classify(cells), octomap_classify(tree, cells)


def test_the_defaults_are_octomaps() -> None:
    tree = pyoctomap.OcTree(0.5)
    m = ds.OccupancyMap((0, 0, 0, 4, 4, 4), 0.5)
    m.insert_scan((0.25, 0.25, 0.25), np.array([[3.25, 0.25, 0.25]]))
    tree.insertPointCloud(np.array([[3.25, 0.25, 0.25]]), np.array([0.25, 0.25, 0.25]))
    probe = np.array([[1.25, 0.25, 0.25], [3.25, 0.25, 0.25]])
    assert np.allclose(m.log_odds(probe), [tree.getProbMissLog(), tree.getProbHitLog()])
    for _ in range(20):
        m.insert_scan((0.25, 0.25, 0.25), np.array([[3.25, 0.25, 0.25]]))
    assert np.allclose(m.log_odds(probe), [tree.getClampingThresMinLog(), tree.getClampingThresMaxLog()])


def test_a_generic_ray_agrees_cell_for_cell() -> None:
    cells, ours, theirs = one_ray((0.13, 0.31, 0.07), (4.37, 2.91, -1.73))
    assert len(cells) > 10
    assert np.array_equal(ours, theirs)


def test_a_ray_ending_on_a_face_frees_the_cell_octomap_leaves_unknown() -> None:
    cells, ours, theirs = one_ray((0.0, 0.0, 0.0), (5.0, 0.1, 0.1))
    differ = cells[ours != theirs]
    assert differ.tolist() == [[4.75, 0.25, 0.25]]
    assert ours[ours != theirs].tolist() == [0] and theirs[ours != theirs].tolist() == [-1]
    # Both occupy the end cell, on the + side of the face.
    assert ours[np.all(cells == [5.25, 0.25, 0.25], axis=1)].tolist() == [1]


def test_a_ray_through_a_corner_frees_no_side_cell() -> None:
    # (0.25, 0.25) → (1.25, 1.25) crosses the corner (0.5, 0.5) exactly.
    cells, ours, theirs = one_ray((0.25, 0.25, 0.25), (1.25, 1.25, 0.25))
    differ = cells[ours != theirs]
    # It crosses corners again at (1, 1) and ends in (1.25, 1.25). OctoMap steps y first on
    # each tie and frees the side cells (0.25, 0.75) and (0.75, 1.25); dastar steps diagonally.
    assert differ.tolist() == [[0.25, 0.75, 0.25], [0.75, 1.25, 0.25]]
    assert theirs[ours != theirs].tolist() == [0, 0] and ours[ours != theirs].tolist() == [-1, -1]


def box_room_scan(origin: np.ndarray, rays: tuple[int, int], far: float) -> np.ndarray:
    """A LiDAR-like scan (channels × azimuths, ±15°) of a walled room with two pillars, hit
    points by exact ray–box intersection, rays that hit nothing ending `far` away; float32
    coordinates so OctoMap reads exactly the same points."""
    channels, azimuths = rays
    el = np.radians(np.linspace(-15, 15, channels))
    az = np.radians(np.arange(azimuths) * 360.0 / azimuths + 0.37)
    el, az = np.meshgrid(el, az, indexing="ij")
    d = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], -1).reshape(-1, 3)
    # Solid boxes (ray from outside) and the room (ray from inside: the exit distance).
    pillars = np.array([[3.1, -1.2, -2.0, 4.3, 0.9, 6.0], [-5.3, 2.2, -2.0, -3.9, 6.8, 3.1]])
    room = np.array([-11.7, -9.3, -1.9, 12.4, 10.1, 5.3])
    inv = 1.0 / np.where(d == 0, 1e-300, d)
    t = np.full(len(d), far)
    for b in pillars:
        t0 = (b[:3] - origin) * inv
        t1 = (b[3:] - origin) * inv
        near = np.minimum(t0, t1).max(1)
        exit_ = np.maximum(t0, t1).min(1)
        hit = (near <= exit_) & (near > 0)
        t = np.where(hit & (near < t), near, t)
    t0 = (room[:3] - origin) * inv
    t1 = (room[3:] - origin) * inv
    t = np.minimum(t, np.maximum(t0, t1).min(1))
    return (origin + d * t[:, None]).astype(np.float32).astype(np.float64)


def inside_length(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Length of each segment a→b inside the closed box [lo, hi] (0 when it misses)."""
    d = b - a
    inv = 1.0 / np.where(d == 0, 1e-300, d)
    t0 = (lo - a) * inv
    t1 = (hi - a) * inv
    inside = (d != 0) | ((a >= lo) & (a <= hi))
    tn = np.where(inside, np.minimum(t0, t1), -np.inf)
    tf = np.where(inside, np.maximum(t0, t1), -np.inf)
    tn = np.where(d == 0, np.where(inside, -np.inf, np.inf), tn)
    tf = np.where(d == 0, np.where(inside, np.inf, -np.inf), tf)
    t_near = np.clip(tn.max(1), 0, 1)
    t_far = np.clip(tf.min(1), 0, 1)
    return np.maximum(t_far - t_near, 0) * np.linalg.norm(d, axis=1)


@pytest.mark.parametrize("res", [0.25, 0.5])
def test_scans_agree_with_octomap_and_every_difference_is_explained(res: float) -> None:
    max_range = 9.0
    ours = ds.OccupancyMap((-16, -16, -4, 16, 16, 8), res, max_range_m=max_range)
    tree = pyoctomap.OcTree(res)
    origins = [np.array([0.11, 0.23, 1.37]), np.array([-2.71, 3.13, 1.93]), np.array([6.37, -3.3, 0.6])]
    segments = []
    for origin in origins:
        origin = origin.astype(np.float32).astype(np.float64)
        points = box_room_scan(origin, (16, 256), far=30.0)
        ours.insert_scan(origin, points)
        tree.insertPointCloud(points, origin, max_range=max_range)
        offset = points - origin
        dist = np.linalg.norm(offset, axis=1)
        ends = np.where((dist > max_range)[:, None], origin + offset * (max_range / dist)[:, None], points)
        segments.append((np.broadcast_to(origin, ends.shape), ends))
    a = np.concatenate([s[0] for s in segments])
    b = np.concatenate([s[1] for s in segments])

    cells = np.unique(np.concatenate([ours.observed()[0], octomap_cells(tree, res)]), axis=0)
    mine = ours.classify(cells)
    theirs = octomap_classify(tree, cells)
    agree = np.mean(mine == theirs)
    print(f"res {res}: {len(cells)} cells, agreement {agree:.5%}")
    assert agree >= 0.999

    tol = 1e-4 * res
    for c, m, t in zip(cells[mine != theirs], mine[mine != theirs], theirs[mine != theirs]):
        lo, hi = c - res / 2, c + res / 2
        depth = inside_length(a, b, np.broadcast_to(lo, a.shape), np.broadcast_to(hi, a.shape))
        grazed = depth.max() <= tol
        on_face = np.any((np.abs(b - lo) <= tol) | (np.abs(b - hi) <= tol), axis=1) & np.all((b >= lo - tol) & (b <= hi + tol), axis=1)
        if {int(m), int(t)} == {-1, 0} and grazed:
            continue  # an edge or corner touch, or a near-tie: one side cell each way
        if m == 0 and t == -1 and on_face.any():
            continue  # a ray ending on this cell's face
        pytest.fail(f"unexplained difference at {c}: ours {m}, OctoMap {t}, depth {depth.max()}")


def test_octomap_reads_our_files_with_the_same_classification(tmp_path: Path) -> None:
    m = ds.OccupancyMap((-16, -16, -4, 16, 16, 8), 0.5, max_range_m=8.0)
    origin = np.array([0.11, 0.23, 1.37])
    m.insert_scan(origin, box_room_scan(origin, (8, 128), far=30.0))
    path = tmp_path / "scan.bt"
    m.save_octomap(path)
    tree = pyoctomap.OcTree(0.5)
    assert tree.readBinary(str(path))
    centres, classes = m.observed()
    assert len(centres) == m.observed_cells > 1000
    assert np.array_equal(octomap_classify(tree, centres), classes)
    # Cells we never saw are unknown to OctoMap too.
    assert octomap_classify(tree, np.array([[15.75, 15.75, 7.75]])).tolist() == [-1]
    back = ds.OccupancyMap.load_octomap(path)
    assert back.observed_cells == m.observed_cells
    assert np.array_equal(back.classify(centres), classes)


def test_reads_trees_octomap_writes(tmp_path: Path) -> None:
    tree = pyoctomap.OcTree(0.25)
    origin = np.array([0.0, 0.0, 1.0])
    tree.insertPointCloud(box_room_scan(origin, (8, 64), far=30.0), origin, max_range=6.0)
    path = tmp_path / "theirs.bt"
    assert tree.writeBinary(str(path))
    m = ds.OccupancyMap.load_octomap(path)
    cells = octomap_cells(tree, 0.25)
    assert m.observed_cells == len(cells)
    assert np.array_equal(m.classify(cells), octomap_classify(tree, cells))


def test_memory_grows_with_what_is_seen() -> None:
    m = ds.OccupancyMap((0, 0, 0, 2000, 2000, 200), 0.5, max_range_m=30.0)
    empty = m.memory_bytes
    assert empty < 8 << 20
    for x in range(10, 1000, 40):
        origin = np.array([x + 0.3, 1000.2, 50.1])
        az = np.radians(np.arange(360))
        points = origin + np.stack([25 * np.cos(az), 25 * np.sin(az), np.full(360, -10.0)], -1)
        m.insert_scan(origin, points)
    assert m.observed_cells > 50_000
    assert m.memory_bytes < 64 << 20
    with pytest.raises(ds.InvalidInputError, match="cells"):
        m.to_grid()


def test_decay_forgets_an_obstacle_that_left() -> None:
    m = ds.OccupancyMap((0, 0, 0, 10, 10, 4), 0.5, decay_per_s=0.2)
    origin, wall = (0.25, 0.25, 0.25), np.array([[5.25, 0.25, 0.25]])
    m.insert_scan(origin, wall, time_s=0.0)
    assert m.classify(wall).tolist() == [1]
    m.insert_scan(origin, np.zeros((0, 3)), time_s=2.0)
    assert math.isclose(m.log_odds(wall)[0], math.log(0.7 / 0.3) - 0.4, rel_tol=1e-5)
    m.insert_scan(origin, np.zeros((0, 3)), time_s=10.0)
    assert m.classify(wall).tolist() == [-1]
    with pytest.raises(ds.InvalidInputError, match="time_s"):
        m.insert_scan(origin, wall, time_s=5.0)


def test_snapshots_and_errors() -> None:
    m = ds.OccupancyMap((0, 0, 0, 4, 2, 2), 0.5)
    m.insert_scan((0.25, 0.25, 0.25), np.array([[3.25, 0.25, 0.25]]))
    assert m.to_grid(unknown="free").occupied_count == 1
    assert m.to_grid().occupied_count == math.prod(m.shape) - 6
    assert m.classify([[100.0, 0, 0]]).tolist() == [-1]
    assert np.isnan(m.log_odds([[3.75, 1.75, 1.75]])[0])
    assert m.shape == (8, 4, 4) and m.origin == (0.0, 0.0, 0.0)
    with pytest.raises(ds.InvalidInputError, match="prob_hit"):
        ds.OccupancyMap((0, 0, 0, 1, 1, 1), 0.5, prob_hit=1.5)
    with pytest.raises(ds.InvalidInputError, match="max_range_m"):
        ds.OccupancyMap((0, 0, 0, 1, 1, 1), 0.5, max_range_m=0.0)
    with pytest.raises(ds.InvalidInputError, match="shape"):
        m.insert_scan((0, 0, 0), np.zeros((4, 2)))
    with pytest.raises(ds.InvalidInputError, match="sample 1"):
        m.insert_scan((0, 0, 0), np.array([[1.0, 1, 1], [np.nan, 0, 0]]))
    with pytest.raises(ds.InvalidInputError, match="unknown"):
        m.to_grid(unknown="maybe")
    with pytest.raises(FileNotFoundError):
        ds.OccupancyMap.load_octomap("/nonexistent/map.bt")
