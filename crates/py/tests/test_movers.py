"""Moving boxes: Scene.add_mover / movers_at / movers, the Mover class, seeded movers of
Scene.random_urban and Scene.city, and ObstacleWorld queries at a time.

Expected boxes come from numpy.interp on the given path; the clear-of-buildings guarantee is
checked with shapely (footprint distances) plus the vertical gap, densely in time."""

import tempfile
from pathlib import Path

import numpy as np
import pytest
import shapely
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

import dastar_rs as ds

BOUNDS = (0.0, 0.0, 0.0, 40.0, 30.0, 20.0)


def expected_centre(path: np.ndarray, t: np.ndarray, loop: bool) -> np.ndarray:
    """The centre at times ``t`` by numpy.interp per axis (which holds the end values)."""
    t0, t1 = path[0, 0], path[-1, 0]
    if loop and t1 > t0:
        t = t0 + np.mod(t - t0, t1 - t0)
    return np.stack([np.interp(t, path[:, 0], path[:, a]) for a in (1, 2, 3)], axis=-1)


def test_movers_at_matches_numpy_interp_once_and_looped() -> None:
    scene = ds.Scene(BOUNDS, [(10, 10, 0, 15, 15, 12)])
    once = np.array([[1.0, 2.0, 3.0, 4.0], [3.0, 10.0, 3.0, 4.0], [7.0, 10.0, 25.0, 8.0]])
    looped = np.array([[0.0, 5.0, 5.0, 5.0], [2.5, 30.0, 5.0, 9.0], [4.0, 5.0, 5.0, 5.0]])
    scene.add_mover((2.0, 1.0, 0.5), once)
    scene.add_mover([1, 1, 1], looped.tolist(), loop=True)
    ts = np.linspace(-10.0, 30.0, 801)
    half = [np.array([1.0, 0.5, 0.25]), np.array([0.5, 0.5, 0.5])]
    want = [expected_centre(once, ts, False), expected_centre(looped, ts, True)]
    for i, t in enumerate(ts):
        got = scene.movers_at(float(t))
        assert got.shape == (2, 6) and got.dtype == np.float64
        for m in range(2):
            np.testing.assert_allclose(got[m, :3], want[m][i] - half[m], atol=1e-9)
            np.testing.assert_allclose(got[m, 3:], want[m][i] + half[m], atol=1e-9)


def test_mover_objects_expose_their_path() -> None:
    scene = ds.Scene(BOUNDS, [])
    path = np.array([[0.0, 1.0, 1.0, 1.0], [2.0, 5.0, 1.0, 1.0], [4.0, 1.0, 1.0, 1.0]])
    scene.add_mover((1.0, 2.0, 3.0), path, loop=True)
    (m,) = scene.movers
    assert isinstance(m, ds.Mover)
    assert m.size_m == (1.0, 2.0, 3.0)
    assert m.loop is True and m.period_s == 4.0
    np.testing.assert_array_equal(m.path, path)
    assert m.aabb_at(1.0) == tuple(scene.movers_at(1.0)[0])
    assert m == ds.Mover((1.0, 2.0, 3.0), path, loop=True)
    assert m != ds.Mover((1.0, 2.0, 3.0), path)
    assert ds.Mover((1, 1, 1), [[0, 0, 0, 0]]).period_s is None
    assert "movers=1" in repr(scene)


def test_movers_are_not_voxelised_but_count_in_equality() -> None:
    scene = ds.Scene(BOUNDS, [(10, 10, 0, 15, 15, 12)])
    before = scene.voxelize(1.0).occupancy.copy()
    plain = ds.Scene(BOUNDS, [(10, 10, 0, 15, 15, 12)])
    assert scene == plain
    scene.add_mover((4, 4, 4), [[0, 20, 20, 5]])
    np.testing.assert_array_equal(scene.voxelize(1.0).occupancy, before)
    assert scene != plain
    assert scene.movers_at(0.0).shape == (1, 6)
    assert plain.movers_at(0.0).shape == (0, 6)


