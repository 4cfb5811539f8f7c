"""Every public callable of dastar_rs, called with random arguments of the right and the wrong types.

The contract under test: whatever the arguments, a call either returns or raises a
:class:`dastar_rs.DastarError` (``InvalidInputError`` is also a ``ValueError``), a ``TypeError`` or
a ``ValueError``; calls that take a path may also raise the ``OSError`` subclass ``open()`` would
(documented in ``errors.rs``). Never a ``PanicException``, another exception type, or a crash of the
interpreter (an abort on a huge allocation kills the test run).

The table :data:`FUZZ` names a strategy for every argument of every function, constructor and
method (``test_fuzz_table_covers_the_surface`` fails when a new public name is missing from it).
Strategies mix values of the right type (small grids, curves, points, in-range numbers) with the
edge values of that type (NaN, infinities, negatives, huge integers) and values of wrong types.
Arguments whose valid values can make a call legitimately slow (sample counts, simulated time,
time steps, scene-generation attempts) draw from bounded ranges plus invalid values, never from
large valid ones: each example takes milliseconds.
"""

from __future__ import annotations

import ast
import atexit
import functools
import inspect
import json
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dastar_rs as ds

REPO = Path(__file__).resolve().parents[3]
EXAMPLE_MAPS = REPO / "examples" / "maps"
PACKAGE_DIR = Path(ds.__file__).resolve().parent

# Examples per callable: 84 callables at 150 examples run in about 30 s on two busy cores
# (DASTAR_FUZZ_EXAMPLES=1000 for a longer hunt).
EXAMPLES = int(os.environ.get("DASTAR_FUZZ_EXAMPLES", "150"))
FUZZ_SETTINGS = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)

ALLOWED = (ds.DastarError, TypeError, ValueError)
"""What any call may raise."""

OMIT = object()
"""Leave the argument out (its default applies, or the call lacks a required argument)."""

START, GOAL = (0.5, 0.5, 0.5), (7.5, 7.5, 0.5)

# --------------------------------------------------------------------------------------------
# Receivers and argument values: small, built once.


@functools.cache
def objects() -> dict[str, Any]:
    """One or more small instances of every class, and a scratch directory for files."""
    scene = ds.Scene((0, 0, 0, 8, 8, 4), [(3, 3, 0, 5, 5, 3)])
    empty_scene = ds.Scene((0, 0, 0, 4, 4, 2), [])
    moving_scene = ds.Scene((0, 0, 0, 8, 8, 4), [(3, 3, 0, 5, 5, 3)])
    moving_scene.add_mover((1, 1, 1), [[0, 1, 1, 1], [2, 7, 1, 1], [4, 1, 1, 1]], loop=True)
    moving_scene.add_mover((0.5, 2, 1), [[1, 6, 6, 2]])
    grid = scene.voxelize(1.0)
    inflated = grid.inflate(0.5)
    tiny = ds.VoxelGrid(np.zeros((3, 2, 2), dtype=bool), resolution=0.5, origin=(-1.0, 0.0, 2.0))
    full = ds.VoxelGrid(np.ones((2, 2, 1), dtype=bool))
    planners = [
        ds.Planner(inflated),
        ds.Planner(inflated, heuristic="density", penalty="heuristic"),
        ds.Planner(tiny, connectivity=6, algorithm="astar", max_expansions=3),
        ds.Planner(full),
    ]
    path = planners[0].plan(START, GOAL)
    path2 = planners[1].plan(START, GOAL)
    waypoints = path.simplify()
    curve = ds.NurbsCurve.from_waypoints(waypoints.points, waypoints.d_obs)
    line = ds.NurbsCurve([[0, 0, 0], [1, 0, 0], [2, 0, 0]], [1, 1, 1], [0, 0, 0, 1, 1, 1], 2)
    segment = ds.NurbsCurve([[0, 0, 0], [0, 0, 1e-9]], [1, 1], [0, 0, 1, 1], 1)
    trajectory = ds.time_optimal(curve)
    world = ds.ObstacleWorld.from_scene(scene)
    empty_world = ds.ObstacleWorld.from_boxes([])
    certs = [world.certify(curve.sample_by_arc_length(40), 0.3), world.certify([[4.0, 4.0, 1.0]], 0.1)]
    pipeline = ds.Pipeline(scene)
    result = pipeline.run(START, GOAL)
    flight = ds.simulate(curve, max_time_s=30.0)
    short_flight = ds.simulate(np.array([[0.0, 0.0, 1.0], [0.5, 0.0, 1.0]]), max_time_s=0.05)
    flown = ds.fly(scene, START, GOAL, max_time_s=30.0)
    raw_flown = ds.fly(scene, START, GOAL, smooth=False, max_time_s=0.5)
    scanned = ds.OccupancyMap((0, 0, 0, 8, 8, 4), 0.5)
    scanned.insert_scan((1.0, 1.0, 1.0), np.array([[6.0, 6.0, 2.0], [3.0, 7.0, 1.0]]))
    ranged = ds.OccupancyMap((0, 0, 0, 4, 4, 2), 0.25, max_range_m=2.0, decay_per_s=0.5)
    lidars = [ds.Lidar(channels=4, horizontal_samples=16), ds.Lidar(channels=1, horizontal_samples=3, noise_std_m=0.1)]
    cameras = [ds.DepthCamera(width=8, height=6), ds.DepthCamera(width=1, height=1, range_m=0.5)]
    scans = [lidars[0].scan(scene, (1.0, 1.0, 1.0)), cameras[0].scan(grid, (1.0, 1.0, 1.0)), cameras[1].scan(scene, (0.5, 0.5, 0.5))]
    matched = ds.OccupancyMap((0, 0, 0, 8, 8, 4), 1.0)
    matched.insert_scan((0.5, 0.5, 0.5), np.array([[7.5, 7.5, 0.5], [2.5, 6.5, 1.5]]))
    scratch = Path(tempfile.mkdtemp(prefix="dastar-fuzz-"))
    atexit.register(shutil.rmtree, scratch, ignore_errors=True)
    # A 3" SRTM tile at (0, 0)-(1, 1) degrees, 100 m everywhere, and a frame inside it.
    hgt = scratch / "N00E000.hgt"
    hgt.write_bytes(np.full((1201, 1201), 100, dtype=">i2").tobytes())
    geo_frame = ds.GeoFrame(0.5, 0.5, 90.0)
    # An ED-269 file near that frame: a prohibited circle (AMSL) and an AGL polygon that needs
    # an authorisation in a time window.
    zones_file = scratch / "zones.json"
    square = [[0.5, 0.5], [0.5001, 0.5], [0.5001, 0.5001], [0.5, 0.5001], [0.5, 0.5]]
    agl = {"uomDimensions": "FT", "lowerLimit": 0, "lowerVerticalReference": "AGL", "upperLimit": 50}
    zones_file.write_text(
        json.dumps(
            {
                "features": [
                    {
                        "identifier": "P",
                        "restriction": "PROHIBITED",
                        "geometry": [
                            {
                                "uomDimensions": "M",
                                "horizontalProjection": {"type": "Circle", "center": [0.5, 0.5], "radius": 3},
                            }
                        ],
                    },
                    {
                        "identifier": "A",
                        "restriction": "REQ_AUTHORISATION",
                        "geometry": [
                            agl
                            | {
                                "upperVerticalReference": "AGL",
                                "horizontalProjection": {"type": "Polygon", "coordinates": [square]},
                            }
                        ],
                        "applicability": {"startDateTime": "2026-01-01T00:00:00Z"},
                    },
                ]
            }
        )
    )
    # A 60 × 60 × 30 m block with one building: flights cruise above it.
    block = ds.Scene((0, 0, 0, 60, 60, 30), [(20, 20, 0, 30, 30, 10)]).voxelize(1.0)
    intents = [
        ds.Intent(1, (5.5, 5.5, 2.0), (50.5, 50.5, 2.0), 0.0),
        ds.Intent(2, (50.5, 5.5, 2.0), (5.5, 50.5, 2.0), 5.0, 400.0, v_max_mps=3.0, a_max_mps2=1.0, priority=2),
    ]
    sky = ds.Airspace(block)
    booked = [sky.request(i) for i in intents]
    return {
        "VoxelGrid": [grid, inflated, tiny, full],
        "Scene": [scene, empty_scene, moving_scene],
        "Mover": moving_scene.movers,
        "Planner": planners,
        "PlannedPath": [path, path2],
        "Waypoints": [waypoints, path2.simplify(check_line_of_sight=False)],
        "NurbsCurve": [curve, line, segment],
        "Trajectory": [trajectory, ds.trapezoidal(line, samples=3, max_spacing_m=None)],
        "ObstacleWorld": [world, empty_world, ds.ObstacleWorld.from_grid(grid), ds.ObstacleWorld.from_scene(moving_scene)],
        "Certificate": certs,
        "Pipeline": [pipeline, ds.Pipeline(tiny, uav_radius_m=0.0)],
        "PipelineResult": [result],
        "GuidanceModel": [ds.GuidanceModel(), ds.GuidanceModel(mass_kg=2.0, gravity=0.0)],
        "Flight": [flight, short_flight],
        "FlyResult": [flown, raw_flown],
        "Lidar": lidars,
        "DepthCamera": cameras,
        "Scan": scans,
        "OccupancyMap": [scanned, ranged, matched],
        "LivePlanner": [ds.LivePlanner(grid, 0.5), ds.LivePlanner(tiny, 0.0, connectivity=6, algorithm="astar")],
        "GeoFrame": [geo_frame, ds.GeoFrame(-120.0, 60.0)],
        "Dem": [ds.Dem.load(hgt)],
        "Zones": [ds.Zones.load(zones_file)],
        "Intent": intents,
        "Airspace": [sky, ds.Airspace(block, rest="hover", cruise_altitudes_m=[20.5], separation_h_m=30.0)],
        "Reservation": booked,
        "ExploreResult": [ds.explore(empty_scene, (0.5, 0.5, 1.5), (3.5, 3.5, 1.5), max_time_s=5.0)],
        "scratch": scratch,
    }


