"""The tasks themselves, run in the workers: one row per (combination, seed), the scene or map
generated from the seed inside the task so every backend gives the same rows."""

from __future__ import annotations

import hashlib
import os
import tempfile
import time
from collections.abc import Mapping
from typing import Any, Callable, Optional, Union

import numpy as np

import dastar_rs as ds

from . import cities
from .params import _CORNER_INSET_M, _START, _effective, _kwargs
from .rows import _FLOAT_METRICS

_MAP_CACHE: dict[str, Any] = {}


def _load_map(source: Union[str, bytes]) -> Any:
    """A VoxelGrid from a map path or the file's bytes, cached per process."""
    key = source if isinstance(source, str) else hashlib.sha1(source).hexdigest()
    if key not in _MAP_CACHE:
        if isinstance(source, str):
            _MAP_CACHE[key] = ds.VoxelGrid.load_3dmap(source)
        else:
            with tempfile.TemporaryDirectory() as tmp:
                path = os.path.join(tmp, "map.3dmap")
                with open(path, "wb") as f:
                    f.write(source)
                _MAP_CACHE[key] = ds.VoxelGrid.load_3dmap(path)
    return _MAP_CACHE[key]


def _map_endpoints(grid: Any, radius_m: float, seed: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Start and goal for ``seed``: two distinct free cell centres of the inflated grid, drawn
    with numpy's PCG64 (the same on every machine)."""
    occupancy = grid.inflate(radius_m).occupancy
    free = np.flatnonzero(~occupancy.ravel(order="C"))
    if len(free) < 2:
        raise ds.NoPathError("the map has fewer than 2 free cells after inflation")
    rng = np.random.default_rng(seed)
    a, b = rng.choice(len(free), size=2, replace=False)
    cells = [np.unravel_index(free[i], occupancy.shape) for i in (a, b)]
    start, goal = (grid.cell_center(tuple(int(c) for c in cell)) for cell in cells)
    return start, goal


def _world(task: str, settings: Mapping[str, Any], seed: int, map_source: Any) -> tuple[Any, Any, Any]:
    """The scene (or map grid), start and goal of one row."""
    if "map" in settings:
        grid = _load_map(map_source if map_source is not None else settings["map"])
        radius = float(settings.get("uav_radius_m", 0.5))
        start, goal = _map_endpoints(grid, radius, seed)
        return grid, start, goal
    kwargs = _kwargs(task, settings, scene=True)
    goal = (57.5, 47.5, 1.5)
    if "size_m" in settings:
        size = tuple(float(v) for v in settings["size_m"].split("x"))
        kwargs["size_m"] = size
        goal = (size[0] - _CORNER_INSET_M, size[1] - _CORNER_INSET_M, _START[2])
        kwargs["goal"] = goal
    scene = ds.Scene.random_urban(seed=seed, **kwargs)
    return scene, _START, goal


def _nan(v: Optional[float]) -> float:
    return float("nan") if v is None else float(v)


def _row_plan(settings: Mapping[str, Any], world: Any, start: Any, goal: Any) -> dict[str, Any]:
    radius = float(settings.get("uav_radius_m", 0.5))
    grid = world.voxelize(1.0) if isinstance(world, ds.Scene) else world
    clock = time.perf_counter()
    planner = ds.Planner(grid.inflate(radius), **_kwargs("plan", settings, scene=False))
    setup = time.perf_counter() - clock
    path = planner.plan(start, goal)
    return {
        "length_m": path.length_m,
        "cost": path.cost,
        "nodes": len(path),
        "expanded": path.expanded,
        "generated": path.generated,
        "setup_wall_s": setup,
        "plan_wall_s": path.elapsed_s,
    }


def _row_plan_path(settings: Mapping[str, Any], world: Any, start: Any, goal: Any) -> dict[str, Any]:
    clock = time.perf_counter()
    pipeline = ds.Pipeline(world, **_kwargs("plan_path", settings, scene=False))
    setup = time.perf_counter() - clock
    result = pipeline.run(start, goal)
    raw, curve = result.raw.length_m, result.curve.length()
    timings = result.timings_s
    row = {
        "raw_length_m": raw,
        "length_m": curve,
        "cost": result.raw.cost,
        "nodes": len(result.raw),
        "expanded": result.raw.expanded,
        "reduction_pct": (raw - curve) / raw * 100.0,
        "certified": bool(result.certificate.ok),
        "waypoints": len(result.waypoints),
        "alpha_used": result.alpha_used,
        "refinements": result.refinements,
        "min_clearance_m": _nan(result.certificate.min_clearance_m),
        "profile_duration_s": result.trajectory.duration_s,
        "setup_wall_s": setup,
    }
    for stage, seconds in timings.items():
        row[f"{stage}_wall_s"] = seconds
    # Table 2's DA* time: the path generator without the speed profile.
    row["path_wall_s"] = sum(v for k, v in timings.items() if k != "speed")
    return row


def _row_fly(settings: Mapping[str, Any], world: Any, start: Any, goal: Any) -> dict[str, Any]:
    result = ds.fly(world, start, goal, **_kwargs("fly", settings, scene=False))
    row: dict[str, Any] = {
        "raw_length_m": result.raw.length_m,
        "expanded": result.raw.expanded,
    }
    if result.curve is not None and result.pipeline is not None:
        curve = result.curve.length()
        row["length_m"] = curve
        row["reduction_pct"] = (result.raw.length_m - curve) / result.raw.length_m * 100.0
        row["certified"] = bool(result.pipeline.certificate.ok)
        row["profile_duration_s"] = result.pipeline.trajectory.duration_s
        for stage, seconds in result.pipeline.timings_s.items():
            row[f"{stage}_wall_s"] = seconds
    else:
        row["length_m"] = result.raw.length_m
        row["plan_wall_s"] = result.raw.elapsed_s
    # Every flight metric the library reports, so new ones become columns by themselves.
    for key, value in result.flight.metrics.items():
        row[key] = _nan(value) if key in _FLOAT_METRICS else value
    row["reached"] = result.flight.outcome == "reached"
    return row


_ROWS: dict[str, Callable[[Mapping[str, Any], Any, Any, Any], dict[str, Any]]] = {
    "plan": _row_plan,
    "plan_path": _row_plan_path,
    "fly": _row_fly,
}

_CITY_ROWS: dict[str, tuple[Callable[[Mapping[str, Any], Any, int], dict[str, Any]], str]] = {
    "fleet": (cities.row_fleet, cities.FLEET_CITY_M),
    "explore": (cities.row_explore, cities.EXPLORE_CITY_M),
}

# Failures that are results (the row records them); anything else is a mistake and raises. An
# InvalidInputError is the library refusing the combination (JPS with a weight, a heuristic it
# does not know, an endpoint inside an obstacle): the row records it as refused.
_ROW_ERRORS = (
    ds.NoPathError,
    ds.BudgetExhaustedError,
    ds.CertificationError,
    ds.SceneGenerationError,
    ds.InvalidInputError,
)


def _run_chunk(task: str, settings: dict[str, Any], seeds: list[int], map_source: Any = None) -> list[dict[str, Any]]:
    """The rows of one (combination, seed chunk): the unit of work of both backends."""
    effective = _effective(task, settings)
    rows = []
    for seed in seeds:
        clock = time.perf_counter()
        row: dict[str, Any] = {"task": task, **settings, "seed": seed}
        try:
            if task in _CITY_ROWS:
                row_of, default_size = _CITY_ROWS[task]
                row.update(row_of(effective, cities.city(effective, seed, default_size), seed))
            else:
                world, start, goal = _world(task, effective, seed, map_source)
                row.update(_ROWS[task](effective, world, start, goal))
            row["error"] = None
        except _ROW_ERRORS as err:
            row["error_type"] = type(err).__name__
            row["error"] = f"{type(err).__name__}: {err}"
        row["task_wall_s"] = time.perf_counter() - clock
        rows.append(row)
    return rows