@pytest.mark.parametrize(
    ("size", "path", "loop", "match"),
    [
        ((1, 1, 1), np.zeros((3, 3)), False, "shape"),
        ((1, 1, 1), np.zeros((0, 4)), False, "at least one knot"),
        ((1, 1, 1), [[0, 0, 0, 0], [1, np.nan, 0, 0]], False, "knot 1"),
        ((1, 1, 1), [[0, 0, 0, 0], [1, 1, 0, 0], [1, 2, 0, 0]], False, "knot 2 is at t = 1"),
        ((0, 1, 1), [[0, 0, 0, 0]], False, "size"),
        ((1, -1, 1), [[0, 0, 0, 0]], False, "size"),
        ((1, 1, 1), [[0, 0, 0, 0], [1, 1, 0, 0]], True, "must end at its first knot"),
    ],
)
def test_bad_movers_are_refused(size, path, loop, match) -> None:
    scene = ds.Scene(BOUNDS, [])
    with pytest.raises(ds.InvalidInputError, match=match):
        scene.add_mover(size, path, loop=loop)
    with pytest.raises(ds.InvalidInputError, match=match):
        ds.Mover(size, path, loop=loop)
    assert scene.movers == []


def test_a_non_finite_time_is_refused() -> None:
    scene = ds.Scene(BOUNDS, [])
    scene.add_mover((1, 1, 1), [[0, 1, 1, 1]])
    for t in (float("nan"), float("inf")):
        with pytest.raises(ds.InvalidInputError, match="finite"):
            scene.movers_at(t)
        with pytest.raises(ds.InvalidInputError, match="finite"):
            scene.movers[0].aabb_at(t)


def box_distances(movers: np.ndarray, buildings: np.ndarray) -> np.ndarray:
    """Euclidean distance between every mover box and every building, ``(M, B)``: shapely's
    footprint distance combined with the vertical gap (exact for axis-aligned boxes)."""
    m = shapely.box(movers[:, 0], movers[:, 1], movers[:, 3], movers[:, 4])
    b = shapely.box(buildings[:, 0], buildings[:, 1], buildings[:, 3], buildings[:, 4])
    horizontal = shapely.distance(m[:, None], b[None, :])
    vertical = np.maximum(0.0, np.maximum(movers[:, None, 2] - buildings[None, :, 5], buildings[None, :, 2] - movers[:, None, 5]))
    return np.hypot(horizontal, vertical)


def assert_clear_of_buildings(scene: ds.Scene, clearance_m: float, dt_s: float) -> None:
    buildings = scene.boxes
    bounds = np.array(scene.bounds)
    period = max(m.period_s for m in scene.movers)
    for t in np.arange(0.0, period + dt_s, dt_s):
        boxes = scene.movers_at(float(t))
        assert np.all(boxes[:, :3] >= bounds[:3] - 1e-9) and np.all(boxes[:, 3:] <= bounds[3:] + 1e-9), t
        d = box_distances(boxes, buildings)
        assert d.min() > clearance_m - 1e-9, f"t = {t}: a mover is {d.min()} m from a building"


def test_random_urban_movers_keep_clear_of_every_building() -> None:
    kwargs = dict(obstacles=10, seed=5)
    plain = ds.Scene.random_urban(**kwargs)
    scene = ds.Scene.random_urban(**kwargs, movers=4, mover_speed_mps=(0.5, 1.0), mover_seed=3)
    np.testing.assert_array_equal(scene.boxes, plain.boxes)
    assert len(scene.movers) == 4
    for m in scene.movers:
        assert m.loop and m.size_m == (2.0, 2.0, 2.0)
        np.testing.assert_array_equal(m.path[0, 1:], m.path[-1, 1:])
        assert np.all((m.path[:, 3] >= 3.0) & (m.path[:, 3] <= 15.0)), "altitude band"
        legs = np.diff(m.path, axis=0)
        speeds = np.linalg.norm(legs[:, 1:], axis=1) / legs[:, 0]
        assert np.all((speeds >= 0.5 - 1e-9) & (speeds <= 1.0 + 1e-9)), speeds
    # At most 1 m/s: 20 ms steps move a box by at most 2 cm.
    assert_clear_of_buildings(scene, 1.0, 0.02)


def test_mover_seed_alone_picks_the_movers() -> None:
    a = ds.Scene.random_urban(seed=1, movers=3, mover_seed=8)
    assert a == ds.Scene.random_urban(seed=1, movers=3, mover_seed=8)
    b = ds.Scene.random_urban(seed=1, movers=3, mover_seed=9)
    np.testing.assert_array_equal(a.boxes, b.boxes)
    assert a.movers != b.movers
    c = ds.Scene.random_urban(seed=2, movers=3, mover_seed=8)
    assert not np.array_equal(a.boxes, c.boxes)


