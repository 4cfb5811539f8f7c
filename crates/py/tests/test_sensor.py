"""Lidar and DepthCamera: scans of box scenes and voxel grids, checked against trimesh's ray
intersector (`trimesh.ray.ray_triangle`, a triangle test independent of dastar's slab and voxel
traversals) on the same boxes, and the API's documented frames, defaults and errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

import dastar_rs as ds

trimesh = pytest.importorskip("trimesh")
from trimesh.ray.ray_triangle import RayMeshIntersector  # noqa: E402


def world_from_sensor(yaw: float, pitch: float) -> np.ndarray:
    """Yaw about world z after pitch about the sensor's y axis (positive nose up)."""
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, -sp], [0.0, 1.0, 0.0], [sp, 0.0, cp]])
    return rz @ ry


def boxes_mesh(boxes: np.ndarray) -> trimesh.Trimesh:
    """One mesh of the 12 triangles of every box `(min_x, min_y, min_z, max_x, max_y, max_z)`."""
    parts = [trimesh.creation.box(bounds=[b[:3], b[3:]]) for b in boxes]
    return trimesh.util.concatenate(parts)


def trimesh_ranges(mesh: trimesh.Trimesh, origin, dirs: np.ndarray, range_m: float) -> np.ndarray:
    """The first hit distance along each ray, inf where none within `range_m`."""
    origins = np.tile(np.asarray(origin, dtype=float), (len(dirs), 1))
    locations, rays, _ = RayMeshIntersector(mesh).intersects_location(origins, dirs, multiple_hits=False)
    out = np.full(len(dirs), np.inf)
    d = np.linalg.norm(locations - origins[rays], axis=1)
    np.minimum.at(out, rays, d)
    out[out > range_m] = np.inf
    return out


def city_boxes(seed: int = 4) -> tuple[ds.Scene, np.ndarray]:
    rng = np.random.default_rng(seed)
    boxes = []
    for _ in range(25):
        lo = rng.uniform([0, 0, 0], [55, 55, 0])
        size = rng.uniform([2, 2, 3], [9, 9, 25])
        boxes.append(np.concatenate([lo, lo + size]))
    boxes = np.array(boxes)
    return ds.Scene((0, 0, 0, 64, 64, 32), boxes.tolist()), boxes


