"""The paper's Table 2 and Table 4 as studies: rows from :func:`run`, summarised per obstacle
count or per flown variant."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from typing import Any, Optional, Union

import pandas as pd  # type: ignore[import-untyped]

from dastar_rs._dastar_rs import _table2_summary, _table4_summary

from .params import VARIANTS
from .stats import ci95
from .study import run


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
    table = table2_rows(astar, dastar, ["obstacles", *params])
    return (table, astar, dastar) if rows else table


def table2_rows(astar: pd.DataFrame, dastar: pd.DataFrame, by: Sequence[str]) -> pd.DataFrame:
    """Table 2 from its rows (the ``plan`` rows of A* and the ``plan_path`` rows of DA*), one row
    per group of ``by`` (the obstacle count first): summarised by ``dastar reproduce table2``'s
    own summary (which maps count, the minimum, maximum and mean, the failures), with the 95 %
    confidence half-widths of :func:`ci95` beside them."""
    by = list(by)
    dastar_groups = dict(iter(dastar.groupby(by, sort=False)))
    records = []
    for key, a in astar.groupby(by, sort=False):
        d = dastar_groups.get(key, dastar.iloc[:0])
        a_ok, d_ok = a["error"].isna(), d["error"].isna()
        astar_ms = a["plan_wall_s"] * 1e3
        dastar_ms = d["path_wall_s"] * 1e3
        (row,) = _table2_summary(
            [key[0]] * (len(a) + len(d)),
            ["astar"] * len(a) + ["dastar"] * len(d),
            [float(t) if ok else None for t, ok in zip([*astar_ms, *dastar_ms], [*a_ok, *d_ok])],
            [None] * len(a) + [float(r) if ok else None for r, ok in zip(d["reduction_pct"], d_ok)],
        )
        rec: dict[str, Any] = {**dict(zip(by, key)), "maps": len(a)}
        for name, ok_values in (("astar_ms", astar_ms[a_ok]), ("dastar_ms", dastar_ms[d_ok]), ("reduction_pct", d["reduction_pct"][d_ok])):
            lo, hi, mean, _ = row[name] or (float("nan"),) * 4
            rec.update({f"{name}_mean": mean, f"{name}_ci95": ci95(ok_values)[1], f"{name}_min": lo, f"{name}_max": hi})
        rec["astar_failed"], rec["dastar_failed"] = row["astar_failures"], row["dastar_failures"]
        records.append(rec)
    table = pd.DataFrame(records)
    for col in by:
        table[col] = table[col].astype(astar[col].dtype)
    return table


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
    by = ["variant", *params]
    counts = df.groupby(by, sort=False).size().rename("scenes").reset_index()
    table = counts.merge(table4_rows(df[df["error"].isna()], by), on=by, how="left")
    return (table, df) if rows else table


def table4_rows(flown: pd.DataFrame, by: Sequence[str]) -> pd.DataFrame:
    """Table 4 from the flown rows of task ``fly``, one row per group of ``by`` (the variant
    first): summarised by ``dastar reproduce table4``'s own summary (which flights count, the
    minimum, maximum and mean), with the 95 % confidence half-widths of :func:`ci95` beside
    them."""
    by = list(by)
    records = []
    for key, group in flown.groupby(by, sort=False):
        summary = _table4_summary(key[0], [str(o) for o in group["outcome"]], _metrics_json(group))
        rec: dict[str, Any] = {**dict(zip(by, key)), "reached": summary["reached"], "flown": summary["flown"]}
        for name in TABLE4_METRICS:
            lo, hi, mean, _ = summary[name] or (float("nan"),) * 4
            rec.update({f"{name}_mean": mean, f"{name}_ci95": ci95(group[name])[1], f"{name}_min": lo, f"{name}_max": hi})
        records.append(rec)
    return pd.DataFrame(records, columns=None if records else [*by, "reached", "flown"])


def _metrics_json(group: pd.DataFrame) -> str:
    """The numeric columns of ``group``, the flight metrics among them, as the JSON list of
    objects the Rust summary reads (a missing value is ``null``; other columns are ignored)."""
    records = group.select_dtypes(include="number").to_dict("records")
    return json.dumps([{k: None if pd.isna(v) else v for k, v in r.items()} for r in records])
