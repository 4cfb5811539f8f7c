"""Rows as DataFrames: the identifying columns, fixed column order and dtypes (so tables from
any backend, chunking or resumed file compare equal), the canonical row order, and the count of
refused cells."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Optional

import numpy as np
import pandas as pd  # type: ignore[import-untyped]

from .params import _BY_NAME, PARAMS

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


def _key(task: str, settings: Mapping[str, Any], seed: int, keys: Sequence[str]) -> tuple[Any, ...]:
    """The identity of a row: its key columns' values as plain Python values."""
    row = {"task": task, **settings, "seed": seed}
    return tuple(_plain(row[k]) for k in keys)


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