def instances(cls: str) -> st.SearchStrategy[Any]:
    return st.sampled_from(range(len(objects()[cls]))).map(lambda i: objects()[cls][i])


def any_instance() -> st.SearchStrategy[Any]:
    names = [k for k in objects() if k != "scratch"]
    return st.sampled_from(names).flatmap(instances)


NAN, INF = float("nan"), float("inf")

EDGE_FLOATS = [0.0, -0.0, -1.0, 0.5, 1.0, 2.0, NAN, INF, -INF, 1e300, -1e300, 5e-324, 1e-300, 2.0**63]
EDGE_INTS = [0, 1, -1, 2, 3, 6, 18, 26, 255, 256, 2**31, 2**32, 2**40, 2**63, 2**64, -(2**63), 2**200, -(2**200)]

WRONG_TYPES: list[Any] = [
    None, True, "", "x", "auto", "density", "occupied", b"\x00\xff", [], {}, {"a": 1}, [None],
    ["a", "b", "c"], (1, 2), [1.0, 2.0, 3.0, 4.0], (NAN, 0.0, 0.0), (INF, 1.0, 1.0), [[0.0, 0.0, 0.0]],
    [[1, 2], [3]], complex(1, 2), object(), np.zeros(3), np.zeros((0, 3)), np.zeros((2, 3), dtype=np.float32),
    np.array([1, 2, 3], dtype=np.int8), np.array(["a", "b", "c"]), np.array([1 + 2j, 0, 0]),
    np.ones((2, 2, 2), dtype=bool), np.full((2, 3), np.nan), np.array(5.0), np.float32(1.5), np.int64(3),
    np.uint64(2**64 - 1), np.zeros((1, 1, 1, 1)),
]  # fmt: skip


def junk() -> st.SearchStrategy[Any]:
    """Values of every type, mostly wrong, including the library's own objects in wrong places."""
    return st.one_of(
        st.sampled_from(WRONG_TYPES),
        st.sampled_from(EDGE_FLOATS),
        st.sampled_from(EDGE_INTS),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-5, 300),
        st.text(max_size=6),
        any_instance(),
    )


# Each example is drawn in one of three modes (set by `calls` before it draws the arguments):
# "clean" draws every argument from its valid values only, so calls get past argument checking
# and run; "edge" mixes in the edge values of each argument's type (NaN, infinities, negative and
# huge numbers, bad names, wrong shapes) and now and then junk of any type; "junk" draws every
# argument clean except one, which is junk or left out.
MODE = ["edge"]


def split(valid: st.SearchStrategy[Any], edge: st.SearchStrategy[Any]) -> st.SearchStrategy[Any]:
    """``valid`` in clean mode; otherwise mostly ``valid``, sometimes ``edge``."""

    @st.composite
    def draw_it(draw: st.DrawFn) -> Any:
        if MODE[0] == "clean":
            return draw(valid)
        return draw(st.one_of(valid, valid, edge))

    return draw_it()


def num(lo: float, hi: float) -> st.SearchStrategy[Any]:
    """A float in ``[lo, hi]`` or an edge value (NaN, infinities, negatives, huge, tiny)."""
    return split(st.floats(lo, hi), st.sampled_from(EDGE_FLOATS))


def count(lo: int, hi: int) -> st.SearchStrategy[Any]:
    """A count whose large valid values would be slow: in ``[lo, hi]``, or invalid (negative,
    past every integer type, not an integer). Sizes far past any limit (2^200) must be refused."""
    return split(
        st.integers(lo, hi),
        st.sampled_from([-1, -(2**63), 2**33, 2**40, 2**64, 2**200, 1.5, NAN, "3", None, True, np.int64(-2)]),
    )


def either(good: st.SearchStrategy[Any]) -> st.SearchStrategy[Any]:
    """``good``, and in edge mode sometimes junk."""
    return split(good, junk())


def point(lo: float = -1.0, hi: float = 9.0) -> st.SearchStrategy[Any]:
    coords = st.floats(lo, hi)
    bad = st.one_of(st.floats(lo, hi), st.sampled_from([NAN, INF, -INF, 1e300, -0.0]))
    fixed = st.sampled_from([START, GOAL, (4.0, 4.0, 1.0), (0.5, 0.5, 3.5), (7.5, 0.5, 0.5)])
    return split(
        st.one_of(
            fixed,
            fixed,
            st.tuples(coords, coords, coords),
            st.tuples(coords, coords, coords).map(np.array),
        ),
        st.one_of(st.tuples(bad, bad, bad), st.lists(bad, min_size=0, max_size=5), st.tuples(bad, bad, bad).map(np.array)),
    )


def cell() -> st.SearchStrategy[Any]:
    c = st.integers(-1, 9)
    bad = st.one_of(st.integers(-2, 10), st.sampled_from([2**32, 2**64, -(2**63), 2**200]))
    return split(
        st.one_of(st.tuples(c, c, c), st.tuples(c, c, c).map(np.array)),
        st.one_of(st.tuples(bad, bad, bad), st.lists(bad, max_size=4)),
    )


def float_array(
    max_rows: int = 6, cols: Optional[st.SearchStrategy[int]] = None, lo: float = -2.0, hi: float = 10.0
) -> st.SearchStrategy[Any]:
    """Small 2-D (usually ``(N, cols)``) arrays and lists of numbers; at the edges non-finite
    values and other dtypes. ``cols`` defaults to exactly 3 columns."""
    columns = st.just(3) if cols is None else cols

    def build(rows: int, c: int, dtype: str, as_list: bool, data: list[float]) -> Any:
        arr = np.array(data[: rows * c] + [0.0] * max(0, rows * c - len(data)), dtype=np.float64).reshape(rows, c)
        if dtype != "float64":
            with np.errstate(all="ignore"):
                arr = arr.astype(dtype)
        return arr.tolist() if as_list else arr

    def arrays(values: st.SearchStrategy[float], dtypes: list[str]) -> st.SearchStrategy[Any]:
        return st.builds(
            build, st.integers(0, max_rows), columns, st.sampled_from(dtypes), st.booleans(), st.lists(values, max_size=max_rows * 4)
        )

    return split(
        arrays(st.floats(lo, hi), ["float64", "float64", "float32", "int64"]),
        arrays(st.one_of(st.floats(lo, hi), st.sampled_from([NAN, INF, -INF, 1e300])), ["float64", "uint8", "bool", "complex128"]),
    )


def vector(max_len: int = 8, lo: float = -1.0, hi: float = 2.0) -> st.SearchStrategy[Any]:
    def vectors(values: st.SearchStrategy[float]) -> st.SearchStrategy[Any]:
        return st.one_of(
            st.lists(values, max_size=max_len),
            st.lists(values, max_size=max_len).map(np.array),
            st.lists(values, max_size=max_len).map(lambda v: np.array(v, dtype=np.float32)),
        )

    return split(vectors(st.floats(lo, hi)), vectors(st.one_of(st.floats(lo, hi), st.sampled_from([NAN, INF, -1.0, 0.0]))))


def params_u() -> st.SearchStrategy[Any]:
    """Curve parameters of any shape: in the domain; at the edges outside it, NaN."""

    def shapes(u: st.SearchStrategy[float]) -> st.SearchStrategy[Any]:
        return st.one_of(
            u,
            st.lists(u, max_size=6),
            st.lists(u, max_size=6).map(np.array),
            st.lists(st.lists(u, min_size=2, max_size=2), max_size=3).map(np.array),
        )

    return split(
        st.one_of(shapes(st.floats(0.0, 1.0)), st.lists(st.integers(0, 1), max_size=4).map(lambda v: np.array(v, dtype=np.int32))),
        shapes(st.one_of(st.floats(-0.2, 1.2), st.sampled_from([0.0, 1.0, NAN, INF]))),
    )


def occupancy() -> st.SearchStrategy[Any]:
    def build(shape: tuple[int, int, int], order: str, dtype: str, seed: int) -> Any:
        rng = np.random.default_rng(seed)
        arr = rng.random(shape) < 0.3
        arr = np.asfortranarray(arr) if order == "F" else arr
        if dtype == "strided":
            return np.zeros((shape[0] * 2, shape[1], shape[2]), dtype=bool)[::2]
        return arr if dtype == "bool" else arr.astype(dtype)

    def grids(dims: st.SearchStrategy[int], dtypes: list[str]) -> st.SearchStrategy[Any]:
        return st.builds(build, st.tuples(dims, dims, dims), st.sampled_from("CF"), st.sampled_from(dtypes), st.integers(0, 2**32 - 1))

    return split(grids(st.integers(1, 6), ["bool", "strided"]), grids(st.integers(0, 6), ["bool", "uint8", "float64"]))


