"""Studies over seeds and parameters: one row per (parameter combination, seed).

>>> from dastar_rs import sweep
>>> df = sweep.run("plan", params={"obstacles": [5, 10], "variant": ["astar", "dastar"]},
...                seeds=range(3), workers=1, progress=False)
>>> len(df), list(df.columns[:4])
(12, ['task', 'obstacles', 'variant', 'seed'])

``task`` is ``"plan"`` (the search alone), ``"plan_path"`` (search plus the path generator:
simplification, NURBS fit, certification and speed profile) or ``"fly"`` (the whole pipeline and
the simulated flight, :func:`dastar_rs.fly`). ``params`` maps the names of :data:`PARAMS` (and
``variant``, see :data:`VARIANTS`) to lists of values and is taken as a Cartesian product; a name
left out keeps the library's default and gets no column.

Every row holds the task, the parameters, the seed, the task's metrics (``length_m``, ``cost``,
``expanded``, ``reduction_pct``, ``certified``, ``reach_time_s``, ``max_tracking_error_m``,
``min_clearance_m``, ...), ``error_type`` and ``error`` (the exception's name, and its name and
message: no path, no certified curve, or a combination the library refuses, such as JPS with a
weight, whose ``error_type`` is ``InvalidInputError``; missing otherwise, and the metrics are NaN
where they are set) and wall-clock timings, measured inside the task, in columns ending in
``_wall_s``. A refused or failed row is a result: the study goes on, and a resumed study skips it as
it skips the rows that succeeded.
Everything but the ``_wall_s`` columns is a pure function of the task, the parameters and the
seed: the scenes are generated from the seeds inside the tasks, so every backend, worker count
and chunking gives the same rows.

Backends: ``"local"`` (a process pool; ``workers=1`` runs in this process) and ``"ray"`` (one Ray
task per parameter combination and chunk of seeds). ``out=`` names a directory of parquet files,
one per finished chunk, which a rerun reads to skip the rows already there. The same from the
shell: ``python -m dastar_rs.sweep --task plan --param obstacles=5,10 --seeds 0:100``; the values of
a vector parameter such as ``wind_mps`` are separated by ``;`` there, since its components are
separated by ``,`` (``--param 'wind_mps=3,0,0;0,0,0'``).

Requires pandas (and pyarrow for ``out=``, tqdm for progress bars, ray for ``backend="ray"``):
``pip install 'dastar-rs[ray]'``.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import hashlib
import itertools
import math
import multiprocessing
import os
import sys
import tempfile
import time
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Callable, Optional, Union

import numpy as np

try:
    import pandas as pd  # type: ignore[import-untyped]
except ImportError as _err:  # pragma: no cover - exercised in the wheel smoke test
    raise ImportError(
        "dastar_rs.sweep needs pandas: pip install 'dastar-rs[ray]' (pandas, pyarrow, tqdm, ray)"
    ) from _err

import dastar_rs as ds

__all__ = [
    "PARAMS",
    "TASKS",
    "VARIANTS",
    "Param",
    "ci95",
    "main",
    "markdown",
    "refusals",
    "run",
    "summarize",
    "table2",
    "table4",
]

TASKS = ("plan", "plan_path", "fly")
"""The tasks :func:`run` knows."""

_SCENE_TASKS = frozenset(TASKS)
_PATH_TASKS = frozenset({"plan_path", "fly"})
_FLY_TASKS = frozenset({"fly"})


@dataclass(frozen=True)
class Param:
    """One sweepable parameter: its column name, its type, and per task the keyword arguments it
    sets. Adding a parameter of the library is one line in :data:`PARAMS`."""

    name: str
    """The key in ``params`` and the column name."""
    kind: type
    """``int``, ``float``, ``str`` or ``bool``: values are converted to it."""
    targets: Mapping[str, tuple[str, ...]]
    """Per task it applies to, the keyword arguments it sets: of :meth:`Scene.random_urban` for
    scene parameters, else of :class:`dastar_rs.Planner` (``plan``), :class:`dastar_rs.Pipeline`
    (``plan_path``) or :func:`dastar_rs.fly` (``fly``); ``()`` where the sweep interprets it
    itself. Giving it to a task not listed raises."""
    doc: str
    """What it is."""
    scene: bool = False
    """Whether it shapes the scene rather than the planner, path generator or flight."""
    vector: bool = False
    """Whether a value is 3 numbers (``(x, y, z)`` or ``"x,y,z"``), kept in its column as the text
    ``"x,y,z"`` and passed to the call as a tuple; on the command line such values are separated
    by ``;`` instead of ``,``."""


def _every(*targets: str) -> dict[str, tuple[str, ...]]:
    return {task: targets for task in TASKS}


def _smoothed(*targets: str) -> dict[str, tuple[str, ...]]:
    return {"plan_path": targets, "fly": targets}


def _flown(*targets: str) -> dict[str, tuple[str, ...]]:
    return {"fly": targets}


PARAMS: tuple[Param, ...] = (
    # The scene.
    Param("obstacles", int, _every("obstacles"), "buildings in the random urban scene", scene=True),
    Param("size_m", str, _every(), "scene size 'XxYxZ' in metres (goal at the far corner)", scene=True),
    Param("map", str, _every(), "a .3dmap file instead of the random scene; the seed picks start and goal", scene=True),
    # The planner.
    Param("heuristic", str, _every("heuristic"), "the search heuristic"),
    Param("w_alt", float, _every("w_alt"), "Density-A* altitude weight"),
    Param("w_obs", float, _every("w_obs"), "Density-A* obstacle-density weight"),
    Param("penalty", str, _every("penalty"), "'heuristic' or 'edge_cost'"),
    Param("algorithm", str, {"plan": ("algorithm",)}, "the search: 'astar', 'jps' or 'auto' (plan only: the path generator picks by itself)"),
    Param("weight", float, _every("weight"), "weighted A*: the cost found is at most weight x the optimum (>= 1)"),
    # The path generator (the safety zone also inflates the bare search's grid).
    Param("uav_radius_m", float, {"plan": (), **_smoothed("uav_radius_m")}, "UAV radius: safety zone and certified sphere, m"),
    Param("alpha", float, _smoothed("alpha"), "first mobility setting of the NURBS fit"),
    Param("epsilon", float, _smoothed("eps"), "Eq. 8's epsilon"),
    Param("angle_deg", float, _smoothed("angle_threshold_deg"), "simplification's turning-angle threshold, degrees"),
    Param("a_max_mps2", float, _smoothed("a_max"), "speed profile's acceleration limit, m/s^2"),
    # The flight; the speed limit bounds the speed profile and, flying, the follower.
    Param("v_max_mps", float, {"plan_path": ("v_max",), "fly": ("v_max", "v_max_mps")}, "speed limit, m/s"),
    Param("follower", str, _flown("follower"), "'triplet' or 'trajectory'"),
    Param("smooth", bool, _flown("smooth"), "fly the certified curve (True) or the raw nodes"),
    Param("wind_mps", str, _flown("wind_mps"), "steady wind 'wx,wy,wz' (ENU, m/s, where the air moves to)", vector=True),
    Param("gust_rms_mps", float, _flown("gust_rms_mps"), "Dryden gusts' RMS per axis, m/s"),
    Param("wind_seed", int, _flown("wind_seed"), "seed of the gusts"),
)
"""Every parameter :func:`run` sweeps, in column order."""

_BY_NAME = {p.name: p for p in PARAMS}

VARIANTS: dict[str, dict[str, dict[str, Any]]] = {
    "plan": {
        "astar": {"heuristic": "euclidean"},
        "octile": {"heuristic": "octile"},
        "dastar": {"heuristic": "density"},
    },
    "plan_path": {
        "astar": {"heuristic": "euclidean"},
        "octile": {"heuristic": "octile"},
        "dastar": {"heuristic": "density"},
    },
    # The paper's Table 4 and our ablation, as `dastar reproduce table4` flies them.
    "fly": {
        "original_astar": {"heuristic": "euclidean", "smooth": False, "follower": "triplet"},
        "astar_smoothed": {"heuristic": "octile", "follower": "triplet"},
        "dastar_triplet": {"heuristic": "density", "follower": "triplet"},
        "dastar_trajectory": {"heuristic": "density", "follower": "trajectory"},
    },
}
"""Per task, the named variants ``params["variant"]`` selects and the parameters each sets (a
parameter a variant sets cannot be swept beside it)."""

# The paper's start and goal, 2.5 m in from opposite ground corners of the map.
_START = (2.5, 2.5, 1.5)
_CORNER_INSET_M = 2.5


# --------------------------------------------------------------------------------------------
# Parameters


def _convert(param: Param, value: Any) -> Any:
    """``value`` as ``param.kind``, or a ValueError naming the parameter."""
    if param.name == "size_m":
        return _size_text(value)
    if param.vector:
        return _vector_text(param.name, value)
    if param.kind is bool:
        if isinstance(value, str):
            lowered = value.strip().lower()
            if lowered in ("true", "1", "yes"):
                return True
            if lowered in ("false", "0", "no"):
                return False
            raise ValueError(f"{param.name}: expected true or false, got {value!r}")
        return bool(value)
    try:
        converted = param.kind(value)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{param.name}: expected {param.kind.__name__}, got {value!r}") from err
    if param.kind is int and isinstance(value, float) and value != converted:
        raise ValueError(f"{param.name}: expected an integer, got {value!r}")
    if param.kind is float and not math.isfinite(converted):
        raise ValueError(f"{param.name}: expected a finite number, got {value!r}")
    return converted


def _size_text(value: Any) -> str:
    """A scene size as ``'XxYxZ'`` text (the column value), from text or 3 numbers."""
    if isinstance(value, str):
        parts = value.lower().replace(",", "x").split("x")
    else:
        parts = list(value)
    try:
        numbers = [float(p) for p in parts]
    except (TypeError, ValueError) as err:
        raise ValueError(f"size_m: expected 'XxYxZ' or 3 numbers, got {value!r}") from err
    if len(numbers) != 3 or not all(math.isfinite(n) and n > 0 for n in numbers):
        raise ValueError(f"size_m: expected 3 positive sizes, got {value!r}")
    return "x".join(f"{n:g}" for n in numbers)


def _vector_text(name: str, value: Any) -> str:
    """3 finite numbers as the column text ``'x,y,z'``, from text (``'3,0,0'`` or ``'3 0 0'``) or
    a sequence."""
    parts = value.replace(",", " ").split() if isinstance(value, str) else value
    try:
        numbers = [float(p) for p in parts]
    except (TypeError, ValueError) as err:
        raise ValueError(f"{name}: expected 'x,y,z' or 3 numbers, got {value!r}") from err
    if len(numbers) != 3 or not all(math.isfinite(n) for n in numbers):
        raise ValueError(f"{name}: expected 3 finite numbers, got {value!r}")
    # `+ 0.0` turns -0.0 into 0.0, so '0,0,0' and '-0,0,0' are one value.
    return ",".join(f"{n + 0.0:g}" for n in numbers)


def _combinations(task: str, params: Mapping[str, Sequence[Any]]) -> list[dict[str, Any]]:
    """The Cartesian product of ``params`` as settings dicts, variants expanded, in product order
    (the first name varies slowest)."""
    if task not in TASKS:
        raise ValueError(f"task: expected one of {', '.join(TASKS)}, got {task!r}")
    names = list(params)
    for name in names:
        if name == "variant":
            continue
        if name not in _BY_NAME:
            known = ", ".join([p.name for p in PARAMS] + ["variant"])
            raise ValueError(f"unknown parameter {name!r} (known: {known})")
        if task not in _BY_NAME[name].targets:
            raise ValueError(f"parameter {name!r} does not apply to task {task!r}")
    values: list[list[Any]] = []
    for name in names:
        raw = params[name]
        if isinstance(raw, (str, bytes)) or not isinstance(raw, Iterable) or _one_vector(name, raw):
            raw = [raw]
        raw = list(raw)
        if not raw:
            raise ValueError(f"parameter {name!r} has no values")
        if name == "variant":
            for v in raw:
                if v not in VARIANTS[task]:
                    known = ", ".join(VARIANTS[task])
                    raise ValueError(f"variant: task {task!r} has {known}; got {v!r}")
            clash = sorted({k for v in raw for k in VARIANTS[task][v]} & set(names))
            if clash:
                raise ValueError(f"variant sets {', '.join(clash)}: do not sweep them beside it")
            values.append([str(v) for v in raw])
        else:
            values.append([_convert(_BY_NAME[name], v) for v in raw])
    return [dict(zip(names, combo)) for combo in itertools.product(*values)]


def _one_vector(name: str, raw: Any) -> bool:
    """Whether ``raw`` is one value of a vector parameter (3 numbers) rather than a list of them."""
    if name not in _BY_NAME or not _BY_NAME[name].vector or isinstance(raw, Mapping):
        return False
    items = list(raw)
    return len(items) == 3 and all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool) for v in items)


def _seed_list(seeds: Union[int, Iterable[int]]) -> list[int]:
    """``seeds`` as a list of distinct non-negative ints (an int ``n`` means ``range(n)``)."""
    out = list(range(seeds)) if isinstance(seeds, int) else [int(s) for s in seeds]
    if not out:
        raise ValueError("seeds: expected at least one seed")
    if min(out) < 0:
        raise ValueError(f"seeds: expected non-negative seeds, got {min(out)}")
    if len(set(out)) != len(out):
        raise ValueError("seeds: a seed is repeated")
    return out


def _effective(task: str, settings: Mapping[str, Any]) -> dict[str, Any]:
    """The settings with the variant's parameters filled in."""
    out = {k: v for k, v in settings.items() if k != "variant"}
    if "variant" in settings:
        out.update(VARIANTS[task][settings["variant"]])
    return out