def free_position(boxes: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    while True:
        p = rng.uniform([2, 2, 1], [62, 62, 30])
        inside = np.all((boxes[:, :3] <= p) & (p <= boxes[:, 3:]), axis=1)
        if not inside.any():
            return p


SENSORS = {
    "lidar": lambda: ds.Lidar(channels=8, horizontal_samples=256, range_m=60.0),
    "camera": lambda: ds.DepthCamera(width=48, height=32, horizontal_fov_deg=100.0, range_m=40.0),
}


@pytest.mark.parametrize("sensor", sorted(SENSORS))
@pytest.mark.parametrize("case", range(4))
def test_box_scans_agree_with_trimesh(sensor: str, case: int) -> None:
    scene, boxes = city_boxes(case)
    rng = np.random.default_rng(100 + case)
    origin = free_position(boxes, rng)
    # Roughly toward the middle of the boxes, so the camera sees some.
    yaw = math.atan2(30.0 - origin[1], 30.0 - origin[0]) + rng.uniform(-0.5, 0.5)
    pitch = rng.uniform(-0.6, 0.6)
    s = SENSORS[sensor]()
    scan = s.scan(scene, origin, yaw_rad=yaw, pitch_rad=pitch, t=1.5)
    dirs = s.directions() @ world_from_sensor(yaw, pitch).T
    expected = trimesh_ranges(boxes_mesh(boxes), origin, dirs, s.range_m)
    seen = np.isfinite(expected)
    assert seen.sum() > 20, "the sensor sees some boxes"
    np.testing.assert_array_equal(scan.hit, seen)
    scale = np.maximum(expected[seen], 1.0)
    np.testing.assert_allclose(scan.ranges[seen], expected[seen], rtol=0, atol=1e-9 * scale.max())
    assert np.all(scan.ranges[~seen] == s.range_m)
    np.testing.assert_allclose(scan.points, origin + dirs[seen] * scan.ranges[seen, None], atol=1e-9)
    # An ObstacleWorld of the same boxes is the same world.
    again = s.scan(ds.ObstacleWorld.from_scene(scene), origin, yaw_rad=yaw, pitch_rad=pitch, t=1.5)
    np.testing.assert_array_equal(again.ranges, scan.ranges)


def test_grid_scans_agree_with_trimesh_on_the_occupied_cells() -> None:
    rng = np.random.default_rng(8)
    cells = rng.random((20, 16, 10)) < 0.03
    res, grid_origin = 0.5, np.array([-1.0, 2.0, 0.25])
    grid = ds.VoxelGrid(cells, resolution=res, origin=tuple(grid_origin))
    idx = np.argwhere(cells)
    boxes = np.hstack([grid_origin + idx * res, grid_origin + (idx + 1) * res])
    lidar = ds.Lidar(channels=16, horizontal_samples=180, vertical_fov_deg=(-40.0, 40.0), range_m=12.0)
    # The grid's scan index is built by its first scan and kept for the others, level (fans
    # through its columns) and pitched (through its blocks).
    for n in range(4):
        # Inside the grid in a free cell, or outside it (the rays are clipped to the grid).
        origin = rng.uniform(grid_origin - 2.0, grid_origin + np.array([10, 8, 5]) + 2.0)
        inside = np.all((boxes[:, :3] <= origin) & (origin <= boxes[:, 3:]), axis=1)
        if inside.any():
            continue
        yaw, pitch = rng.uniform(-3, 3), (0.0 if n < 2 else rng.uniform(-0.5, 0.5))
        scan = lidar.scan(grid, origin, yaw_rad=yaw, pitch_rad=pitch)
        dirs = lidar.directions() @ world_from_sensor(yaw, pitch).T
        expected = trimesh_ranges(boxes_mesh(boxes), origin, dirs, lidar.range_m)
        seen = np.isfinite(expected)
        assert seen.any()
        np.testing.assert_array_equal(scan.hit, seen)
        np.testing.assert_allclose(scan.ranges[seen], expected[seen], rtol=0, atol=1e-9 * lidar.range_m)


def test_defaults_are_a_16_beam_lidar_and_a_qvga_camera() -> None:
    lidar = ds.Lidar()
    assert (lidar.channels, lidar.horizontal_samples) == (16, 1024)
    assert lidar.vertical_fov_deg == pytest.approx((-15.0, 15.0), abs=1e-12)
    assert (lidar.range_m, lidar.rate_hz, lidar.noise_std_m, lidar.seed, lidar.ray_count) == (100.0, 10.0, 0.0, 0, 16384)
    assert repr(lidar) == (
        "Lidar(channels=16, horizontal_samples=1024, vertical_fov_deg=(-15, 15), range_m=100, noise_std_m=0, seed=0, rate_hz=10)"
    )
    camera = ds.DepthCamera()
    assert (camera.width, camera.height, camera.range_m, camera.rate_hz) == (320, 240, 10.0, 30.0)
    assert camera.horizontal_fov_deg == pytest.approx(90.0, abs=1e-12)
    assert camera.focal_length_px == pytest.approx(160.0)
    assert camera.vertical_fov_deg == pytest.approx(math.degrees(2 * math.atan(120 / 160)))
    assert repr(camera) == ("DepthCamera(width=320, height=240, horizontal_fov_deg=90, range_m=10, noise_std_m=0, seed=0, rate_hz=30)")


def test_rays_without_a_return_carry_the_range_limit_and_no_point() -> None:
    scene = ds.Scene((0, 0, 0, 20, 20, 10), [(10, 0, 0, 12, 20, 10)])
    scan = ds.Lidar(range_m=7.0).scan(scene, (4.0, 10.0, 5.0))
    assert scan.ranges.dtype == np.float64 and scan.hit.dtype == np.bool_
    assert scan.ranges.shape == scan.hit.shape == (16 * 1024,) and len(scan) == 16 * 1024
    assert scan.points.shape == (int(scan.hit.sum()), 3) and scan.points.dtype == np.float64
    assert 0 < scan.hit.sum() < len(scan)
    assert np.all(scan.ranges[~scan.hit] == 7.0) and np.all(scan.ranges[scan.hit] <= 7.0)
    assert np.allclose(scan.points[:, 0], 10.0)
    assert repr(scan) == f"Scan(rays=16384, returns={scan.hit.sum()}, t=0)"
    assert scan.origin == (4.0, 10.0, 5.0) and scan.t == 0.0


def test_movers_are_seen_where_they_are_at_the_scan_time() -> None:
    # A 2 m box crossing the forward ray 10 m ahead at t = 5 s; a wall 30 m ahead behind it.
    scene = ds.Scene((-50, -50, 0, 50, 50, 20), [(30, -50, 0, 31, 50, 20)])
    scene.add_mover((2.0, 2.0, 2.0), np.array([[0, 11, -20, 5], [5, 11, 0, 5], [10, 11, 20, 5]], float))
    lidar = ds.Lidar(channels=1, vertical_fov_deg=(0.0, 0.0), horizontal_samples=8)
    ahead = [lidar.scan(scene, (0.0, 0.0, 5.0), t=t).ranges[0] for t in (0.0, 5.0, 10.0)]
    np.testing.assert_allclose(ahead, [30.0, 10.0, 30.0], rtol=1e-12)
    # The voxelised scene is a snapshot of the buildings alone.
    grid = scene.voxelize(1.0)
    assert lidar.scan(grid, (0.0, 0.0, 5.0), t=5.0).ranges[0] == pytest.approx(30.0)


def test_depth_camera_ranges_are_ray_lengths_and_z_depths_are_flat_on_a_facing_wall() -> None:
    scene = ds.Scene((0, 0, 0, 20, 20, 20), [(8, -50, -50, 9, 50, 50)])
    camera = ds.DepthCamera(width=32, height=24)
    scan = camera.scan(scene, (3.0, 1.0, 2.0))
    assert scan.hit.all()
    np.testing.assert_allclose(scan.ranges, 5.0 / camera.directions()[:, 0], rtol=1e-12)
    np.testing.assert_allclose(camera.z_depths(scan), 5.0, rtol=1e-12)
    with pytest.raises(ds.InvalidInputError, match="expected length 768"):
        camera.z_depths(ds.Lidar().scan(scene, (3.0, 1.0, 2.0)))


def test_yaw_and_pitch_turn_the_sensor() -> None:
    # One ray straight ahead: yaw 90° looks along +y, pitch 90° - ε nearly straight up.
    lidar = ds.Lidar(channels=1, horizontal_samples=1, vertical_fov_deg=(0.0, 0.0))
    scene = ds.Scene((0, 0, 0, 10, 10, 10), [(0, 8, 0, 10, 9, 10), (0, 0, 9, 10, 10, 10)])
    assert lidar.scan(scene, (5.0, 5.0, 5.0), yaw_rad=math.pi / 2).ranges[0] == pytest.approx(3.0)
    assert lidar.scan(scene, (5.0, 5.0, 5.0), pitch_rad=math.pi / 2).ranges[0] == pytest.approx(4.0)
    assert not lidar.scan(scene, (5.0, 5.0, 5.0)).hit[0]


def test_noise_is_seeded_reproducible_and_per_scan_time() -> None:
    scene = ds.Scene((0, 0, 0, 40, 40, 20), [(20, 0, 0, 21, 40, 20)])
    noisy = ds.Lidar(noise_std_m=0.05, seed=3)
    a = noisy.scan(scene, (10.0, 20.0, 5.0), t=0.1)
    b = ds.Lidar(noise_std_m=0.05, seed=3).scan(scene, (10.0, 20.0, 5.0), t=0.1)
    np.testing.assert_array_equal(a.ranges, b.ranges)
    np.testing.assert_array_equal(a.points, b.points)
    exact = ds.Lidar().scan(scene, (10.0, 20.0, 5.0), t=0.1)
    np.testing.assert_array_equal(a.hit, exact.hit)
    err = a.ranges[a.hit] - exact.ranges[a.hit]
    assert abs(err.std() - 0.05) < 0.005 and abs(err.mean()) < 0.005
    for other in (ds.Lidar(noise_std_m=0.05, seed=4).scan(scene, (10.0, 20.0, 5.0), t=0.1), noisy.scan(scene, (10.0, 20.0, 5.0), t=0.2)):
        assert not np.any(other.ranges[a.hit] == a.ranges[a.hit])


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: ds.Lidar(channels=0), "lidar channels"),
        (lambda: ds.Lidar(horizontal_samples=0), "horizontal_samples"),
        (lambda: ds.Lidar(channels=-1), "channels"),
        (lambda: ds.Lidar(channels=2**40), "channels"),
        (lambda: ds.Lidar(channels=65536, horizontal_samples=65536), "4294967296 rays"),
        (lambda: ds.Lidar(range_m=float("nan")), "range_m.*NaN"),
        (lambda: ds.Lidar(vertical_fov_deg=(-15.0, 95.0)), "vertical_fov_rad"),
        (lambda: ds.Lidar(vertical_fov_deg=(10.0, -10.0)), "vertical_fov_rad"),
        (lambda: ds.Lidar(noise_std_m=-0.1), "noise_std_m"),
        (lambda: ds.Lidar(rate_hz=0.0), "rate_hz"),
        (lambda: ds.Lidar(seed=-1), "seed"),
        (lambda: ds.DepthCamera(width=0), "width_px"),
        (lambda: ds.DepthCamera(horizontal_fov_deg=180.0), "horizontal_fov_rad"),
        (lambda: ds.DepthCamera(range_m=float("inf")), "range_m.*inf"),
    ],
)
def test_bad_settings_raise_invalid_input_naming_them(make, message: str) -> None:
    with pytest.raises(ds.InvalidInputError, match=message):
        make()