def rarely(strategy: st.SearchStrategy[Any]) -> st.SearchStrategy[Any]:
    """``strategy`` a quarter of the time; otherwise the argument is left out."""
    return st.one_of(st.just(OMIT), st.just(OMIT), st.just(OMIT), strategy)


def names(*valid: str) -> st.SearchStrategy[Any]:
    return split(st.sampled_from(valid), st.one_of(st.sampled_from(["", "Density", "astar ", "none", "\x00"]), junk()))


def resolution(lo: float = 0.25) -> st.SearchStrategy[Any]:
    """Cell sizes: in ``[lo, 2]``; at the edges invalid or absurd (1e-300 must be refused, not
    allocated)."""
    return split(st.floats(lo, 2.0), st.one_of(st.sampled_from([0.0, -1.0, NAN, INF, 5e-324, 1e-12, 1e300]), junk()))


# --- files -----------------------------------------------------------------------------------

MAP_EXTENSIONS = [
    ".bt",
    ".ply",
    ".pcd",
    ".las",
    ".laz",
    ".obj",
    ".stl",
    ".gltf",
    ".glb",
    ".geojson",
    ".json",
    ".3dmap",
    ".scene",
    ".txt",
    ".xyz",
    "",
]
EXAMPLE_FILES = sorted(p for p in EXAMPLE_MAPS.iterdir() if p.suffix in MAP_EXTENSIONS and p.is_file())


@st.composite
def map_path(draw: st.DrawFn) -> Any:
    """A path to a nonexistent file, a directory, an empty or junk file, a real example map, or
    a real example cut short or with a byte flipped, under one of the map extensions."""
    scratch: Path = objects()["scratch"]
    kinds = ["missing", "dir", "junk", "example", "truncated", "flipped", "other"]
    kind = draw(st.sampled_from(["example", "example", "truncated", "flipped"] if MODE[0] == "clean" else kinds))
    if kind == "missing":
        return scratch / "no-such-dir" / f"map{draw(st.sampled_from(MAP_EXTENSIONS))}"
    if kind == "dir":
        return scratch
    if kind == "example":
        return draw(st.sampled_from(EXAMPLE_FILES))
    if kind == "other":
        return draw(st.sampled_from([str(EXAMPLE_FILES[0]), b"/nonexistent", "", "\x00", 7, None]))
    ext = draw(st.sampled_from(MAP_EXTENSIONS))
    if kind == "junk":
        data = draw(st.binary(max_size=64))
    else:
        source = draw(st.sampled_from(EXAMPLE_FILES)).read_bytes()
        cut = draw(st.integers(0, len(source)))
        data = bytearray(source[:cut] if kind == "truncated" else source)
        if kind == "flipped" and data:
            at = draw(st.integers(0, len(data) - 1))
            data[at] = draw(st.integers(0, 255))
        data = bytes(data)
    target = scratch / f"fuzz-{len(data)}-{abs(hash(data)) % 10**8}{ext}"
    target.write_bytes(data)
    return target


def out_path() -> st.SearchStrategy[Any]:
    scratch: Path = objects()["scratch"]
    return split(
        st.sampled_from([scratch / "out.bin", str(scratch / "s.mcap"), "relative.out"]),
        st.one_of(st.sampled_from([scratch / "no-such-dir" / "out.bin", scratch, ""]), junk()),
    )


# --- keyword settings ------------------------------------------------------------------------


def _stub_sim_settings() -> list[str]:
    stub = ast.parse((PACKAGE_DIR / "_dastar_rs.pyi").read_text())
    for node in stub.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "_SimSettings" for t in node.targets):
            assert isinstance(node.value, ast.Call)
            keys = node.value.args[1]
            assert isinstance(keys, ast.Dict)
            return [ast.literal_eval(k) for k in keys.keys if k is not None]
    raise AssertionError("no _SimSettings in the stub")


SIM_SETTINGS = _stub_sim_settings()

# Settings whose large valid values make a flight long: bounded.
SIM_BOUNDED: dict[str, st.SearchStrategy[Any]] = {
    "log_every": count(1, 50),
    "initial_state": either(st.one_of(vector(14, -2.0, 2.0), st.just(np.zeros(13)))),
    "pd_roll": either(st.tuples(num(0, 5000), num(0, 200))),
    "pd_pitch": either(st.tuples(num(0, 5000), num(0, 200))),
    "wind_mps": either(st.tuples(num(-5, 5), num(-5, 5), num(-5, 5))),
    "wind_seed": count(0, 2**64 - 1),
    "noise_seed": count(0, 2**64 - 1),
    "pid": names("default", "paper"),
    "yaw": names("hold", "face_velocity"),
}


def sim_kwargs() -> st.SearchStrategy[dict[str, Any]]:
    """A few simulation settings, each in range, at an edge value or junk, plus unknown keys."""
    value_for = {k: SIM_BOUNDED.get(k, either(split(st.floats(0.1, 1.5), num(-1.0, 10.0)))) for k in SIM_SETTINGS}
    keys = split(st.sampled_from(SIM_SETTINGS), st.sampled_from(["bogus", "v_max"]))
    return st.lists(keys, max_size=4, unique=True).flatmap(lambda ks: st.fixed_dictionaries({k: value_for.get(k, junk()) for k in ks}))


def pipeline_kwargs(exclude: tuple[str, ...] = ()) -> st.SearchStrategy[dict[str, Any]]:
    """A few Pipeline settings for ``**config``."""
    strategies = {k: v for k, v in PIPELINE_PARAMS.items() if k not in exclude and k != "scene_or_grid"}
    keys = split(st.sampled_from(list(strategies)), st.just("bogus"))
    return st.lists(keys, max_size=4, unique=True).flatmap(lambda ks: st.fixed_dictionaries({k: strategies.get(k, junk()) for k in ks}))


# --------------------------------------------------------------------------------------------
# The table


@dataclass
class Spec:
    """How to call one public callable: strategies per argument (missing ones get :func:`junk`)
    and, for ``**kwargs``, a strategy of keyword dicts."""

    params: dict[str, st.SearchStrategy[Any]] = field(default_factory=dict)
    kwargs: st.SearchStrategy[dict[str, Any]] | None = None
    receiver: str | None = None
    """The class whose instances are ``self`` (methods only)."""
    paths: bool = False
    """Whether the call takes a file path (``OSError`` allowed)."""
    positional: int = 0
    """For callables without a signature (no constructor): how many junk positional arguments."""
    required: tuple[str, ...] = ()
    """Arguments that always get a value: their default would make the call slow."""


SCAN_PARAMS: dict[str, st.SearchStrategy[Any]] = {
    "world": either(st.one_of(instances("VoxelGrid"), instances("Scene"), instances("ObstacleWorld"))),
    "position": point(-20.0, 20.0),
    "yaw_rad": either(num(-7, 7)),
    "pitch_rad": either(num(-2, 2)),
    "t": either(num(0, 100)),
}
HEURISTICS = ("euclidean", "manhattan", "chebyshev", "octile", "density")
PLANNER_PARAMS: dict[str, st.SearchStrategy[Any]] = {
    "grid": either(instances("VoxelGrid")),
    "heuristic": names(*HEURISTICS),
    "connectivity": either(st.one_of(st.sampled_from([6, 18, 26]), st.sampled_from(EDGE_INTS))),
    "corner_cutting": either(st.booleans()),
    "w_alt": either(num(0.0, 5.0)),
    "w_obs": either(num(0.0, 5.0)),
    "penalty": names("heuristic", "edge_cost"),
    "max_expansions": either(st.one_of(st.none(), st.integers(0, 10_000), st.sampled_from(EDGE_INTS))),
    "density_outside": names("free", "occupied"),
    "weight": either(st.one_of(st.none(), num(1.0, 3.0))),
    "algorithm": names("astar", "jps", "auto"),
}
PIPELINE_PARAMS: dict[str, st.SearchStrategy[Any]] = {
    "scene_or_grid": either(st.one_of(instances("Scene"), instances("VoxelGrid"))),
    **{k: v for k, v in PLANNER_PARAMS.items() if k not in ("grid", "algorithm")},
    "uav_radius_m": either(num(0.0, 1.0)),
    "resolution_m": resolution(0.5),
    "density_threshold": either(num(0.0, 1.0)),
    "angle_threshold_deg": either(num(0.0, 180.0)),
    "check_line_of_sight": either(st.booleans()),
    "degree": either(st.one_of(st.integers(0, 11), st.sampled_from(EDGE_INTS))),
    "alpha": either(num(0.0, 1.0)),
    "w_low": either(num(0.0, 20.0)),
    "w_high": either(num(0.0, 20.0)),
    "eps": either(num(0.0, 1.0)),
    "knots": names("chord_length", "clamped_uniform"),
    "v_max": either(num(0.5, 10.0)),
    "a_max": either(num(0.5, 10.0)),
    "samples": count(0, 200),
    "max_spacing_m": either(st.one_of(st.none(), st.floats(0.05, 5.0), st.sampled_from([0.0, -1.0, NAN, INF, 5e-324, 1e-12]))),
    "norm": names("euclidean", "per_axis"),
    # Spacings below a few centimetres are valid but slow (the sample count is capped at 10^6).
    "certify_spacing_m": either(st.one_of(st.floats(0.02, 1.0), st.sampled_from([0.0, -1.0, NAN, INF, 1e300]))),
    "alpha_step": either(num(0.0, 1.0)),
    "max_alpha": either(num(0.0, 1.0)),
    "max_refinements": count(0, 20),
    "bound_curvature": either(st.booleans()),
}
PROFILE_PARAMS: dict[str, st.SearchStrategy[Any]] = {
    "curve": either(instances("NurbsCurve")),
    "v_max": either(num(0.5, 10.0)),
    "a_max": either(num(0.5, 10.0)),
    "samples": count(0, 200),
    "max_spacing_m": PIPELINE_PARAMS["max_spacing_m"],
    "norm": names("euclidean", "per_axis"),
}
# Flights end at `max_time_s`: at most a few simulated seconds at a step of at least 1 ms.
SIM_TIME = {
    "dt": split(
        st.floats(0.001, 0.05),
        st.one_of(
            st.sampled_from([0.0, -0.01, 0.06, NAN, INF, 5e-324]),
            junk().filter(lambda v: not (isinstance(v, float) and 0 < v < 0.001)),
        ),
    ),
    # Not inf or 1e300: a flight that never reaches its goal would run (nearly) for ever.
    "max_time_s": split(st.floats(0.05, 3.0), st.sampled_from([0.0, -1.0, NAN, -INF, *WRONG_TYPES])),
}

