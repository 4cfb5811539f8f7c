"""Statistics over finished tables: Student's t quantile, the 95 % confidence interval of a
mean, group summaries, and Markdown."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Callable, Union

import numpy as np
import pandas as pd  # type: ignore[import-untyped]

from dastar_rs._dastar_rs import _stats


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


def finite_values(values: Any) -> np.ndarray:
    """The finite values of a column (missing values and NaN left out) as float64."""
    x = pd.Series(values).to_numpy(dtype="float64", na_value=np.nan)
    return x[np.isfinite(x)]


def min_max_mean(values: Any) -> tuple[float, float, float]:
    """``(min, max, mean)`` of the finite values, computed by the Rust statistics of
    ``dastar reproduce`` (all NaN when there are none)."""
    stats = _stats(finite_values(values).tolist())
    if stats is None:
        return float("nan"), float("nan"), float("nan")
    lo, hi, mean, _ = stats
    return lo, hi, mean


def summarize(df: pd.DataFrame, by: Union[str, Sequence[str]], metrics: Sequence[str]) -> pd.DataFrame:
    """Per group of ``by``: ``n`` (rows), and for each metric ``<metric>_mean``,
    ``<metric>_ci95`` (half-width of the 95 % CI of the mean over its finite values), ``_min``
    and ``_max``; the mean, minimum and maximum are those ``dastar reproduce`` computes."""
    by = [by] if isinstance(by, str) else list(by)
    records = []
    for key, group in df.groupby(by, sort=False):
        rec: dict[str, Any] = dict(zip(by, key if isinstance(key, tuple) else (key,)))
        rec["n"] = len(group)
        for m in metrics:
            lo, hi, mean = min_max_mean(group[m])
            rec[f"{m}_mean"], rec[f"{m}_ci95"] = mean, ci95(group[m])[1]
            rec[f"{m}_min"], rec[f"{m}_max"] = lo, hi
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