def test_bad_scan_arguments() -> None:
    scene = ds.Scene((0, 0, 0, 4, 4, 4), [])
    lidar = ds.Lidar(channels=2, horizontal_samples=4)
    with pytest.raises(ds.InvalidInputError, match="sensor position x"):
        lidar.scan(scene, (float("nan"), 0.0, 0.0))
    with pytest.raises(ds.InvalidInputError, match="yaw_rad"):
        lidar.scan(scene, (1.0, 1.0, 1.0), yaw_rad=float("inf"))
    with pytest.raises(ds.InvalidInputError, match="t_s"):
        lidar.scan(scene, (1.0, 1.0, 1.0), t=float("nan"))
    with pytest.raises(TypeError, match="VoxelGrid, Scene or ObstacleWorld"):
        lidar.scan([(0, 0, 0, 1, 1, 1)], (1.0, 1.0, 1.0))
    with pytest.raises((TypeError, ValueError)):
        lidar.scan(scene, (1.0, 1.0))
    with pytest.raises(TypeError):
        lidar.scan(scene, (1.0, 1.0, 1.0), 0.5)  # angles are keyword-only


def test_a_sensor_inside_a_box_sees_it_at_zero() -> None:
    scene = ds.Scene((0, 0, 0, 4, 4, 4), [(1, 1, 1, 3, 3, 3)])
    scan = ds.DepthCamera(width=4, height=3).scan(scene, (2.0, 2.0, 2.0))
    assert scan.hit.all() and np.all(scan.ranges == 0.0)
    np.testing.assert_array_equal(scan.points, np.tile([2.0, 2.0, 2.0], (12, 1)))
    grid = scene.voxelize(1.0)
    assert np.all(ds.DepthCamera(width=4, height=3).scan(grid, (2.0, 2.0, 2.0)).ranges == 0.0)