URBAN = {
    "size_m": either(st.tuples(num(5, 60), num(5, 60), num(2, 25))),
    "obstacles": count(0, 12),
    "seed": either(st.one_of(st.integers(0, 2**64 - 1), st.sampled_from(EDGE_INTS))),
    "start": point(0, 60),
    "goal": point(0, 60),
    "min_footprint_m": either(num(0, 20)),
    "max_footprint_m": either(num(0, 20)),
    "min_height_m": either(num(0, 25)),
    "max_height_m": either(num(0, 25)),
    "keep_clear_m": either(num(0, 5)),
    "uav_radius_m": either(num(0, 2)),
    "resolution_m": resolution(0.5),
    "max_attempts": count(1, 10),
}
MOVERS = {
    "movers": count(0, 6),
    "mover_speed_mps": either(st.tuples(num(0, 2), num(0, 2))),
    "mover_seed": URBAN["seed"],
    "mover_altitude_m": either(st.tuples(num(0, 25), num(0, 25))),
    "mover_size_m": either(st.tuples(num(0, 4), num(0, 4), num(0, 4))),
}
URBAN |= MOVERS
CITY = {
    "size_m": either(st.tuples(num(10, 400), num(10, 400), num(5, 150))),
    "seed": URBAN["seed"],
    "block_m": either(num(0, 100)),
    "street_m": either(num(0, 40)),
    "median_height_m": either(num(0, 50)),
    "height_sigma": either(num(0, 2)),
    "min_height_m": either(num(0, 50)),
    "max_height_m": either(num(0, 150)),
    "empty_lot_share": either(num(0, 1)),
    "max_setback_m": either(num(0, 10)),
    **MOVERS,
}
MAP_OPTIONS = {
    "resolution": st.one_of(st.none(), resolution(0.5)),
    "origin": st.one_of(st.none(), point(-5, 5)),
    "shape": either(st.one_of(st.none(), st.tuples(st.integers(-1, 40), st.integers(-1, 40), st.integers(-1, 20)), cell())),
}