def _kwargs(task: str, settings: Mapping[str, Any], scene: bool) -> dict[str, Any]:
    """Keyword arguments of the scene generator (``scene``) or of the task's call."""
    out: dict[str, Any] = {}
    for name, value in settings.items():
        param = _BY_NAME[name]
        if param.scene == scene:
            if param.vector:
                value = tuple(float(v) for v in value.split(","))
            for target in param.targets[task]:
                out[target] = value
    return out


def _key(task: str, settings: Mapping[str, Any], seed: int, keys: Sequence[str]) -> tuple[Any, ...]:
    """The identity of a row: its key columns' values as plain Python values."""
    row = {"task": task, **settings, "seed": seed}
    return tuple(_plain(row[k]) for k in keys)


# --------------------------------------------------------------------------------------------
# Tasks (run in the workers)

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

REFUSED = "InvalidInputError"
"""The ``error_type`` of a row whose combination the library refused."""

_FLOAT_METRICS = frozenset(
    {
        "length_m", "raw_length_m", "cost", "reduction_pct", "alpha_used", "min_clearance_m",
        "profile_duration_s", "distance_m", "reach_time_s", "duration_s", "max_speed_mps",
        "mean_speed_mps", "distance_mean_speed_mps", "max_tracking_error_m",
        "rms_tracking_error_m",
    }
)  # fmt: skip
_INT_METRICS = frozenset({"nodes", "expanded", "generated", "waypoints", "refinements"})
_BOOL_METRICS = frozenset({"certified", "reached"})


