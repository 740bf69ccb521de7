"""Summaries over independent runs with 95% intervals, as the reproductions report them.

Two shapes, one module.  JSON-ready dicts for results.json:

* :func:`mean_interval` — mean and Student-t interval of per-run values;
* :func:`fraction_interval` — ``k`` of ``n`` runs with Wilson's score interval;
* :func:`median_interval` — median and percentile-bootstrap interval of per-run times that
  may be censored (``None``: the event did not happen within the budget, counted as later
  than every observed time); the median of an even count is the lower middle value.

Each returns a JSON-ready dict; bounds that are infinite (censored) come out as ``None``.

And ``(centre, low, high)`` tuples for verdicts that compare two learners:

* :func:`mean_ci` / :func:`median_ci` — the mean / median over seeds with its 95%
  percentile-bootstrap interval (resampling the seeds with replacement from a seeded generator);
* :func:`above` — "A beats B" only when A's interval lies wholly above B's; :func:`fmt_ci`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from fuzzyrl.experiments.plots import mean_and_band

Interval = tuple[float, float, float]
N_BOOT = 10_000
Z95 = 1.959963984540054
#: two-sided 95% Student-t quantiles for 1 … 30 degrees of freedom
_T95 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145,
        2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048,
        2.045, 2.042)  # fmt: skip


def t95(df: int) -> float:
    """The 97.5% quantile of Student's t with ``df`` degrees of freedom (Cornish–Fisher above 30)."""
    if df < 1:
        return math.inf
    if df <= len(_T95):
        return _T95[df - 1]
    z = Z95
    return z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def mean_interval(values: Sequence[float]) -> dict[str, Any]:
    """``{"mean", "ci95": [lo, hi], "per_run"}`` (no interval from a single run)."""
    v = np.asarray(values, dtype=np.float64)
    m = float(v.mean())
    half = t95(v.size - 1) * float(v.std(ddof=1)) / math.sqrt(v.size) if v.size > 1 else math.inf
    return {"mean": m, "ci95": [_finite(m - half), _finite(m + half)], "per_run": v.tolist()}


def fraction_interval(k: int, n: int) -> dict[str, Any]:
    """``{"k", "n", "fraction", "ci95"}`` with Wilson's score interval."""
    p = k / n
    centre = (p + Z95**2 / (2 * n)) / (1 + Z95**2 / n)
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95**2 / (4 * n * n)) / (1 + Z95**2 / n)
    return {"k": k, "n": n, "fraction": p, "ci95": [max(0.0, centre - half), min(1.0, centre + half)]}


def median_interval(times: Sequence[float | None], resamples: int = 2000, seed: int = 0) -> dict[str, Any]:
    """``{"median", "ci95", "censored", "per_run"}`` of times where ``None`` is "not within
    the budget"; the median (or a bound) is ``None`` when it falls among the censored runs."""
    t = np.asarray([math.inf if x is None else float(x) for x in times])
    boot = _bootstrap_medians(t, resamples, seed, choice=True)
    lo, hi = np.quantile(boot, [0.025, 0.975], method="inverted_cdf")
    return {
        "median": _finite(float(np.quantile(t, 0.5, method="inverted_cdf"))),
        "ci95": [_finite(float(lo)), _finite(float(hi))],
        "censored": int(np.isinf(t).sum()),
        "per_run": [None if x is None else float(x) for x in times],
    }


def interval_text(summary: dict[str, Any], fmt: str = "{:.3g}") -> str:
    """``"m [lo, hi]"`` for a :func:`mean_interval` or :func:`median_interval` summary."""
    centre = summary.get("mean", summary.get("median"))

    def f(x: float | None) -> str:
        return "∞" if x is None else fmt.format(x)

    lo, hi = summary["ci95"]
    return f"{f(centre)} [{f(lo)}, {f(hi)}]"


def _bootstrap_medians(data: np.ndarray, resamples: int, seed: int, choice: bool = False) -> np.ndarray:
    """Medians of ``resamples`` resamples of ``data`` with replacement (seeded generator);
    ``choice`` keeps the draw order of ``Generator.choice`` used by :func:`median_interval`."""
    rng = np.random.default_rng(seed)
    if choice:
        return np.median(rng.choice(data, size=(resamples, data.size), replace=True), axis=1)
    return np.median(data[rng.integers(0, len(data), (resamples, len(data)))], axis=1)


def mean_ci(values: Sequence[float] | np.ndarray, ci: float = 0.95, seed: int = 0) -> Interval:
    """``(mean, low, high)``: the mean over seeds and its percentile-bootstrap interval."""
    data = np.asarray(values, dtype=np.float64).reshape(-1, 1)
    mean, lo, hi = mean_and_band(data, ci=ci, n_boot=N_BOOT, seed=seed)
    return float(mean[0]), float(lo[0]), float(hi[0])


def median_ci(values: Sequence[float] | np.ndarray, ci: float = 0.95, seed: int = 0) -> Interval:
    """``(median, low, high)``: the median over seeds and its percentile-bootstrap interval
    (values may be ``inf`` for runs that never got there)."""
    data = np.asarray(values, dtype=np.float64)
    boots = _bootstrap_medians(data, N_BOOT, seed)
    lo, hi = np.percentile(boots, [100 * (1 - ci) / 2, 100 * (1 + ci) / 2], method="lower")
    return float(np.median(data)), float(lo), float(hi)


def above(a: Interval, b: Interval) -> bool:
    """Whether interval ``a`` lies wholly above ``b`` (``a``'s low end over ``b``'s high end)."""
    return a[1] > b[2]


def fmt_ci(x: Interval, digits: int = 2) -> str:
    """``"m [lo, hi]"``."""
    return f"{x[0]:.{digits}f} [{x[1]:.{digits}f}, {x[2]:.{digits}f}]"