FUZZ: dict[str, Spec] = {
    # --- module functions
    "fly": Spec(
        {
            "scene_or_grid": PIPELINE_PARAMS["scene_or_grid"],
            "start": point(),
            "goal": point(),
            "heuristic": names(*HEURISTICS),
            "smooth": either(st.booleans()),
            "uav_radius_m": either(num(0.0, 1.0)),
            "follower": st.one_of(st.none(), names("triplet", "trajectory")),
            # Mostly left out: each applies to the triplet follower only (else a refusal before
            # planning), so most examples still plan and fly.
            "triplet_reach": rarely(names("clearance", "fixed")),
            "reach_gain": rarely(either(num(0.5, 5.0))),
            "reach_min_m": rarely(either(num(0.05, 1.0))),
            "slack_speed_gain": rarely(either(num(0.0, 3.0))),
            "slack_speed_min_mps": rarely(either(num(0.1, 1.0))),
        },
        kwargs=st.builds(
            lambda a, b, c: {**a, **b, **c},
            pipeline_kwargs(exclude=("heuristic", "uav_radius_m")),
            sim_kwargs(),
            st.fixed_dictionaries(SIM_TIME),
        ),
    ),
    "plan_path": Spec(
        {
            "scene_or_grid": PIPELINE_PARAMS["scene_or_grid"],
            "start": point(),
            "goal": point(),
            "heuristic": names(*HEURISTICS),
            "uav_radius_m": either(num(0.0, 1.0)),
            "alpha": either(num(0.0, 1.0)),
            "v_max": either(num(0.5, 10.0)),
            "a_max": either(num(0.5, 10.0)),
        },
        kwargs=pipeline_kwargs(exclude=("heuristic", "uav_radius_m", "alpha", "v_max", "a_max")),
    ),
    "simulate": Spec(
        {
            "reference": either(st.one_of(instances("NurbsCurve"), instances("Trajectory"), float_array(5))),
            "follower": st.one_of(st.none(), names("triplet", "trajectory")),
            **SIM_TIME,
        },
        kwargs=sim_kwargs(),
        required=("max_time_s",),
    ),
    "time_optimal": Spec(PROFILE_PARAMS),
    "trapezoidal": Spec(PROFILE_PARAMS),
    "write_mcap": Spec({"path": out_path(), "result": either(st.one_of(instances("FlyResult"), instances("Flight")))}, paths=True),
    # --- OccupancyMap
    "OccupancyMap.__new__": Spec(
        {
            "bounds": either(st.tuples(num(-5, 5), num(-5, 5), num(-5, 5), num(0, 10), num(0, 10), num(0, 10))),
            "resolution": resolution(),
            "prob_hit": either(num(0, 1)),
            "prob_miss": either(num(0, 1)),
            "clamp_min": either(num(0, 1)),
            "clamp_max": either(num(0, 1)),
            "threshold": either(num(0, 1)),
            "max_range_m": either(st.one_of(st.none(), num(0, 20))),
            "decay_per_s": either(num(0, 2)),
        }
    ),
    "OccupancyMap.load_octomap": Spec({"path": map_path()}, paths=True),
    "OccupancyMap.insert_scan": Spec(
        {"origin": point(), "points": either(float_array(8, lo=-3.0, hi=10.0)), "time_s": either(st.one_of(st.none(), num(0, 100)))},
        receiver="OccupancyMap",
    ),
    "OccupancyMap.classify": Spec({"points": either(float_array(8))}, receiver="OccupancyMap"),
    "OccupancyMap.log_odds": Spec({"points": either(float_array(8))}, receiver="OccupancyMap"),
    "OccupancyMap.to_grid": Spec({"unknown": names("occupied", "free")}, receiver="OccupancyMap"),
    "OccupancyMap.save_octomap": Spec({"path": out_path()}, receiver="OccupancyMap", paths=True),
    "OccupancyMap.observed": Spec(receiver="OccupancyMap"),
    # --- Lidar, DepthCamera
    "Lidar.__new__": Spec(
        {
            "channels": count(1, 8),
            "horizontal_samples": count(1, 32),
            "vertical_fov_deg": either(st.tuples(num(-100, 100), num(-100, 100))),
            "range_m": either(num(0, 50)),
            "noise_std_m": either(num(0, 1)),
            "seed": either(st.sampled_from(EDGE_INTS)),
            "rate_hz": either(num(0, 100)),
        }
    ),
    "Lidar.scan": Spec(SCAN_PARAMS, receiver="Lidar"),
    "Lidar.directions": Spec(receiver="Lidar"),
    "DepthCamera.__new__": Spec(
        {
            "width": count(1, 16),
            "height": count(1, 16),
            "horizontal_fov_deg": either(num(0, 200)),
            "range_m": either(num(0, 50)),
            "noise_std_m": either(num(0, 1)),
            "seed": either(st.sampled_from(EDGE_INTS)),
            "rate_hz": either(num(0, 100)),
        }
    ),
    "DepthCamera.scan": Spec(SCAN_PARAMS, receiver="DepthCamera"),
    "DepthCamera.z_depths": Spec({"scan": either(instances("Scan"))}, receiver="DepthCamera"),
    "DepthCamera.directions": Spec(receiver="DepthCamera"),
    # --- VoxelGrid
    "VoxelGrid.__new__": Spec({"occupancy": either(occupancy()), "resolution": resolution(), "origin": point(-1e3, 1e3)}),
    "VoxelGrid.load_3dmap": Spec({"path": map_path()}, paths=True),
    "VoxelGrid.load": Spec(
        {
            "path": map_path(),
            **MAP_OPTIONS,
            "unknown": names("free", "occupied"),
            "min_points": count(0, 300),
            "fill": names("auto", "surface", "solid"),
            "origin_lonlat": either(st.one_of(st.none(), st.tuples(num(-200, 200), num(-100, 100)))),
            "height_key": either(st.sampled_from(["height", "levels", "building:levels", ""])),
            "default_height_m": either(st.one_of(st.none(), num(0, 30))),
            "return_report": either(st.booleans()),
        },
        paths=True,
    ),
    "VoxelGrid.from_points": Spec(
        {
            "points": either(float_array(8, lo=-3.0, hi=30.0)),
            "resolution": resolution(),
            **{k: v for k, v in MAP_OPTIONS.items() if k != "resolution"},
            "min_points": count(0, 300),
            "return_report": either(st.booleans()),
        }
    ),
    "VoxelGrid.from_mesh": Spec(
        {
            "vertices": either(float_array(6, lo=-3.0, hi=20.0)),
            "faces": either(
                st.one_of(
                    st.lists(st.tuples(st.integers(-1, 7), st.integers(-1, 7), st.integers(-1, 7)), max_size=5),
                    st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5), st.integers(0, 5)), max_size=5).map(np.array),
                    st.sampled_from([[[0, 1, 2]], np.array([[0, 1, 2]], dtype=np.uint64), [[2**40, 0, 1]], [[0, 1]], [[0.0, 1.0, 2.0]]]),
                )
            ),
            "resolution": resolution(),
            **{k: v for k, v in MAP_OPTIONS.items() if k != "resolution"},
            "fill": names("auto", "surface", "solid"),
        }
    ),
    "VoxelGrid.save_octomap": Spec({"path": out_path()}, receiver="VoxelGrid", paths=True),
    "VoxelGrid.inflate": Spec({"radius_m": either(num(0.0, 3.0))}, receiver="VoxelGrid"),
    "VoxelGrid.density": Spec({"outside": names("free", "occupied")}, receiver="VoxelGrid"),
    "VoxelGrid.distance_field": Spec(receiver="VoxelGrid"),
    "VoxelGrid.world_to_cell": Spec({"point": point()}, receiver="VoxelGrid"),
    "VoxelGrid.cell_center": Spec({"cell": either(cell())}, receiver="VoxelGrid"),
    # --- Scene
    "Scene.__new__": Spec(
        {
            "bounds": either(st.one_of(st.tuples(*[num(-5, 20)] * 6), st.sampled_from([(0, 0, 0, 8, 8, 4)]))),
            "boxes": either(float_array(4, cols=st.sampled_from([6, 6, 6, 5]), lo=-2, hi=10)),
        }
    ),
    "Scene.random_urban": Spec(URBAN, required=("max_attempts", "size_m")),
    "Scene.city": Spec(CITY, required=("size_m",)),
    "Scene.voxelize": Spec({"resolution": resolution()}, receiver="Scene"),
    "Scene.add_mover": Spec(
        {"size_m": point(0, 3), "path": either(float_array(4, cols=st.sampled_from([4, 4, 4, 3]))), "loop": either(st.booleans())},
        receiver="Scene",
    ),
    "Scene.movers_at": Spec({"t_s": either(num(-10, 10))}, receiver="Scene"),
    # --- Mover
    "Mover.__new__": Spec(
        {"size_m": point(0, 3), "path": either(float_array(4, cols=st.sampled_from([4, 4, 4, 3]))), "loop": either(st.booleans())}
    ),
    "Mover.aabb_at": Spec({"t_s": either(num(-10, 10))}, receiver="Mover"),
    # --- LivePlanner
    "LivePlanner.__new__": Spec({**PLANNER_PARAMS, "radius_m": either(num(0.0, 1.0))}),
    "LivePlanner.update": Spec(
        {
            "occupancy_map": either(instances("OccupancyMap")),
            "unknown": names("free", "occupied"),
            "first_cell": either(st.one_of(st.none(), cell())),
            "dims": either(st.one_of(st.none(), cell())),
        },
        receiver="LivePlanner",
    ),
    "LivePlanner.update_cells": Spec({"cells": either(float_array(6)), "occupied": either(st.booleans())}, receiver="LivePlanner"),
    "LivePlanner.plan": Spec({"start": point(), "goal": point()}, receiver="LivePlanner"),
    "LivePlanner.plan_cells": Spec({"start_cell": either(cell()), "goal_cell": either(cell())}, receiver="LivePlanner"),
    # --- Planner
    "Planner.__new__": Spec(PLANNER_PARAMS),
    "Planner.plan": Spec({"start": point(), "goal": point()}, receiver="Planner"),
    "Planner.plan_cells": Spec({"start_cell": either(cell()), "goal_cell": either(cell())}, receiver="Planner"),
    "Planner.plan_many": Spec(
        {
            "starts": either(float_array(4, lo=-1, hi=9)),
            "goals": either(float_array(4, lo=-1, hi=9)),
            "threads": either(st.one_of(st.none(), st.integers(0, 4), st.sampled_from(EDGE_INTS))),
        },
        receiver="Planner",
    ),
    # --- PlannedPath and Waypoints
    "PlannedPath.simplify": Spec(
        {
            "density_threshold": either(num(0.0, 1.0)),
            "angle_threshold_deg": either(num(0.0, 180.0)),
            "uav_radius_m": either(num(0.0, 2.0)),
            "check_line_of_sight": either(st.booleans()),
        },
        receiver="PlannedPath",
    ),
    # --- NurbsCurve
    "NurbsCurve.__new__": Spec(
        {
            "control_points": either(float_array(5)),
            "weights": either(vector(6, -0.5, 3.0)),
            "knots": either(
                st.one_of(
                    vector(10, -0.5, 1.5),
                    st.sampled_from([[0, 0, 0, 1, 1, 1], [0, 0, 1, 1], [0, 0, 0, 0.5, 1, 1, 1], [0, 0, 0, 0, 1, 1, 1, 1]]),
                )
            ),
            "degree": either(st.one_of(st.integers(0, 11), st.sampled_from(EDGE_INTS))),
        }
    ),
    "NurbsCurve.from_waypoints": Spec(
        {
            "points": either(st.one_of(float_array(6), instances("Waypoints").map(lambda w: w.points))),
            "d_obs": either(st.one_of(vector(6, -0.2, 1.2), instances("Waypoints").map(lambda w: w.d_obs))),
            # The smoothing settings, drawn as for Pipeline.
            **{k: PIPELINE_PARAMS[k] for k in ("degree", "alpha", "w_low", "w_high", "eps", "knots")},
        }
    ),
    "NurbsCurve.evaluate": Spec({"u": either(params_u())}, receiver="NurbsCurve"),
    "NurbsCurve.derivative": Spec(
        {"u": either(params_u()), "order": either(st.one_of(st.integers(-1, 4), st.sampled_from(EDGE_INTS)))},
        receiver="NurbsCurve",
    ),
    "NurbsCurve.curvature": Spec({"u": either(params_u())}, receiver="NurbsCurve"),
    "NurbsCurve.length": Spec(receiver="NurbsCurve"),
    "NurbsCurve.arc_length_between": Spec({"u0": either(num(-0.2, 1.2)), "u1": either(num(-0.2, 1.2))}, receiver="NurbsCurve"),
    "NurbsCurve.parameter_at_length": Spec({"s": either(num(-1.0, 20.0))}, receiver="NurbsCurve"),
    "NurbsCurve.parameters_by_arc_length": Spec({"n": count(0, 500)}, receiver="NurbsCurve"),
    "NurbsCurve.sample_by_arc_length": Spec({"n": count(0, 500)}, receiver="NurbsCurve"),
    # --- ObstacleWorld
    "ObstacleWorld.from_boxes": Spec({"boxes": either(float_array(4, cols=st.sampled_from([6, 6, 6, 3]), lo=-2, hi=10))}),
    "ObstacleWorld.from_scene": Spec({"scene": either(instances("Scene"))}),
    "ObstacleWorld.from_grid": Spec({"grid": either(instances("VoxelGrid"))}),
    "ObstacleWorld.certify": Spec(
        {"points": either(float_array(8)), "radius_m": either(num(0.0, 3.0))},
        receiver="ObstacleWorld",
    ),
    "ObstacleWorld.distance_to_nearest": Spec({"point": point()}, receiver="ObstacleWorld"),
    "ObstacleWorld.distance_to_nearest_at": Spec({"point": point(), "t_s": either(num(-10, 10))}, receiver="ObstacleWorld"),
    "ObstacleWorld.movers_at": Spec({"t_s": either(num(-10, 10))}, receiver="ObstacleWorld"),
    # --- Pipeline
    "Pipeline.__new__": Spec(PIPELINE_PARAMS),
    "Pipeline.run": Spec({"start": point(), "goal": point()}, receiver="Pipeline"),
    # --- GuidanceModel
    "GuidanceModel.__new__": Spec(
        {
            "mass_kg": either(num(0.0, 5.0)),
            "pd_roll": either(st.tuples(num(0, 5000), num(0, 200))),
            "pd_pitch": either(st.tuples(num(0, 5000), num(0, 200))),
            "p_yaw_rate": either(num(0, 5000)),
            "p_thrust": either(num(0, 5000)),
            "gravity": either(num(0, 20)),
        }
    ),
    "GuidanceModel.derivative": Spec(
        {"state": either(vector(14, -3, 3)), "control": either(vector(5, -3, 3))},
        receiver="GuidanceModel",
    ),
    "GuidanceModel.step": Spec(
        {"state": either(vector(14, -3, 3)), "control": either(vector(5, -3, 3)), "dt": either(num(0.0, 10.0))},
        receiver="GuidanceModel",
    ),
}