def _run_chunk(task: str, settings: dict[str, Any], seeds: list[int], map_source: Any = None) -> list[dict[str, Any]]:
    """The rows of one (combination, seed chunk): the unit of work of both backends."""
    effective = _effective(task, settings)
    rows = []
    for seed in seeds:
        clock = time.perf_counter()
        row: dict[str, Any] = {"task": task, **settings, "seed": seed}
        try:
            world, start, goal = _world(task, effective, seed, map_source)
            row.update(_ROWS[task](effective, world, start, goal))
            row["error"] = None
        except _ROW_ERRORS as err:
            row["error_type"] = type(err).__name__
            row["error"] = f"{type(err).__name__}: {err}"
        row["task_wall_s"] = time.perf_counter() - clock
        rows.append(row)
    return rows


# --------------------------------------------------------------------------------------------
# Tables of rows


def _key_columns(names: Sequence[str]) -> list[str]:
    """The identifying columns of a study over ``names``: task, parameters in :data:`PARAMS`
    order, variant, seed."""
    ordered = [p.name for p in PARAMS if p.name in names]
    if "variant" in names:
        ordered.append("variant")
    return ["task", *ordered, "seed"]


def _frame(rows: list[dict[str, Any]], names: Sequence[str]) -> pd.DataFrame:
    """Rows as a DataFrame with the columns in a fixed order and fixed dtypes, so tables from
    any backend, chunking or resumed file compare equal."""
    keys = _key_columns(names)
    df = pd.DataFrame(rows)
    for col in keys:
        if col not in df.columns:
            df[col] = pd.Series(dtype=object)
    errors = ["error_type", "error"]
    metrics = [c for c in df.columns if c not in keys and c not in errors and not c.endswith("_wall_s")]
    walls = sorted(c for c in df.columns if c.endswith("_wall_s"))
    for col in errors:
        if col not in df.columns:
            df[col] = None
    df = df[[*keys, *metrics, *errors, *walls]]
    for col in df.columns:
        if col in _FLOAT_METRICS or col.endswith("_wall_s"):
            df[col] = df[col].astype("float64")
        elif col in _INT_METRICS or col == "seed" or (col in _BY_NAME and _BY_NAME[col].kind is int):
            df[col] = df[col].astype("Int64")
        elif col in _BOOL_METRICS or (col in _BY_NAME and _BY_NAME[col].kind is bool):
            df[col] = df[col].astype("boolean")
        elif col in _BY_NAME and _BY_NAME[col].kind is float:
            df[col] = df[col].astype("float64")
        elif col in ("task", "variant", "error_type", "error", "outcome") or col in _BY_NAME:
            df[col] = df[col].astype("str")
    return df


