"""The tasks on a procedural city, seeded by the row's seed: a fleet of flights asking one
airspace for reservations (``"fleet"``), and one flight into the unknown city (``"explore"``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

import dastar_rs as ds

from .params import _kwargs

FLEET_CITY_M = "1000x1000x150"
"""The fleet task's default city, 'XxYxZ' metres."""

EXPLORE_CITY_M = "300x300x60"
"""The explore task's default city, 'XxYxZ' metres."""

_CRUISE_Z_M = 25.5
"""The explore task's start and goal altitude, m: above the street, below most roofs."""


def city(settings: Mapping[str, Any], seed: int, default_size: str) -> Any:
    """The row's city: ``Scene.city`` of ``size_m`` and the seed, with ``movers`` movers, its
    buildings at most 20 m below the map's top (and at most 120 m tall)."""
    size = tuple(float(v) for v in str(settings.get("size_m", default_size)).split("x"))
    roofs = min(120.0, size[2] - 20.0)
    movers = int(settings.get("movers", 0))
    return ds.Scene.city(size_m=size, seed=seed, max_height_m=roofs, movers=movers, mover_seed=seed)


def row_fleet(settings: Mapping[str, Any], scene: Any, seed: int) -> dict[str, Any]:
    """Seeded random intents, requested in a batch; acceptance, reasons, delays and detours."""
    grid = scene.voxelize(1.0)
    airspace = ds.Airspace(grid, **_kwargs("fleet", {k: v for k, v in settings.items() if k.startswith("separation")}, scene=False))
    limits = _kwargs("fleet", {k: v for k, v in settings.items() if k in ("v_max_mps", "a_max_mps2")}, scene=False)
    count = int(settings.get("fleet_size", 20))
    window_s = 60.0 * float(settings.get("window_min", 30.0))
    intents = airspace.random_intents(count, seed=seed, window_s=window_s)
    if limits:
        intents = [ds.Intent(i.id, i.start, i.goal, i.earliest_departure_s, i.latest_arrival_s, **limits) for i in intents]
    answers = airspace.request_many(intents)
    accepted = [a for a in answers if isinstance(a, ds.Reservation)]
    reasons: dict[str, int] = {}
    for a in answers:
        if isinstance(a, ds.RefusedError):
            reasons[a.reason] = reasons.get(a.reason, 0) + 1
    delays = np.array([r.delay_s for r in accepted], dtype=float)
    extra = np.array([r.length_m / r.solo_length_m - 1.0 for r in accepted if r.solo_length_m > 0], dtype=float)
    nan = float("nan")
    return {
        "intents": count,
        "accepted": len(accepted),
        "acceptance_pct": 100.0 * len(accepted) / count if count else nan,
        "refused_reasons": ";".join(f"{k}={v}" for k, v in sorted(reasons.items())),
        "mean_delay_s": float(delays.mean()) if len(delays) else nan,
        "max_delay_s": float(delays.max()) if len(delays) else nan,
        "mean_extra_distance_pct": 100.0 * float(extra.mean()) if len(extra) else nan,
        "max_extra_distance_pct": 100.0 * float(extra.max()) if len(extra) else nan,
    }


def row_explore(settings: Mapping[str, Any], scene: Any, seed: int) -> dict[str, Any]:
    """One flight between opposite corners of the city's border street, at 25.5 m."""
    sx, sy, _ = scene.bounds[3:]
    start, goal = (5.5, 5.5, _CRUISE_Z_M), (sx - 5.5, sy - 5.5, _CRUISE_Z_M)
    kind = str(settings.get("sensor", "lidar"))
    if kind not in ("lidar", "depth"):
        raise ds.InvalidInputError(f"sensor: expected 'lidar' or 'depth', got {kind!r}")
    sensor = ds.Lidar(seed=seed) if kind == "lidar" else ds.DepthCamera(seed=seed)
    result = ds.explore(scene, start, goal, sensor=sensor, **_kwargs("explore", settings, scene=False))
    m = result.metrics
    replans = result.replans_frame()
    latency = replans["total_s"].to_numpy() if "total_s" in replans.columns else np.array([])
    movers = [d for d in (m["min_mover_distance_m"] or []) if d is not None]
    return {
        "outcome": result.outcome,
        "reached": result.outcome == "reached",
        "reason": result.reason,
        "distance_m": m["distance_m"],
        "optimum_length_m": m["optimum_length_m"],
        "distance_ratio": m["distance_ratio"],
        "min_clearance_m": m["min_clearance_m"],
        "min_mover_distance_m": min(movers) if movers else float("nan"),
        "holding_s": m["holding_s"],
        "flight_time_s": m["flight_time_s"],
        "real_time_factor": m["real_time_factor"],
        "replans": len(replans),
        "replan_p50_s": float(np.median(latency)) if len(latency) else float("nan"),
        "replan_p99_s": float(np.quantile(latency, 0.99)) if len(latency) else float("nan"),
    }