def test_city_movers_keep_clear_of_every_building() -> None:
    kwargs = dict(size_m=(250.0, 250.0, 60.0), max_height_m=50.0, seed=4)
    plain = ds.Scene.city(**kwargs)
    scene = ds.Scene.city(**kwargs, movers=5, mover_altitude_m=(2.0, 30.0), mover_size_m=(3.0, 2.0, 2.0), mover_seed=1)
    np.testing.assert_array_equal(scene.boxes, plain.boxes)
    assert [m.size_m for m in scene.movers] == [(3.0, 2.0, 2.0)] * 5
    assert_clear_of_buildings(scene, 1.0, 0.05)


def test_mover_keywords_are_checked_only_when_movers_are_asked_for() -> None:
    ds.Scene.random_urban(mover_speed_mps=(0.0, 1.0))
    with pytest.raises(ds.InvalidInputError, match="speed_mps"):
        ds.Scene.random_urban(movers=1, mover_speed_mps=(0.0, 1.0))
    with pytest.raises(ds.InvalidInputError, match="altitude_m"):
        ds.Scene.random_urban(movers=1, mover_altitude_m=(5.0, 30.0))
    with pytest.raises(ds.InvalidInputError, match="movers"):
        ds.Scene.city(movers=-1)


def test_movers_wider_than_every_street_fail_cleanly() -> None:
    # 25 m boxes below the roofs of a city of 20 m streets and no setbacks: nowhere to go.
    city = dict(size_m=(300.0, 300.0, 60.0), min_height_m=40.0, max_height_m=40.0, max_setback_m=0.0, empty_lot_share=0.0)
    with pytest.raises(ds.SceneGenerationError, match="mover 0 of 2"):
        ds.Scene.city(**city, movers=2, mover_size_m=(25.0, 25.0, 2.0), mover_altitude_m=(2.0, 10.0))


def test_obstacle_world_distance_at_a_time_is_the_brute_force_minimum() -> None:
    scene = ds.Scene(BOUNDS, [(10, 10, 0, 15, 15, 12), (30, 2, 0, 35, 8, 6)])
    path = np.array([[0.0, 2.0, 25.0, 3.0], [10.0, 38.0, 25.0, 3.0], [20.0, 2.0, 25.0, 3.0]])
    scene.add_mover((2.0, 2.0, 2.0), path, loop=True)
    world = ds.ObstacleWorld.from_scene(scene)
    assert len(world) == 2 and len(world.movers) == 1
    rng = np.random.default_rng(0)
    for _ in range(200):
        p = rng.uniform((0, 0, 0), (40, 30, 20))
        t = float(rng.uniform(-30, 60))
        boxes = np.vstack([scene.boxes, scene.movers_at(t)])
        gaps = np.maximum(0.0, np.maximum(boxes[:, :3] - p, p - boxes[:, 3:]))
        brute = np.linalg.norm(gaps, axis=1)
        d, kind, index = world.distance_to_nearest_at(p, t)
        assert d == pytest.approx(brute.min(), abs=1e-9)
        row = index if kind == "box" else 2 + index
        assert kind in ("box", "mover")
        assert brute[row] == pytest.approx(d, abs=1e-9)
    np.testing.assert_array_equal(world.movers_at(3.0), scene.movers_at(3.0))
    assert ds.ObstacleWorld.from_boxes([]).distance_to_nearest_at((0, 0, 0), 0.0) is None
    with pytest.raises(ds.InvalidInputError):
        world.distance_to_nearest_at((0, 0, 0), float("nan"))


def test_a_flight_log_shows_the_movers_where_they_are() -> None:
    scene = ds.Scene.random_urban(seed=7, movers=3, mover_seed=2)
    run = ds.fly(scene, (2.5, 2.5, 1.5), (57.5, 47.5, 1.5))
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(ds.write_mcap(Path(tmp) / "run.mcap", run))
        with out.open("rb") as f:
            reader = make_reader(f, decoder_factories=[DecoderFactory()])
            frames = [(m.log_time, schema.name, msg) for schema, _, m, msg in reader.iter_decoded_messages(topics=["/obstacles/moving"])]
    end_s = run.flight.t[-1]
    assert len(frames) == int(np.ceil(end_s / 0.1 - 1e-9)) + 1
    for log_time, schema, update in frames:
        assert schema == "foxglove.SceneUpdate"
        t = log_time * 1e-9
        want = scene.movers_at(t)
        cubes = update.entities[0].cubes
        assert len(cubes) == 3
        for cube, box in zip(cubes, want):
            centre = [cube.pose.position.x, cube.pose.position.y, cube.pose.position.z]
            np.testing.assert_allclose(centre, (box[:3] + box[3:]) / 2, atol=1e-6)
            np.testing.assert_allclose([cube.size.x, cube.size.y, cube.size.z], 2.0, rtol=1e-12)