def _sorted(df: pd.DataFrame, order: dict[tuple[Any, ...], int], keys: list[str]) -> pd.DataFrame:
    """``df`` in the canonical order ``order`` gives each key (combination order, then seed)."""
    rank = [order[tuple(_plain(v) for v in row)] for row in df[keys].itertuples(index=False)]
    return df.assign(_rank=rank).sort_values("_rank").drop(columns="_rank").reset_index(drop=True)


def _plain(v: Any) -> Any:
    """A cell as a plain Python value, for keys."""
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, (np.bool_,)):
        return bool(v)
    return v


def _read_done(out: str) -> list[pd.DataFrame]:
    """The parquet parts already in ``out``."""
    if os.path.isfile(out):
        raise ValueError(f"out: {out!r} is a file; out names a directory of parquet parts")
    if not os.path.isdir(out):
        return []
    parts = sorted(f for f in os.listdir(out) if f.endswith(".parquet"))
    return [pd.read_parquet(os.path.join(out, f)) for f in parts]


def _write_part(out: str, df: pd.DataFrame) -> None:
    """Writes one chunk's rows as a new parquet part, atomically (a crash leaves no half file)."""
    os.makedirs(out, exist_ok=True)
    digest = hashlib.sha1(pd.util.hash_pandas_object(df.drop(columns=[c for c in df if c.endswith("_wall_s")]), index=False).values.tobytes()).hexdigest()[:16]
    name = f"part-{time.time_ns()}-{digest}.parquet"
    tmp = os.path.join(out, f".{name}.tmp")
    df.to_parquet(tmp, index=False)
    os.replace(tmp, os.path.join(out, name))


def _chunks(seeds: list[int], size: int) -> Iterator[list[int]]:
    for i in range(0, len(seeds), size):
        yield seeds[i : i + size]


def _progress(total: int, enabled: bool, desc: str) -> Any:
    """A tqdm bar (or a stand-in with ``update``/``close`` when disabled or tqdm is missing)."""
    if enabled:
        try:
            from tqdm.auto import tqdm  # type: ignore[import-untyped]

            return tqdm(total=total, desc=desc, unit="row", file=sys.stderr)
        except ImportError:
            pass
    return _Quiet()


