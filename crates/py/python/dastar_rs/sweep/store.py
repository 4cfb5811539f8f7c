"""The ``out=`` directory: parquet parts, one per finished chunk, written atomically and read
back to resume a study."""

from __future__ import annotations

import hashlib
import os
import time

import pandas as pd  # type: ignore[import-untyped]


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
    digest = hashlib.sha1(
        pd.util.hash_pandas_object(df.drop(columns=[c for c in df if c.endswith("_wall_s")]), index=False).values.tobytes()
    ).hexdigest()[:16]
    name = f"part-{time.time_ns()}-{digest}.parquet"
    tmp = os.path.join(out, f".{name}.tmp")
    df.to_parquet(tmp, index=False)
    os.replace(tmp, os.path.join(out, name))
