"""Aggregate a sweep's episode rows into one summary row per axis point, with 95 % intervals.

Per axis point, over its episodes (rows of episodes.csv):
- ``n``: episodes, ``n_error``: those with status ``error`` (they carry no metrics and are left
  out of everything below).
- ``collision_rate``: share of the non-error episodes with ``collision`` = 1, with its 95 % Wilson
  score interval ``collision_rate_lo95`` .. ``collision_rate_hi95`` (Wilson 1927; it stays inside
  [0, 1] and is not degenerate at 0 or n collisions, unlike the t or Wald interval).
  ``collision_rate_ci95`` is half its width; the Wilson interval is not centred on the rate.
- for each metric: ``<metric>_mean`` and ``<metric>_ci95``, the half-width of the 95 % Student-t
  interval of the mean, t(0.975, k-1) * s / sqrt(k), over the k episodes whose value is finite;
  ``<metric>_finite_share`` = k / (n - n_error). Infinite values (min TTC when never closing) and
  empty cells (no SSM conflict logged) are not finite: the mean is the mean of the finite values,
  and the share says how many they are. Fewer than 2 finite values: ``_ci95`` is NaN;
  none: ``_mean`` is NaN too.
Both from scipy.stats (binomtest(...).proportion_ci(method="wilson"), t.ppf).
Reference: Wilson, E. B. (1927), JASA 22(158); any statistics text for the t-interval.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from scipy import stats

CONFIDENCE: float = 0.95  # the level of every interval here (a convention, not a tunable)


def summary_columns(axis_keys: Sequence[str], metric_names: Sequence[str]) -> list[str]:
    """The summary.csv header: axis columns, counts, collision rate, then three per metric."""
    cols = [*axis_keys, "n", "n_error", "collision_rate", "collision_rate_ci95",
            "collision_rate_lo95", "collision_rate_hi95"]
    for m in metric_names:
        cols += [f"{m}_mean", f"{m}_ci95", f"{m}_finite_share"]
    return cols


def number(cell: Any) -> float:
    """A CSV cell as a float: '' or None is NaN, 'inf' is inf."""
    if cell is None or cell == "":
        return math.nan
    return float(cell)


def t_halfwidth(values: Sequence[float]) -> float:
    """Half-width of the 95 % Student-t interval of the mean of ``values`` (NaN for < 2)."""
    k = len(values)
    if k < 2:
        return math.nan
    s = float(np.std(values, ddof=1))
    return float(stats.t.ppf(0.5 + CONFIDENCE / 2, k - 1)) * s / math.sqrt(k)


def wilson_interval(successes: int, n: int) -> tuple[float, float]:
    """The 95 % Wilson score interval of a proportion ``successes / n`` (NaNs for n = 0)."""
    if n == 0:
        return math.nan, math.nan
    ci = stats.binomtest(successes, n).proportion_ci(confidence_level=CONFIDENCE, method="wilson")
    return float(ci.low), float(ci.high)


def metric_stats(values: Sequence[float]) -> tuple[float, float, float]:
    """(mean, t half-width, finite share) of one metric over the non-error episodes."""
    finite = [v for v in values if math.isfinite(v)]
    mean = float(np.mean(finite)) if finite else math.nan
    share = len(finite) / len(values) if values else math.nan
    return mean, t_halfwidth(finite), share


def summarize_point(point: Mapping[str, str], rows: Sequence[Mapping[str, Any]],
                    metric_names: Sequence[str]) -> dict[str, Any]:
    """The summary row of one axis point (its axis cells in ``point``) from its episode rows."""
    ok = [r for r in rows if r["status"] != "error"]
    collisions = sum(1 for r in ok if number(r["collision"]) > 0)
    lo, hi = wilson_interval(collisions, len(ok))
    out: dict[str, Any] = {**point, "n": len(rows), "n_error": len(rows) - len(ok),
                           "collision_rate": collisions / len(ok) if ok else math.nan,
                           "collision_rate_ci95": (hi - lo) / 2, "collision_rate_lo95": lo,
                           "collision_rate_hi95": hi}
    for m in metric_names:
        mean, ci, share = metric_stats([number(r[m]) for r in ok])
        out[f"{m}_mean"], out[f"{m}_ci95"], out[f"{m}_finite_share"] = mean, ci, share
    return out


def summarize(rows: Sequence[Mapping[str, Any]], axis_keys: Sequence[str],
              points: Sequence[Sequence[str]], metric_names: Sequence[str]) -> list[dict[str, Any]]:
    """One summary row per axis point, in the order of ``points`` (tuples of axis cells, as in
    episodes.csv); rows whose axis cells match no point are ignored."""
    groups: dict[tuple[str, ...], list[Mapping[str, Any]]] = {tuple(p): [] for p in points}
    for r in rows:
        key = tuple(r[k] for k in axis_keys)
        if key in groups:
            groups[key].append(r)
    return [summarize_point(dict(zip(axis_keys, p)), groups[tuple(p)], metric_names)
            for p in points]