class _Quiet:
    """The progress bar when there is none."""

    def update(self, n: int) -> None:
        """Counts nothing."""

    def close(self) -> None:
        """Closes nothing."""


def run(
    task: str,
    *,
    params: Mapping[str, Sequence[Any]],
    seeds: Union[int, Iterable[int]],
    backend: str = "local",
    address: Optional[str] = None,
    workers: Optional[int] = None,
    out: Optional[Union[str, os.PathLike[str]]] = None,
    progress: bool = True,
    chunk_size: Optional[int] = None,
) -> pd.DataFrame:
    """Runs ``task`` for every combination of ``params`` and every seed; one row each.

    Args:
        task: ``"plan"``, ``"plan_path"`` or ``"fly"``.
        params: parameter name → list of values (a single value is a list of one), taken as a
            Cartesian product. Names: :data:`PARAMS` and ``variant`` (:data:`VARIANTS`).
        seeds: the scene seeds, an iterable of ints (``n`` means ``range(n)``).
        backend: ``"local"`` (process pool) or ``"ray"``.
        address: the Ray cluster (``ray.init(address=address)``); None starts a local one
            (``workers`` CPUs). Ignored by ``"local"``. A Ray session already initialised in this
            process is used as it is.
        workers: processes of the local pool (default: the usable cores; 1 runs here) or CPUs
            of a Ray cluster this call starts. The pool spawns fresh interpreters (forking a
            process that holds the extension's threads is unsafe), so a script that runs a
            local study with several workers needs the ``if __name__ == "__main__":`` guard.
        out: a directory of parquet files: each finished chunk is written there as it
            finishes, and rows already there are not run again (resume).
        progress: show a tqdm progress bar on stderr.
        chunk_size: seeds per unit of work (default: about 4 units per worker, at most 50).

    Returns:
        A DataFrame, one row per (combination, seed) in product order then seed order (rows
        read back from ``out`` included), columns ``task``, the parameters, ``seed``, the
        metrics, ``error_type``, ``error`` and the ``*_wall_s`` timings. A combination the
        library refuses (for example an unknown heuristic, or JPS with a weight) gives rows with
        ``error_type`` ``"InvalidInputError"``, the reason in ``error`` and NaN metrics.

    Raises:
        ValueError: an unknown task, parameter, variant or backend, a bad value, no seeds.
    """
    combos = _combinations(task, params)
    seed_list = _seed_list(seeds)
    if backend not in ("local", "ray"):
        raise ValueError(f"backend: expected 'local' or 'ray', got {backend!r}")
    if workers is not None and workers < 1:
        raise ValueError(f"workers: expected at least 1, got {workers}")
    names = list(params)
    keys = _key_columns(names)
    order: dict[tuple[Any, ...], int] = {}
    for settings in combos:
        for seed in seed_list:
            order[_key(task, settings, seed, keys)] = len(order)

    out_dir = os.fspath(out) if out is not None else None
    done: list[pd.DataFrame] = []
    have: set[tuple[Any, ...]] = set()
    if out_dir is not None:
        for part in _read_done(out_dir):
            if not set(keys) <= set(part.columns):
                continue
            # A part of another study (other parameter columns) is not ours.
            extra = [p.name for p in PARAMS if p.name in part.columns and p.name not in names]
            if extra or ("variant" in part.columns) != ("variant" in names):
                continue
            part = _frame(part.to_dict("records"), names)
            mine = [tuple(_plain(v) for v in r) in order for r in part[keys].itertuples(index=False)]
            part = part[mine]
            done.append(part)
            have.update(tuple(_plain(v) for v in r) for r in part[keys].itertuples(index=False))

    map_names = {str(c["map"]) for c in combos if "map" in c}
    n_workers = workers or _cores()
    todo = [(c, [s for s in seed_list if _key(task, c, s, keys) not in have]) for c in combos]
    size = chunk_size or max(1, min(50, math.ceil(sum(len(t) for _, t in todo) / (4 * n_workers))))
    if size < 1:
        raise ValueError(f"chunk_size: expected at least 1, got {size}")
    units = [(c, chunk) for c, seeds_left in todo for chunk in _chunks(seeds_left, size)]

    bar = _progress(sum(len(u[1]) for u in units), progress, task)
    fresh: list[pd.DataFrame] = []

    def finished(rows: list[dict[str, Any]]) -> None:
        df = _frame(rows, names)
        if out_dir is not None:
            _write_part(out_dir, df)
        fresh.append(df)
        bar.update(len(rows))

    try:
        if not units:
            pass
        elif backend == "local":
            _local(task, units, n_workers, finished)
        else:
            _ray(task, units, address, workers, map_names, finished)
    finally:
        bar.close()
    frames = [f for f in done + fresh if len(f)]
    if not frames:
        return _frame([], names)
    merged = pd.concat(frames, ignore_index=True)
    return _frame(_sorted(merged, order, keys).to_dict("records"), names)


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _local(task: str, units: list[tuple[dict[str, Any], list[int]]], workers: int, finished: Callable[[list[dict[str, Any]]], None]) -> None:
    """The local backend: ``workers`` spawned processes (fork is unsafe once the extension's
    threads exist), or this process for one worker."""
    if workers == 1 or len(units) == 1:
        for settings, seeds in units:
            finished(_run_chunk(task, settings, seeds))
        return
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=min(workers, len(units)), mp_context=context) as pool:
        futures = [pool.submit(_run_chunk, task, settings, seeds) for settings, seeds in units]
        for future in concurrent.futures.as_completed(futures):
            finished(future.result())


