"""Studies over seeds and parameters: one row per (parameter combination, seed).

>>> from dastar_rs import sweep
>>> df = sweep.run("plan", params={"obstacles": [5, 10], "variant": ["astar", "dastar"]},
...                seeds=range(3), workers=1, progress=False)
>>> len(df), list(df.columns[:4])
(12, ['task', 'obstacles', 'variant', 'seed'])

``task`` is ``"plan"`` (the search alone), ``"plan_path"`` (search plus the path generator:
simplification, NURBS fit, certification and speed profile) or ``"fly"`` (the whole pipeline and
the simulated flight, :func:`dastar_rs.fly`), ``"fleet"`` (seeded random intents asking one
:class:`dastar_rs.Airspace` over a procedural city for reservations: acceptance, refusal reasons,
delays and detours) or ``"explore"`` (one flight across a procedural city that the drone only
knows through its sensor, :func:`dastar_rs.explore`). ``params`` maps the names of :data:`PARAMS` (and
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

The package's modules, one job each: :mod:`~dastar_rs.sweep.params` (tasks, parameters,
variants and their checks), :mod:`~dastar_rs.sweep.tasks` (the rows, run in the workers),
:mod:`~dastar_rs.sweep.cities` (the fleet and explore rows),
:mod:`~dastar_rs.sweep.rows` (rows as DataFrames), :mod:`~dastar_rs.sweep.store` (the parquet
directory), :mod:`~dastar_rs.sweep.backends` (process pool and Ray), :mod:`~dastar_rs.sweep.study`
(:func:`run`), :mod:`~dastar_rs.sweep.stats` (confidence intervals and summaries),
:mod:`~dastar_rs.sweep.tables` (the paper's tables, summarised by the Rust code of
``dastar reproduce``) and :mod:`~dastar_rs.sweep.cli` (the command line).

Requires pandas (and pyarrow for ``out=``, tqdm for progress bars, ray for ``backend="ray"``):
``pip install 'dastar-rs[ray]'``.
"""

from __future__ import annotations

try:
    import pandas  # type: ignore[import-untyped]  # noqa: F401
except ImportError as _err:  # pragma: no cover - exercised in the wheel smoke test
    raise ImportError("dastar_rs.sweep needs pandas: pip install 'dastar-rs[ray]' (pandas, pyarrow, tqdm, ray)") from _err

from .cli import main
from .params import PARAMS, TASKS, VARIANTS, Param
from .rows import REFUSED, refusals
from .stats import ci95, markdown, summarize, t_quantile
from .study import run
from .tables import TABLE4_METRICS, table2, table4

__all__ = [
    "PARAMS",
    "REFUSED",
    "TABLE4_METRICS",
    "TASKS",
    "VARIANTS",
    "Param",
    "ci95",
    "main",
    "markdown",
    "refusals",
    "run",
    "summarize",
    "t_quantile",
    "table2",
    "table4",
]