INTENT_PARAMS: dict[str, st.SearchStrategy[Any]] = {
    "id": either(st.one_of(st.integers(0, 100), st.sampled_from(EDGE_INTS))),
    "start": point(-5, 65),
    "goal": point(-5, 65),
    "earliest_departure_s": either(num(0, 1000)),
    "latest_arrival_s": either(st.one_of(st.none(), num(0, 2000))),
    "v_max_mps": either(num(0.5, 10)),
    "a_max_mps2": either(num(0.5, 5)),
    "priority": either(st.integers(-3, 3)),
}
SEPARATION = {"separation_h_m": either(num(0, 50)), "separation_v_m": either(num(0, 20))}
# A flight's time window, as `add_zones` and the mission exports take it.
WINDOW = either(
    st.one_of(
        st.none(),
        st.tuples(num(0, 2e9), num(0, 2e9)),
        st.just(("2026-01-01T00:00:00Z", "2026-01-02")),
        st.just(("yesterday", 0.0)),
    )
)

FUZZ.update(
    {
        "Intent.__new__": Spec(INTENT_PARAMS),
        "Airspace.__new__": Spec(
            {
                "grid": either(instances("VoxelGrid")),
                **SEPARATION,
                "rest": names("pad", "hover"),
                "hold_s": either(num(0, 100)),
                "uav_radius_m": either(num(0, 2)),
                "cruise_altitudes_m": either(st.one_of(st.none(), st.lists(num(0, 40), max_size=4))),
                "delay_step_s": either(num(0, 60)),
                "max_delay_s": either(num(0, 900)),
                "retime_factors": either(st.lists(num(0.5, 3), max_size=3)),
                "sipp_spacing_m": either(num(0, 50)),
                "sipp_level_m": either(num(0, 20)),
                "sipp_max_expansions": either(st.one_of(st.integers(0, 200), st.sampled_from(EDGE_INTS))),
            }
        ),
        "Airspace.load": Spec({"path": map_path(), "grid": either(instances("VoxelGrid"))}, paths=True),
        "Airspace.save": Spec({"path": out_path()}, receiver="Airspace", paths=True),
        "Airspace.request": Spec({"intent": either(instances("Intent"))}, receiver="Airspace"),
        "Airspace.request_many": Spec({"intents": either(st.lists(instances("Intent"), max_size=3))}, receiver="Airspace"),
        "Airspace.cancel": Spec({"id": either(st.one_of(st.integers(0, 3), st.sampled_from(EDGE_INTS)))}, receiver="Airspace"),
        "Airspace.reservations": Spec(receiver="Airspace"),
        "Airspace.conflicts_of": Spec(
            {
                "flight": either(st.one_of(instances("Reservation"), instances("Trajectory"))),
                "departure_s": either(num(0, 1000)),
            },
            receiver="Airspace",
        ),
        "Airspace.random_intents": Spec(
            {
                "count": either(st.one_of(st.integers(0, 5), st.sampled_from(EDGE_INTS))),
                "seed": either(st.integers(0, 10)),
                "window_s": either(num(0, 1000)),
                "min_distance_m": either(num(0, 80)),
                "height_m": either(num(0, 30)),
                "clearance_m": either(num(0, 5)),
            },
            receiver="Airspace",
        ),
        "Airspace.to_frame": Spec(receiver="Airspace"),
        "Airspace.simulate": Spec(
            {
                "dt_s": either(num(0.01, 0.1)),
                "wind": either(vector(3, -5, 5)),
                "gust_rms_mps": either(num(0, 2)),
                "seed": either(st.integers(0, 10)),
            },
            receiver="Airspace",
            required=("dt_s",),
        ),
        "Reservation.position": Spec({"t_s": either(st.one_of(num(-10, 500), float_array(4, lo=-10, hi=500)))}, receiver="Reservation"),
        "Reservation.sample": Spec({"dt_s": either(num(0.5, 50))}, receiver="Reservation", required=("dt_s",)),
        "conflicts": Spec({"a": either(instances("Reservation")), "b": either(instances("Reservation")), **SEPARATION}),
        "explore": Spec(
            {
                "world": either(st.one_of(instances("Scene"), instances("VoxelGrid"))),
                "start": point(),
                "goal": point(),
                "sensor": either(st.one_of(st.none(), instances("Lidar"), instances("DepthCamera"))),
                "resolution_m": either(num(0.5, 2)),
                "replan_rate_hz": either(num(1, 20)),
                "horizon_m": either(num(1, 20)),
                "uav_radius_m": either(num(0, 1)),
                "max_time_s": num(0, 3),
                "v_max_mps": either(num(0.5, 5)),
                "a_max_mps2": either(num(0.5, 5)),
                "compute_optimum": either(st.booleans()),
                "mcap": either(st.one_of(st.none(), out_path())),
            },
            required=("max_time_s",),
            paths=True,
        ),
        "ExploreResult.replans_frame": Spec(receiver="ExploreResult"),
        "VoxelGrid.with_terrain": Spec(
            {
                "dem": either(instances("Dem")),
                "frame": either(instances("GeoFrame")),
                "max_agl": either(st.one_of(st.none(), num(0, 200))),
                "min_agl": either(st.one_of(st.none(), num(0, 50))),
                "exempt": either(st.one_of(st.none(), float_array(3, st.just(2)))),
                "exempt_radius": either(num(0, 50)),
            },
            receiver="VoxelGrid",
        ),
        "GeoFrame.__new__": Spec({"lon": num(-180, 180), "lat": num(-90, 90), "alt": num(-500, 9000)}),
        "GeoFrame.to_local": Spec({"lonlatalt": either(float_array(6))}, receiver="GeoFrame"),
        "GeoFrame.to_geodetic": Spec({"points": either(float_array(6))}, receiver="GeoFrame"),
        "GeoFrame.with_alt": Spec({"alt": num(-500, 9000)}, receiver="GeoFrame"),
        "Dem.load": Spec({"path": map_path(), "void_fill": either(st.one_of(st.none(), num(-100, 100)))}, paths=True),
        "Dem.heights_at": Spec({"lonlat": either(float_array(6, st.just(2), lo=-1.0, hi=2.0))}, receiver="Dem"),
        "Dem.ground_z": Spec(
            {"frame": either(instances("GeoFrame")), "xy": either(float_array(6, st.just(2), lo=-1e3, hi=1e3))}, receiver="Dem"
        ),
        "add_terrain": Spec(
            {
                "grid": either(instances("VoxelGrid")),
                "dem": either(instances("Dem")),
                "frame": either(instances("GeoFrame")),
                "max_agl": either(st.one_of(st.none(), num(0, 200))),
                "min_agl": either(st.one_of(st.none(), num(0, 50))),
                "exempt": either(st.one_of(st.none(), float_array(3, st.just(2)))),
                "exempt_radius": either(num(0, 50)),
            }
        ),
        "Zones.load": Spec({"path": map_path()}, paths=True),
        "add_zones": Spec(
            {
                "grid": either(instances("VoxelGrid")),
                "zones": either(instances("Zones")),
                "frame": either(instances("GeoFrame")),
                "authorised": either(st.lists(st.sampled_from(["A", "P", "", "x"]), max_size=3)),
                "window": WINDOW,
                "dem": either(st.one_of(st.none(), instances("Dem"))),
            }
        ),
        "export_mission": Spec(
            {
                "path": either(st.sampled_from(["m.plan", "m.waypoints", "m.kml", "m.geojson", "m.gpx"])),
                "pipeline": either(st.just(objects()["Pipeline"][0])),
                "result": either(instances("PipelineResult")),
                "frame": either(instances("GeoFrame")),
                "dem": either(st.one_of(st.none(), instances("Dem"))),
                "max_items": either(st.one_of(st.integers(0, 600), st.sampled_from(EDGE_INTS))),
                "tolerance": either(num(0.01, 2.0)),
                "acceptance_radius": either(num(0.0, 2.0)),
                "speed_step": either(num(0.0, 2.0)),
                "alt_frame": names("relative", "amsl", "terrain"),
                "end": names("hold", "land"),
                "zones": either(st.one_of(st.none(), instances("Zones"))),
                "authorised": either(st.lists(st.sampled_from(["A", "P", ""]), max_size=2)),
                "window": WINDOW,
            },
            paths=True,
        ),
        **{
            f"{cls}.export": Spec(
                {
                    "path": either(st.sampled_from(["m.plan", "m.waypoints", "m.kml", "m.geojson", "m.gpx"])),
                    "frame": either(instances("GeoFrame")),
                    "dem": either(st.one_of(st.none(), instances("Dem"))),
                    "max_items": either(st.one_of(st.integers(0, 600), st.sampled_from(EDGE_INTS))),
                    "tolerance": either(num(0.01, 2.0)),
                    "alt_frame": names("relative", "amsl", "terrain"),
                    "end": names("hold", "land"),
                    "zones": either(st.one_of(st.none(), instances("Zones"))),
                    "authorised": either(st.lists(st.sampled_from(["A", "P", ""]), max_size=2)),
                    "window": WINDOW,
                },
                receiver=cls,
                paths=True,
            )
            for cls in ("PipelineResult", "FlyResult")
        },
    }
)

