"""``python -m dastar_rs.sweep``: a study from the shell, its rows as CSV or a parquet
directory."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Optional

import dastar_rs as ds

from .params import _BY_NAME, PARAMS, TASKS, VARIANTS
from .rows import REFUSED, refusals
from .study import run


def _parse_seeds(text: str) -> list[int]:
    """``'0:1000'`` (a range), ``'7'`` or ``'1,5,9'``."""
    if ":" in text:
        lo, _, hi = text.partition(":")
        return list(range(int(lo or 0), int(hi)))
    return [int(s) for s in text.split(",") if s.strip()]


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m dastar_rs.sweep``: runs :func:`run` and writes the rows (``--out``: parquet
    directory; otherwise CSV on stdout). Prints one ``error:`` line and returns 2 on bad
    arguments. Cells the library refuses are rows like any other: their count and the first
    reason go to stderr, and the exit status is 0, or 1 with ``--strict``."""
    parser = argparse.ArgumentParser(
        prog="python -m dastar_rs.sweep",
        description="Run a dastar study over seeds and parameters (one row per combination and seed).",
        epilog="parameters: "
        + ", ".join(f"{p.name} ({p.doc})" for p in PARAMS)
        + "; variant: "
        + "; ".join(f"{t}: {', '.join(v)}" for t, v in VARIANTS.items()),
    )
    parser.add_argument("--task", choices=TASKS, default="plan_path")
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=V1,V2",
        help="a swept parameter (repeatable); values of a vector parameter are separated by ';' (--param 'wind_mps=3,0,0;0,0,0')",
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
