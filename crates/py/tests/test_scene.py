"""Scene: box scenes, the paper's seeded random urban scene, rasterisation."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import dastar_rs
from dastar_rs import Scene

# The defaults the stub documents: `UrbanSceneConfig::default()` in Rust.
URBAN_DEFAULTS = dict(
    size_m=(60.0, 50.0, 20.0),
    obstacles=10,
    start=(2.5, 2.5, 1.5),
    goal=(57.5, 47.5, 1.5),
    min_footprint_m=5.0,
    max_footprint_m=15.0,
    min_height_m=12.0,
    max_height_m=20.0,
    keep_clear_m=1.5,
    uav_radius_m=0.5,
    resolution_m=1.0,
    max_attempts=1000,
)


def box_distance(boxes: np.ndarray, point: tuple[float, float, float]) -> np.ndarray:
    """Euclidean distance from `point` to each closed box."""
    p = np.asarray(point)
    gap = np.maximum(np.maximum(boxes[:, :3] - p, p - boxes[:, 3:]), 0.0)
    return np.sqrt((gap**2).sum(axis=1))


def test_same_seed_same_scene() -> None:
    a = Scene.random_urban(seed=42)
    b = Scene.random_urban(seed=42)
    np.testing.assert_array_equal(a.boxes, b.boxes)
    assert a == b
    assert Scene.random_urban(seed=43) != a


def test_defaults_are_the_rust_defaults() -> None:
    assert Scene.random_urban(seed=5) == Scene.random_urban(seed=5, **URBAN_DEFAULTS)
    assert Scene.random_urban() == Scene.random_urban(seed=0)


@given(st.integers(0, 2**64 - 1), st.integers(0, 15))
def test_random_urban_follows_the_paper(seed: int, obstacles: int) -> None:
    scene = Scene.random_urban(obstacles=obstacles, seed=seed)
    boxes = scene.boxes
    assert boxes.dtype == np.float64
    assert boxes.shape == (obstacles, 6)
    assert len(scene) == obstacles
    assert scene.bounds == (0.0, 0.0, 0.0, 60.0, 50.0, 20.0)
    extent = boxes[:, 3:] - boxes[:, :3]
    assert (extent[:, 0] >= 5).all() and (extent[:, 1] >= 5).all()
    assert (extent[:, 2] >= 12).all()
    assert (boxes[:, 2] == 0).all(), "buildings stand on the ground"
    assert (boxes[:, :3] >= 0).all() and (boxes[:, 3:] <= [60, 50, 20]).all()
    assert (box_distance(boxes, URBAN_DEFAULTS["start"]) >= 1.5).all()
    assert (box_distance(boxes, URBAN_DEFAULTS["goal"]) >= 1.5).all()


def test_random_urban_keywords() -> None:
    scene = Scene.random_urban(
        size_m=(30, 30, 15),
        obstacles=3,
        seed=9,
        start=(1.5, 1.5, 0.5),
        goal=(28.5, 28.5, 0.5),
        min_footprint_m=4,
        max_footprint_m=6,
        min_height_m=5,
        max_height_m=10,
        keep_clear_m=2.0,
        uav_radius_m=0.25,
        resolution_m=0.5,
        max_attempts=500,
    )
    boxes = scene.boxes
    assert scene.bounds == (0.0, 0.0, 0.0, 30.0, 30.0, 15.0)
    extent = boxes[:, 3:] - boxes[:, :3]
    assert ((extent[:, :2] >= 4) & (extent[:, :2] <= 6)).all()
    assert ((extent[:, 2] >= 5) & (extent[:, 2] <= 10)).all()
    assert (box_distance(boxes, (1.5, 1.5, 0.5)) >= 2.0).all()


def test_random_urban_start_and_goal_stay_free_after_inflation() -> None:
    scene = Scene.random_urban(obstacles=15, seed=7)
    grid = scene.voxelize(1.0).inflate(0.5)
    for point in (URBAN_DEFAULTS["start"], URBAN_DEFAULTS["goal"]):
        assert not grid.occupancy[grid.world_to_cell(point)]


def test_constructor_and_voxelize() -> None:
    scene = Scene((0, 0, 0, 10, 10, 5), np.array([[2.0, 2.0, 0.0, 4.5, 3.0, 2.0]]))
    assert scene.bounds == (0.0, 0.0, 0.0, 10.0, 10.0, 5.0)
    assert len(scene) == 1
    np.testing.assert_array_equal(scene.boxes, [[2.0, 2.0, 0.0, 4.5, 3.0, 2.0]])
    grid = scene.voxelize(1.0)
    assert grid.shape == (10, 10, 5)
    assert grid.origin == (0.0, 0.0, 0.0)
    # x from 2 to 4.5 touches cells 2, 3 and 4; y from 2 to 3 only cell 2; z cells 0 and 1.
    assert grid.occupied_count == 3 * 1 * 2
    occ = grid.occupancy
    assert occ[4, 2, 1]
    assert not occ[2, 3, 0], "the face y = 3 does not mark row 3"
    assert scene.voxelize().shape == (10, 10, 5)
    assert scene.voxelize(0.5).shape == (20, 20, 10)


def test_constructor_accepts_array_likes() -> None:
    rows = [(1, 1, 0, 2, 2, 1), (3, 3, 0, 4, 4, 2)]
    expected = Scene((0, 0, 0, 5, 5, 5), np.array(rows, dtype=float))
    assert Scene((0, 0, 0, 5, 5, 5), rows) == expected
    assert Scene([0, 0, 0, 5, 5, 5], np.array(rows, dtype=np.int32)) == expected
    assert Scene(np.zeros(6) + [0, 0, 0, 5, 5, 5], np.array(rows, dtype=np.float32)) == expected
    assert Scene((0, 0, 0, 5, 5, 5), np.asfortranarray(np.array(rows, dtype=float))) == expected


def test_scene_without_boxes() -> None:
    for empty in ([], np.zeros((0, 6)), ()):
        scene = Scene((0, 0, 0, 3, 2, 1), empty)
        assert len(scene) == 0
        assert scene.boxes.shape == (0, 6)
        assert scene.voxelize(1.0).occupied_count == 0


def test_boxes_is_a_fresh_copy() -> None:
    scene = Scene.random_urban(seed=1)
    boxes = scene.boxes
    boxes[:] = 0
    assert scene.boxes.any()


def test_repr() -> None:
    assert repr(Scene((0, 0, 0, 3, 2, 1), [(0, 0, 0, 1, 1, 1)])) == ("Scene(bounds=(0.0, 0.0, 0.0, 3.0, 2.0, 1.0), boxes=1)")


def test_scene_round_trip_through_boxes() -> None:
    scene = Scene.random_urban(seed=11, obstacles=12)
    assert Scene(scene.bounds, scene.boxes) == scene
    assert isinstance(scene.voxelize(1.0), dastar_rs.VoxelGrid)