def _ray(
    task: str,
    units: list[tuple[dict[str, Any], list[int]]],
    address: Optional[str],
    workers: Optional[int],
    map_names: set[str],
    finished: Callable[[list[dict[str, Any]]], None],
) -> None:
    """The Ray backend: one task per unit; each map file goes into the object store once."""
    try:
        import ray
    except ImportError as err:
        raise ImportError("backend='ray' needs ray: pip install 'dastar-rs[ray]'") from err
    if not ray.is_initialized():
        if address is None:
            ray.init(num_cpus=workers or _cores(), include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
    maps = {}
    for name in sorted(map_names):
        with open(name, "rb") as f:
            maps[name] = ray.put(f.read())
    remote = ray.remote(num_cpus=1, max_retries=2)(_run_chunk)
    pending = [
        remote.remote(task, settings, seeds, maps.get(str(settings.get("map"))) if "map" in settings else None)
        for settings, seeds in units
    ]
    while pending:
        ready, pending = ray.wait(pending, num_returns=1)
        for ref in ready:
            finished(ray.get(ref))


# --------------------------------------------------------------------------------------------
# Statistics and the paper's tables


def _betacf(a: float, b: float, x: float) -> float:
    """Continued fraction of the regularised incomplete beta function (modified Lentz)."""
    tiny, eps = 1e-300, 3e-16
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 400):
        m2 = 2 * m
        aa = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        h *= d * c
        aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + aa * d
        d = 1.0 / (d if abs(d) > tiny else tiny)
        c = 1.0 + aa / c
        c = c if abs(c) > tiny else tiny
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < eps:
            break
    return h


def _betainc(a: float, b: float, x: float, y: float) -> float:
    """The regularised incomplete beta function ``I_x(a, b)``; ``y = 1 - x`` is passed exactly
    (near ``x = 1`` it cannot be recovered from ``x``)."""
    if x <= 0.0:
        return 0.0
    if y <= 0.0:
        return 1.0
    ln = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log(y)
    front = math.exp(ln)
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, y) / b


def _t_cdf(t: float, dof: float) -> float:
    """Student's t distribution function."""
    if t == 0.0:
        return 0.5
    t2 = t * t
    tail = 0.5 * _betainc(dof / 2.0, 0.5, dof / (dof + t2), t2 / (dof + t2))
    return 1.0 - tail if t > 0 else tail


def t_quantile(p: float, dof: float) -> float:
    """The ``p`` quantile of Student's t with ``dof`` degrees of freedom (bisection on the
    distribution function; matches ``scipy.stats.t.ppf`` to 1e-9)."""
    if not (0.0 < p < 1.0) or not dof > 0:
        raise ValueError(f"t_quantile: expected 0 < p < 1 and dof > 0, got p={p}, dof={dof}")
    lo, hi = -1.0, 1.0
    while _t_cdf(lo, dof) > p:
        lo *= 2.0
    while _t_cdf(hi, dof) < p:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if _t_cdf(mid, dof) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-13 * max(1.0, abs(mid)):
            break
    return 0.5 * (lo + hi)


def ci95(values: Any) -> tuple[float, float, int]:
    """``(mean, half-width of the 95 % confidence interval of the mean, n)`` of the finite
    values (Student's t; the half-width is NaN below 2 values)."""
    x = np.asarray(values, dtype=np.float64)
    x = x[np.isfinite(x)]
    n = len(x)
    if n == 0:
        return float("nan"), float("nan"), 0
    mean = float(x.mean())
    if n < 2:
        return mean, float("nan"), n
    half = t_quantile(0.975, n - 1) * float(x.std(ddof=1)) / math.sqrt(n)
    return mean, half, n


def summarize(df: pd.DataFrame, by: Union[str, Sequence[str]], metrics: Sequence[str]) -> pd.DataFrame:
    """Per group of ``by``: ``n`` (rows), and for each metric ``<metric>_mean``,
    ``<metric>_ci95`` (half-width of the 95 % CI of the mean over its finite values), ``_min``
    and ``_max``."""
    by = [by] if isinstance(by, str) else list(by)
    records = []
    for key, group in df.groupby(by, sort=False):
        rec: dict[str, Any] = dict(zip(by, key if isinstance(key, tuple) else (key,)))
        rec["n"] = len(group)
        for m in metrics:
            mean, half, _ = ci95(group[m])
            finite = group[m][np.isfinite(group[m].astype("float64"))]
            rec[f"{m}_mean"], rec[f"{m}_ci95"] = mean, half
            rec[f"{m}_min"] = float(finite.min()) if len(finite) else float("nan")
            rec[f"{m}_max"] = float(finite.max()) if len(finite) else float("nan")
        records.append(rec)
    return pd.DataFrame(records)


