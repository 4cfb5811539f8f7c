"""``run``: a study's combinations and seeds cut into chunks, run on a backend, written to
``out`` as they finish, and returned as one table in the canonical order."""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any, Optional, Union

import pandas as pd  # type: ignore[import-untyped]

from .backends import _cores, _local, _ray
from .params import PARAMS, _combinations, _seed_list
from .rows import _frame, _key, _key_columns, _plain, _sorted
from .store import _read_done, _write_part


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
        task: ``"plan"``, ``"plan_path"``, ``"fly"``, ``"fleet"`` or ``"explore"``.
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