# Classes without a constructor: calling them must raise TypeError, whatever the arguments.
for _name in (
    "PlannedPath",
    "Waypoints",
    "Trajectory",
    "ObstacleWorld",
    "Certificate",
    "PipelineResult",
    "Flight",
    "FlyResult",
    "Dem",
    "Zones",
    "Reservation",
    "ExploreResult",
):
    FUZZ[f"{_name}.__new__"] = Spec(positional=3)
FUZZ["Scan.__new__"] = Spec(positional=3)

# Special methods every class may define: called on every instance with junk.
SPECIAL = ("__repr__", "__eq__", "__ne__", "__len__", "__bool__")


# --------------------------------------------------------------------------------------------
# The surface and the call


def public_classes() -> dict[str, type]:
    return {n: getattr(ds, n) for n in ds.__all__ if isinstance(getattr(ds, n), type) and not issubclass(getattr(ds, n), BaseException)}


def public_functions() -> list[str]:
    return [n for n in ds.__all__ if callable(getattr(ds, n)) and not isinstance(getattr(ds, n), type)]


def public_methods(cls: type) -> list[str]:
    """Public methods, static methods and the constructor (properties are read in
    :func:`test_every_property_reads`)."""
    out = ["__new__"]
    for name in dir(cls):
        if name.startswith("_"):
            continue
        static = inspect.getattr_static(cls, name)
        if isinstance(static, property) or type(static).__name__ == "getset_descriptor":
            continue
        out.append(name)
    return out


def surface() -> set[str]:
    names_ = set(public_functions())
    for cname, cls in public_classes().items():
        names_ |= {f"{cname}.{m}" for m in public_methods(cls)}
    return names_


def test_fuzz_table_covers_the_surface() -> None:
    """A new public function or method must get a row in FUZZ (and a removed one loses it)."""
    have = surface()
    assert have - set(FUZZ) == set(), f"public callables missing from the fuzz table: {sorted(have - set(FUZZ))}"
    assert set(FUZZ) - have == set(), f"fuzz rows for names that are not public: {sorted(set(FUZZ) - have)}"


@pytest.fixture(autouse=True)
def _in_scratch(monkeypatch: pytest.MonkeyPatch) -> None:
    """Junk strings are valid relative paths: whatever a call writes lands in the scratch
    directory, not in the work tree."""
    monkeypatch.chdir(objects()["scratch"])


def resolve(name: str, receiver: Any) -> Callable[..., Any]:
    if "." not in name:
        return getattr(ds, name)
    cname, member = name.split(".")
    cls = getattr(ds, cname)
    if member == "__new__":
        return cls
    return getattr(receiver, member) if receiver is not None else getattr(cls, member)


def signature_of(name: str) -> inspect.Signature | None:
    try:
        return inspect.signature(resolve(name, None))
    except (TypeError, ValueError):
        return None


@st.composite
def calls(draw: st.DrawFn, name: str) -> tuple[Any, list[Any], dict[str, Any]]:
    """``(receiver, args, kwargs)`` for one call of ``name``, in a mode drawn first (see
    :data:`MODE`)."""
    spec = FUZZ[name]
    sig = signature_of(name)
    mode = draw(st.sampled_from(["clean", "clean", "edge", "edge", "junk"]))
    MODE[0] = "clean" if mode == "junk" else mode
    try:
        receiver = draw(instances(spec.receiver)) if spec.receiver else None
        if sig is None:
            return receiver, draw(st.lists(junk(), max_size=spec.positional)), {}
        named = [p for p in sig.parameters.values() if p.name != "self"]
        spoiled = draw(st.sampled_from([p.name for p in named])) if mode == "junk" and named else None
        args: list[Any] = []
        kwargs: dict[str, Any] = {}
        positional_ok = True
        for p in named:
            if p.kind is p.VAR_KEYWORD:
                if spec.kwargs is not None:
                    extra = draw(spec.kwargs if p.name != spoiled else st.dictionaries(st.text(max_size=4), junk(), max_size=2))
                    kwargs.update({k: v for k, v in extra.items() if k not in kwargs})
                continue
            if p.name == spoiled:
                value = draw(st.one_of(junk(), st.just(OMIT)))
            elif p.default is p.empty or p.name in spec.required:
                value = draw(spec.params.get(p.name, junk()))
            else:
                # Optional arguments are left out a third of the time (their defaults apply).
                strategy = spec.params.get(p.name, junk())
                value = draw(st.one_of(st.just(OMIT), strategy, strategy))
            if value is OMIT:
                positional_ok = False
                continue
            # Positional where allowed (sometimes), keyword otherwise.
            if p.kind is p.POSITIONAL_OR_KEYWORD and positional_ok and draw(st.booleans()):
                args.append(value)
            else:
                positional_ok = False
                kwargs[p.name] = value
        return receiver, args, kwargs
    finally:
        MODE[0] = "edge"


def check_call(name: str, call: Callable[[], Any], paths: bool) -> None:
    allowed = (*ALLOWED, OSError) if paths else ALLOWED
    try:
        call()
    except allowed:
        pass
    except BaseException as err:  # noqa: BLE001 - anything else (PanicException is a BaseException)
        if isinstance(err, (KeyboardInterrupt, SystemExit)):
            raise
        raise AssertionError(f"{name} raised {type(err).__module__}.{type(err).__qualname__}: {err}") from err


@pytest.mark.parametrize("name", sorted(FUZZ))
def test_fuzz_call(name: str) -> None:
    spec = FUZZ[name]

    @FUZZ_SETTINGS
    @given(call=calls(name))
    def run(call: tuple[Any, list[Any], dict[str, Any]]) -> None:
        receiver, args, kwargs = call
        target = resolve(name, receiver)
        check_call(name, lambda: target(*args, **kwargs), spec.paths)

    run()


@pytest.mark.parametrize("cls", sorted(public_classes()))
def test_fuzz_special_methods(cls: str) -> None:
    """``repr``, ``==``, ``!=``, ``len`` and ``bool`` of every instance, against junk."""
    runtime = public_classes()[cls]

    @FUZZ_SETTINGS
    @given(receiver=instances(cls), other=st.one_of(junk(), instances(cls)))
    def run(receiver: Any, other: Any) -> None:
        for special in SPECIAL:
            if special not in vars(runtime):
                continue
            if special in ("__eq__", "__ne__"):
                check_call(f"{cls}.{special}", lambda special=special: getattr(receiver, special)(other), False)
                check_call(f"{cls}.{special}", lambda: (receiver == other, other != receiver), False)
            else:
                check_call(f"{cls}.{special}", getattr(receiver, special), False)

    run()


@pytest.mark.parametrize("cls", sorted(public_classes()))
def test_every_property_reads(cls: str) -> None:
    """Every property of every instance reads without raising."""
    runtime = public_classes()[cls]
    props = [
        n
        for n in dir(runtime)
        if not n.startswith("_")
        and (
            isinstance(inspect.getattr_static(runtime, n), property)
            or type(inspect.getattr_static(runtime, n)).__name__ == "getset_descriptor"
        )
    ]
    for obj in objects()[cls]:
        for prop in props:
            getattr(obj, prop)


def test_allowed_exceptions_are_what_the_package_raises() -> None:
    """The contract's exception types are the package's own tree: InvalidInputError is both."""
    assert issubclass(ds.InvalidInputError, ds.DastarError) and issubclass(ds.InvalidInputError, ValueError)
    for cls in (ds.NoPathError, ds.BudgetExhaustedError, ds.MapFormatError, ds.SceneGenerationError, ds.CertificationError):
        assert issubclass(cls, ds.DastarError)


# --------------------------------------------------------------------------------------------
# What the fuzzing found, one regression test each.


def test_absurd_sample_counts_are_refused_not_allocated() -> None:
    """``time_optimal(curve, samples=2**40)`` and ``sample_by_arc_length(2**40)`` aborted the
    interpreter on an 8 TiB allocation."""
    curve = objects()["NurbsCurve"][0]
    for n in (2**26 + 1, 2**40, 2**63):
        with pytest.raises(ds.InvalidInputError, match="samples"):
            curve.sample_by_arc_length(n)
        with pytest.raises(ds.InvalidInputError, match="samples"):
            curve.parameters_by_arc_length(n)
    for profile in (ds.time_optimal, ds.trapezoidal):
        for max_spacing_m in (None, 0.75):
            with pytest.raises(ds.InvalidInputError, match="samples"):
                profile(curve, samples=2**40, max_spacing_m=max_spacing_m)
    with pytest.raises(ds.InvalidInputError, match="samples"):
        ds.plan_path(objects()["Scene"][0], START, GOAL, samples=2**40)
    assert len(curve.sample_by_arc_length(1000)) == 1000


