"""dastar_rs: Density-A* 3D path planning for drones, in Rust.

Voxel maps with a safety zone, local obstacle density, and an A* whose heuristic weighs density
and altitude change (the paper's Density-A*). World frame ENU (z up), metres; cell ``(i, j, k)``
covers ``origin + [i, i+1) x [j, j+1) x [k, k+1) * resolution``.

>>> import numpy as np
>>> import dastar_rs
>>> scene = dastar_rs.Scene.random_urban(obstacles=10, seed=7)
>>> grid = scene.voxelize(1.0).inflate(0.5)
>>> path = dastar_rs.Planner(grid, heuristic="density").plan((2.5, 2.5, 1.5), (57.5, 47.5, 1.5))
>>> path.nodes.shape[1]
4

The path generator: simplify the path, fit the density-weighted NURBS curve, certify it against
the obstacles and time-parameterise it, stage by stage or in one call.

>>> waypoints = path.simplify()
>>> curve = dastar_rs.NurbsCurve.from_waypoints(waypoints.points, waypoints.d_obs, alpha=0.5)
>>> world = dastar_rs.ObstacleWorld.from_scene(scene)
>>> world.certify(curve.sample_by_arc_length(500), 0.5).ok
True
>>> dastar_rs.time_optimal(curve, v_max=5.0, a_max=2.0).duration_s > curve.length() / 5.0
True
>>> result = dastar_rs.plan_path(scene, (2.5, 2.5, 1.5), (57.5, 47.5, 1.5), heuristic="density")
>>> result.certificate.ok, result.curve.length() < result.raw.length_m
(True, True)

Errors derive from :class:`DastarError`; bad arguments raise :class:`InvalidInputError`, which is
also a :class:`ValueError`; an unreachable goal raises :class:`NoPathError`, and a search that
runs out of ``max_expansions`` raises :class:`BudgetExhaustedError`, which is not a
:class:`NoPathError` (a path may still exist); a curve that cannot be made collision-free raises
:class:`CertificationError`.

Two optional modules are imported on demand: :mod:`dastar_rs.sweep` runs studies over seeds and
parameters on a process pool or a Ray cluster (``pip install 'dastar-rs[ray]'``), and
:mod:`dastar_rs.plot` draws runs, speed profiles and studies with matplotlib
(``pip install 'dastar-rs[plot]'``).

Many drones share one sky through an :class:`Airspace`: ``request`` an :class:`Intent` and get
a :class:`Reservation` proved separated from every flight accepted before it, or a
:class:`RefusedError` whose ``reason`` says why.

A planner returns a :class:`PlannedPath`. Its old name ``Path``, which clashes with
:class:`pathlib.Path`, still works for one release and warns (``DeprecationWarning``).
"""

import warnings
from typing import Any

from dastar_rs._dastar_rs import (
    Airspace,
    BudgetExhaustedError,
    Certificate,
    CertificationError,
    DastarError,
    Dem,
    DepthCamera,
    ExploreResult,
    Flight,
    FlyResult,
    GeoFrame,
    GuidanceModel,
    Intent,
    InvalidInputError,
    Lidar,
    LivePlanner,
    MapFormatError,
    Mover,
    NoPathError,
    NurbsCurve,
    ObstacleWorld,
    OccupancyMap,
    Pipeline,
    PipelineResult,
    PlannedPath,
    Planner,
    RefusedError,
    Reservation,
    Scan,
    Scene,
    SceneGenerationError,
    Trajectory,
    VoxelGrid,
    Waypoints,
    Zones,
    __version__,
    add_terrain,
    add_zones,
    conflicts,
    explore,
    export_mission,
    fly,
    plan_path,
    simulate,
    time_optimal,
    trapezoidal,
    write_mcap,
)

__all__ = [
    "Airspace",
    "BudgetExhaustedError",
    "Certificate",
    "CertificationError",
    "DastarError",
    "Dem",
    "DepthCamera",
    "ExploreResult",
    "Flight",
    "FlyResult",
    "GeoFrame",
    "GuidanceModel",
    "Intent",
    "InvalidInputError",
    "Lidar",
    "LivePlanner",
    "MapFormatError",
    "Mover",
    "NoPathError",
    "NurbsCurve",
    "ObstacleWorld",
    "OccupancyMap",
    "Pipeline",
    "PipelineResult",
    "PlannedPath",
    "Planner",
    "RefusedError",
    "Reservation",
    "Scan",
    "Scene",
    "SceneGenerationError",
    "Trajectory",
    "VoxelGrid",
    "Waypoints",
    "Zones",
    "__version__",
    "add_terrain",
    "add_zones",
    "conflicts",
    "explore",
    "export_mission",
    "fly",
    "plan_path",
    "simulate",
    "time_optimal",
    "trapezoidal",
    "write_mcap",
]


def __getattr__(name: str) -> Any:
    """``Path``, the deprecated name of :class:`PlannedPath`, with a ``DeprecationWarning``."""
    if name == "Path":
        warnings.warn(
            "dastar_rs.Path is deprecated, use dastar_rs.PlannedPath (Path clashes with pathlib.Path); it goes in the next release",
            DeprecationWarning,
            stacklevel=2,
        )
        return PlannedPath
    raise AttributeError(f"module 'dastar_rs' has no attribute {name!r}")
