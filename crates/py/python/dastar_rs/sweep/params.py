"""The study's vocabulary: the tasks, the sweepable parameters and the named variants, and the
checks that turn ``params`` into settings dicts (one per parameter combination)."""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Union

import numpy as np

TASKS = ("plan", "plan_path", "fly", "fleet", "explore")
"""The tasks :func:`run` knows."""

_ROUTE_TASKS = ("plan", "plan_path", "fly")
"""The tasks that plan one route through a random urban scene or a map."""

_CITY_TASKS = ("fleet", "explore")
"""The tasks on a procedural city (:meth:`dastar_rs.Scene.city`, seeded by the row's seed)."""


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
    return {task: targets for task in _ROUTE_TASKS}


def _only(task: str, *targets: str) -> dict[str, tuple[str, ...]]:
    return {task: targets}


def _smoothed(*targets: str) -> dict[str, tuple[str, ...]]:
    return {"plan_path": targets, "fly": targets}


def _flown(*targets: str) -> dict[str, tuple[str, ...]]:
    return {"fly": targets}


PARAMS: tuple[Param, ...] = (
    # The scene.
    Param("obstacles", int, _every("obstacles"), "buildings in the random urban scene", scene=True),
    Param(
        "size_m",
        str,
        {**_every(), **{task: () for task in _CITY_TASKS}},
        "scene size 'XxYxZ' in metres (goal at the far corner; the city's size for fleet and explore)",
        scene=True,
    ),
    Param("map", str, _every(), "a .3dmap file instead of the random scene; the seed picks start and goal", scene=True),
    # The planner.
    Param("heuristic", str, _every("heuristic"), "the search heuristic"),
    Param("w_alt", float, _every("w_alt"), "Density-A* altitude weight"),
    Param("w_obs", float, _every("w_obs"), "Density-A* obstacle-density weight"),
    Param("penalty", str, _every("penalty"), "'heuristic' or 'edge_cost'"),
    Param(
        "algorithm", str, {"plan": ("algorithm",)}, "the search: 'astar', 'jps' or 'auto' (plan only: the path generator picks by itself)"
    ),
    Param("weight", float, _every("weight"), "weighted A*: the cost found is at most weight x the optimum (>= 1)"),
    # The path generator (the safety zone also inflates the bare search's grid).
    Param(
        "uav_radius_m",
        float,
        {"plan": (), **_smoothed("uav_radius_m"), "explore": ("uav_radius_m",)},
        "UAV radius: safety zone and certified sphere, m",
    ),
    Param("alpha", float, _smoothed("alpha"), "first mobility setting of the NURBS fit"),
    Param("epsilon", float, _smoothed("eps"), "Eq. 8's epsilon"),
    Param("angle_deg", float, _smoothed("angle_threshold_deg"), "simplification's turning-angle threshold, degrees"),
    Param(
        "a_max_mps2",
        float,
        {**_smoothed("a_max"), "fleet": ("a_max_mps2",), "explore": ("a_max_mps2",)},
        "speed profile's acceleration limit, m/s^2",
    ),
    # The flight; the speed limit bounds the speed profile and, flying, the follower.
    Param(
        "v_max_mps",
        float,
        {"plan_path": ("v_max",), "fly": ("v_max", "v_max_mps"), "fleet": ("v_max_mps",), "explore": ("v_max_mps",)},
        "speed limit, m/s",
    ),
    Param("follower", str, _flown("follower"), "'triplet' or 'trajectory'"),
    Param("smooth", bool, _flown("smooth"), "fly the certified curve (True) or the raw nodes"),
    Param("wind_mps", str, _flown("wind_mps"), "steady wind 'wx,wy,wz' (ENU, m/s, where the air moves to)", vector=True),
    Param("gust_rms_mps", float, _flown("gust_rms_mps"), "Dryden gusts' RMS per axis, m/s"),
    Param("wind_seed", int, _flown("wind_seed"), "seed of the gusts"),
    # A fleet sharing the city's airspace.
    Param("fleet_size", int, _only("fleet"), "intents requested, first come first served"),
    Param("separation_h_m", float, _only("fleet", "separation_h_m"), "horizontal separation minimum, m"),
    Param("separation_v_m", float, _only("fleet", "separation_v_m"), "vertical separation minimum, m"),
    Param("window_min", float, _only("fleet"), "departures uniform over this many minutes"),
    # A flight into the unknown city.
    Param("sensor", str, _only("explore"), "'lidar' (16 beams) or 'depth' (a forward depth camera)"),
    Param("resolution_m", float, _only("explore", "resolution_m"), "the belief map's cells, m"),
    Param("replan_rate_hz", float, _only("explore", "replan_rate_hz"), "replans per second"),
    Param("movers", int, _only("explore"), "moving obstacles in the city (up to 1 m/s)", scene=True),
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
    "fleet": {},
    "explore": {},
}
"""Per task, the named variants ``params["variant"]`` selects and the parameters each sets (a
parameter a variant sets cannot be swept beside it)."""

# The paper's start and goal, 2.5 m in from opposite ground corners of the map.
_START = (2.5, 2.5, 1.5)
_CORNER_INSET_M = 2.5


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
    # float() of a numpy complex only warns and drops the imaginary part.
    if isinstance(value, numbers.Complex) and not isinstance(value, numbers.Real):
        raise ValueError(f"{param.name}: expected a real number, got {value!r}")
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