def test_huge_shapes_and_counts_of_map_readers_are_invalid_input() -> None:
    """``shape=(2**70, 1, 1)`` and ``min_points=2**70`` raised a bare OverflowError."""
    ply = EXAMPLE_MAPS / "block.ply"
    for shape in ((2**70, 1, 1), (1, -(2**70), 1), (1, 1, 2**200)):
        with pytest.raises(ds.InvalidInputError, match="shape"):
            ds.VoxelGrid.load(ply, resolution=1.0, origin=(0, 0, 0), shape=shape)
        with pytest.raises(ds.InvalidInputError, match="shape"):
            ds.VoxelGrid.from_points(np.zeros((1, 3)), 1.0, origin=(0, 0, 0), shape=shape)
        with pytest.raises(ds.InvalidInputError, match="shape"):
            ds.VoxelGrid.from_mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], 1.0, origin=(0, 0, 0), shape=shape)
    for count_ in (2**70, -(2**70)):
        with pytest.raises(ds.InvalidInputError, match="min_points"):
            ds.VoxelGrid.load(ply, resolution=1.0, min_points=count_)
        with pytest.raises(ds.InvalidInputError, match="min_points"):
            ds.VoxelGrid.from_points(np.zeros((1, 3)), 1.0, min_points=count_)
    grid, report = ds.VoxelGrid.from_points(np.zeros((2, 3)), 1.0, min_points=np.int64(2), return_report=True)
    assert grid.occupied_count == 1 and report["binned"] == 2


def test_complex_numbers_are_not_taken_for_points() -> None:
    """A complex array as ``bounds`` or ``size_m`` lost its imaginary parts behind a
    ComplexWarning (an exception under ``-W error``, silent truncation otherwise)."""
    with pytest.raises(TypeError, match="complex"):
        ds.Scene(np.array([1 + 2j, 0, 0, 8, 8, 4]), [])
    with pytest.raises(TypeError, match="complex"):
        ds.Scene.city(size_m=np.array([100 + 1j, 100, 50]))
    with pytest.raises(TypeError, match="complex"):
        objects()["Planner"][0].plan([0.5, 0.5, complex(0.5, 0)], GOAL)
    with pytest.raises(TypeError, match="complex"):
        objects()["VoxelGrid"][0].world_to_cell(np.array([1, 1, 1], dtype=np.complex64))
    # Real numpy scalars are still numbers.
    assert objects()["VoxelGrid"][0].world_to_cell(np.array([1.5, 1.5, 1.5], dtype=np.float32)) == (1, 1, 1)


# --------------------------------------------------------------------------------------------
# dastar_rs.sweep: its two entry points, `run` and the command line (the rest is statistics over
# finished tables). Studies stay tiny: at most 2 seeds, one worker, small scenes, no Ray.


@functools.cache
def _sweep() -> Any:
    from dastar_rs import sweep

    return sweep


def sweep_values(name: str) -> st.SearchStrategy[Any]:
    """A list of values of sweep parameter ``name``: valid ones, and junk."""
    valid: dict[str, st.SearchStrategy[Any]] = {
        "obstacles": st.integers(-1, 8),
        "size_m": st.sampled_from(["30x25x15", "20x20x10", (25, 20, 12), "0x1x1", "axbxc", "1e9x1e9x10"]),
        "map": st.sampled_from([str(p) for p in EXAMPLE_FILES] + ["missing.3dmap", ""]),
        "variant": st.sampled_from(["astar", "dastar", "octile", "original_astar", "dastar_triplet", "nope"]),
        "wind_mps": st.one_of(st.tuples(num(-4, 4), num(-4, 4), num(-4, 4)), st.sampled_from(["3,0,0", "1,2", "x,y,z"])),
        "wind_seed": st.one_of(st.integers(-1, 5), st.sampled_from([2**64, 2**200])),
        "v_max_mps": st.one_of(st.floats(0.5, 8.0), st.sampled_from([0.0, -1.0, NAN, 1e-300])),
    }
    one = valid.get(
        name,
        st.one_of(st.sampled_from(WRONG_TYPES), st.floats(-1, 5), st.sampled_from(["auto", "density", "jps", "triplet", "true", "1.5"])),
    )
    return st.one_of(st.lists(one, min_size=0, max_size=2), one, junk())


@st.composite
def sweep_params(draw: st.DrawFn) -> Any:
    names_ = [p.name for p in _sweep().PARAMS] + ["variant", "bogus"]
    chosen = draw(st.lists(st.sampled_from(names_), max_size=3, unique=True))
    if draw(st.integers(0, 9)) == 0:
        return draw(junk())
    return {n: draw(sweep_values(n)) for n in chosen}


SWEEP_RUN = {
    "task": names("plan", "plan_path", "fly"),
    "params": sweep_params(),
    "seeds": st.one_of(st.integers(-1, 2), st.lists(st.integers(-1, 3), max_size=2), st.sampled_from([[0, 0], ["a"], [1.5], None, "0:2"])),
    "backend": st.one_of(st.just("local"), st.sampled_from(["", "Ray ", "dask", None, 3])),
    "address": st.one_of(st.none(), st.sampled_from(["127.0.0.1:1", 5])),
    "workers": st.one_of(st.just(1), st.sampled_from([0, -1, 1.5, "2"])),
    "out": st.one_of(st.none(), st.sampled_from(["study", "study/part", "no-such-dir/x"]), map_path()),
    "progress": st.one_of(st.just(False), junk()),
    "chunk_size": st.one_of(st.none(), st.integers(-1, 3), st.sampled_from([1.5, "2"])),
}


def test_fuzz_sweep_run() -> None:
    sweep = _sweep()
    sig = inspect.signature(sweep.run)
    assert set(sig.parameters) == set(SWEEP_RUN), "a new sweep.run argument needs a strategy"

    @FUZZ_SETTINGS
    @given(kwargs=st.fixed_dictionaries({}, optional=SWEEP_RUN))
    def run(kwargs: dict[str, Any]) -> None:
        check_call("sweep.run", lambda: sweep.run(**kwargs), paths=True)

    run()


def test_fuzz_sweep_command_line() -> None:
    """``python -m dastar_rs.sweep`` (its ``main``): argparse's usage errors exit with status 2
    (``SystemExit``); every other bad argument is one ``error:`` line and status 2."""
    sweep = _sweep()
    arg = st.one_of(
        st.sampled_from(
            [
                "--task",
                "plan",
                "fly",
                "--param",
                "--seeds",
                "0:2",
                "0",
                "--workers",
                "1",
                "--backend",
                "local",
                "--out",
                "study",
                "--no-progress",
                "--address",
            ]
        ),
        st.sampled_from(
            [
                "obstacles=3,5",
                "size_m=20x20x10",
                "wind_mps=1,0,0;0,1,0",
                "wind_mps=1,0",
                "weight=1.5,0.5",
                "algorithm=jps",
                "nope=1",
                "=",
                "obstacles",
                "-1:",
                "a:b",
                "0:0",
            ]
        ),
        st.text(max_size=8),
    )

    @FUZZ_SETTINGS
    @given(argv=st.lists(arg, max_size=8))
    def run(argv: list[str]) -> None:
        # Bounded work: one worker, at most a few seeds.
        argv = [*argv, "--workers", "1", "--no-progress", "--seeds", "0:2"]
        try:
            status = sweep.main(argv)
        except SystemExit as err:
            assert err.code == 2, err
            return
        except BaseException as err:
            raise AssertionError(f"sweep.main({argv}) raised {type(err).__qualname__}: {err}") from err
        assert status in (0, 2)

    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        run()


def test_huge_radii_and_boxes_are_invalid_input_not_a_panic() -> None:
    """``ObstacleWorld.certify(points, 1e300)`` raised a PanicException from inside parry (its
    squared distances overflow from about 1e155 m); boxes and grids that large did too."""
    world = objects()["ObstacleWorld"][0]
    line = [(-2.0, -2.0, -2.0), (-2.0, -2.0, 0.0)]
    for radius in (1e300, 1e155, 2e12):
        with pytest.raises(ds.InvalidInputError, match="sweep radius"):
            world.certify(line, radius)
    assert not world.certify(line, 1e12).ok
    with pytest.raises(ds.InvalidInputError, match="sample 1"):
        world.certify([(0.0, 0.0, 0.0), (1e300, 0.0, 0.0)], 0.5)
    with pytest.raises(ds.InvalidInputError, match="obstacle 0"):
        ds.ObstacleWorld.from_boxes([(-1e300, 0, 0, 1, 1, 1)])
    huge = ds.VoxelGrid(np.ones((1, 1, 1), dtype=bool), resolution=1e300)
    with pytest.raises(ds.InvalidInputError, match="obstacle 0"):
        ds.ObstacleWorld.from_grid(huge)
    with pytest.raises(ds.InvalidInputError, match="obstacle 0"):
        ds.Pipeline(huge)