def markdown(table: pd.DataFrame, digits: int = 2) -> str:
    """``table`` as a Markdown table, each ``X_mean`` / ``X_ci95`` pair shown as ``mean ± ci``
    (``_min`` / ``_max`` columns left out)."""
    def pair(mean: str, ci: str) -> Callable[[Any], str]:
        return lambda r: f"{r[mean]:.{digits}f} ± {r[ci]:.{digits}f}"

    def plain(col: str) -> Callable[[Any], str]:
        return lambda r: f"{r[col]:.{digits}f}" if isinstance(r[col], float) else str(r[col])

    cols: list[tuple[str, Callable[[Any], str]]] = []
    for c in table.columns:
        if c.endswith(("_ci95", "_min", "_max")):
            continue
        if c.endswith("_mean"):
            base = c[: -len("_mean")]
            cols.append((base, pair(c, f"{base}_ci95")))
        else:
            cols.append((c, plain(c)))
    lines = ["| " + " | ".join(name for name, _ in cols) + " |", "|" + "---|" * len(cols)]
    for _, r in table.iterrows():
        lines.append("| " + " | ".join(f(r) for _, f in cols) + " |")
    return "\n".join(lines) + "\n"


def table2(
    maps: int = 1000,
    *,
    obstacles: Sequence[int] = (5, 10, 15),
    seed: int = 0,
    backend: str = "local",
    address: Optional[str] = None,
    workers: Optional[int] = None,
    out: Optional[Union[str, os.PathLike[str]]] = None,
    progress: bool = True,
    rows: bool = False,
    **params: Sequence[Any],
) -> Any:
    """The paper's Table 2 over ``maps`` seeded scenes per obstacle count (seeds ``seed ..
    seed + maps``), as ``dastar reproduce table2`` defines it: the conventional A* (Euclidean
    heuristic, the search alone, task ``plan``) and DA* with the path generator without the
    speed profile (task ``plan_path``, its ``path_wall_s``), on the same inflated grid.

    ``params`` are further parameters of both tasks (lists, as for :func:`run`). Returns one
    row per obstacle count: ``maps``, ``astar_ms_*`` and ``dastar_ms_*`` (wall time, ms),
    ``reduction_pct_*`` ((raw length − curve length) / raw length · 100), each as ``_mean``,
    ``_ci95`` (95 % CI half-width), ``_min`` and ``_max`` over the maps that succeeded, and the
    failure counts; with ``rows=True`` the tuple ``(table, astar_rows, dastar_rows)``.
    """
    common = dict(seeds=range(seed, seed + maps), backend=backend, address=address, workers=workers, out=out, progress=progress)
    grid = {"obstacles": list(obstacles), **params}
    astar = run("plan", params={**grid, "variant": ["astar"]}, **common)  # type: ignore[arg-type]
    dastar = run("plan_path", params={**grid, "variant": ["dastar"]}, **common)  # type: ignore[arg-type]
    a = astar[astar["error"].isna()].assign(astar_ms=lambda d: d["plan_wall_s"] * 1e3)
    d = dastar[dastar["error"].isna()].assign(dastar_ms=lambda d: d["path_wall_s"] * 1e3)
    by = ["obstacles", *params]
    ta = summarize(a, by, ["astar_ms"])
    td = summarize(d, by, ["dastar_ms", "reduction_pct"])
    table = ta.drop(columns="n").merge(td.drop(columns="n"), on=by, how="outer")
    counts = astar.groupby(by, sort=False).size().rename("maps").reset_index()
    fails_a = astar.groupby(by, sort=False)["error"].apply(lambda e: int(e.notna().sum())).rename("astar_failed").reset_index()
    fails_d = dastar.groupby(by, sort=False)["error"].apply(lambda e: int(e.notna().sum())).rename("dastar_failed").reset_index()
    table = counts.merge(table, on=by, how="left").merge(fails_a, on=by).merge(fails_d, on=by)
    return (table, astar, dastar) if rows else table


TABLE4_METRICS = (
    "distance_m",
    "reach_time_s",
    "max_speed_mps",
    "mean_speed_mps",
    "max_tracking_error_m",
    "rms_tracking_error_m",
    "min_clearance_m",
)
"""The metrics :func:`table4` summarises."""


def table4(
    scenes: int = 100,
    *,
    obstacles: int = 10,
    seed: int = 0,
    variants: Sequence[str] = tuple(VARIANTS["fly"]),
    backend: str = "local",
    address: Optional[str] = None,
    workers: Optional[int] = None,
    out: Optional[Union[str, os.PathLike[str]]] = None,
    progress: bool = True,
    rows: bool = False,
    **params: Sequence[Any],
) -> Any:
    """The paper's Table 4 over ``scenes`` seeded scenes: the four flown variants of
    ``dastar reproduce table4`` (task ``fly``). Returns one row per variant: ``scenes``,
    ``reached``, and for each of :data:`TABLE4_METRICS` ``_mean``, ``_ci95``, ``_min``, ``_max``
    (``reach_time_s`` over the reached flights); with ``rows=True`` ``(table, rows)``."""
    df = run(
        "fly",
        params={"obstacles": [obstacles], **params, "variant": list(variants)},
        seeds=range(seed, seed + scenes),
        backend=backend,
        address=address,
        workers=workers,
        out=out,
        progress=progress,
    )
    flown = df[df["error"].isna()]
    by = ["variant", *params]
    table = summarize(flown, by, TABLE4_METRICS).rename(columns={"n": "flown"})
    reached = flown.groupby(by, sort=False)["reached"].sum().astype(int).rename("reached").reset_index()
    counts = df.groupby(by, sort=False).size().rename("scenes").reset_index()
    table = counts.merge(reached, on=by, how="left").merge(table, on=by, how="left")
    return (table, df) if rows else table


# --------------------------------------------------------------------------------------------
# Command line


def _parse_seeds(text: str) -> list[int]:
    """``'0:1000'`` (a range), ``'7'`` or ``'1,5,9'``."""
    if ":" in text:
        lo, _, hi = text.partition(":")
        return list(range(int(lo or 0), int(hi)))
    return [int(s) for s in text.split(",") if s.strip()]


def refusals(df: pd.DataFrame) -> tuple[int, int, Optional[str]]:
    """``(refused, cells, first reason)`` of a study's rows: how many of its cells (parameter
    combinations) the library refused on at least one seed, how many cells there are, and the
    ``error`` of the first refused row (None if none was refused)."""
    cell = [c for c in df.columns if c in _BY_NAME or c in ("task", "variant")]
    refused = df["error_type"] == REFUSED
    cells = df[cell].drop_duplicates()
    bad = df.loc[refused, cell].drop_duplicates()
    first = str(df.loc[refused, "error"].iloc[0]) if refused.any() else None
    return len(bad), len(cells), first


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m dastar_rs.sweep``: runs :func:`run` and writes the rows (``--out``: parquet
    directory; otherwise CSV on stdout). Prints one ``error:`` line and returns 2 on bad
    arguments. Cells the library refuses are rows like any other: their count and the first
    reason go to stderr, and the exit status is 0, or 1 with ``--strict``."""
    parser = argparse.ArgumentParser(
        prog="python -m dastar_rs.sweep",
        description="Run a dastar study over seeds and parameters (one row per combination and seed).",
        epilog="parameters: " + ", ".join(f"{p.name} ({p.doc})" for p in PARAMS) + "; variant: "
        + "; ".join(f"{t}: {', '.join(v)}" for t, v in VARIANTS.items()),
    )
    parser.add_argument("--task", choices=TASKS, default="plan_path")
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=V1,V2",
        help="a swept parameter (repeatable); values of a vector parameter are separated by ';' "
        "(--param 'wind_mps=3,0,0;0,0,0')",
    )
    parser.add_argument("--seeds", default="0:10", help="'0:1000', '7' or '1,5,9' (default 0:10)")
    parser.add_argument("--backend", choices=("local", "ray"), default="local")
    parser.add_argument("--address", default=None, help="Ray cluster address (default: start a local one)")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--out", default=None, help="parquet directory (resumes); default: CSV on stdout")
    parser.add_argument("--no-progress", action="store_true")
    parser.add_argument("--strict", action="store_true", help="exit 1 if the library refused a cell")
    args = parser.parse_args(argv)
    try:
        params: dict[str, list[str]] = {}
        for item in args.param:
            name, sep, values = item.partition("=")
            if not sep or not values:
                raise ValueError(f"--param: expected NAME=V1,V2, got {item!r}")
            # Sizes are 'XxYxZ', so commas separate values; a vector's own commas separate its
            # components, and ';' its values ('wind_mps=3,0,0;0,0,0').
            param = _BY_NAME.get(name.strip())
            separator = ";" if param is not None and param.vector else ","
            params[name.strip()] = [v.strip() for v in values.split(separator)]
        df = run(
            args.task,
            params=params,
            seeds=_parse_seeds(args.seeds),
            backend=args.backend,
            address=args.address,
            workers=args.workers,
            out=args.out,
            progress=not args.no_progress,
        )
    except (ValueError, ds.DastarError, OSError) as err:
        # OSError: the --out directory cannot be made or written (its message names the path).
        print(f"error: {err}", file=sys.stderr)
        return 2
    if args.out is None:
        df.to_csv(sys.stdout, index=False)
    else:
        failed = int((df["error"].notna() & (df["error_type"] != REFUSED)).sum())
        print(f"{len(df)} rows ({failed} failed) in {args.out}", file=sys.stderr)
    refused, cells, first = refusals(df)
    if refused:
        print(f"{refused} of {cells} cells refused; first: {first}", file=sys.stderr)
        return 1 if args.strict else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
