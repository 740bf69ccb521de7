"""Verdicts on a paper's claims: *agrees*, *disagrees* or *inconclusive*, each with its test.

Every row of a reproduction's paper-vs-fuzzyrl table that tests a claim carries a
:class:`Verdict`: the outcome, the test that decided it, the sample sizes, the margin (where
one applies) and the estimate with its interval.  "Disagrees" needs evidence *against* the
claim — the effect shown in the other direction, or shown absent within a stated negligible
margin; an effect not shown at the budget run is "inconclusive", and the note says how many
seeds would be needed to show the measured effect.

One test per kind of claim:

* :func:`direction` — "A learns faster / ends better than B": one-sided Mann–Whitney U
  (unpaired) or Wilcoxon signed-rank (paired) test at α = 0.05, or a bootstrap of the
  difference of means; the reverse one-sided test shows the opposite; a two-one-sided-tests
  (TOST) band ``negligible`` shows the effect absent (Mann & Whitney 1947; Wilcoxon 1945;
  Schuirmann 1987).
* :func:`equivalence` / :func:`similar` — "≈ the paper's value", "A and B are similar":
  TOST against ±margin: agrees when the (1 − 2α) interval of the difference lies inside the
  band, disagrees when it lies wholly outside it.  Never "the paper's value lies inside our
  interval", which lets noisier results agree more easily.
* :func:`single_run` — the paper shows one run: compare it with the spread of our single
  runs, a prediction interval for one new run, not the interval of our mean.
* :func:`trend` — "falls", "rises": the mean per-run slope (or first-vs-last difference) with a
  bootstrap interval over runs.
* :func:`proportion` — a rate as a proportion with Wilson's score interval (Wilson 1927).
* :func:`check` — a pass/fail check for sanity rows (no statistical test).

Ratios are judged on the log scale (``scale="log"``: margins are then multiplicative) so no
interval of a ratio goes below zero; rates are proportions.  Intervals of bootstrapped means use
the expanded percentile bootstrap, which widens the percentiles by √(n/(n−1))·t/z so small
samples keep their nominal level (Hesterberg 2015, "What teachers should know about the
bootstrap", The American Statistician 69(4)).

Power notes use the normal approximation from the measured spread: for a one-sided test at α
with power 1 − β, ``n per arm = 2 (z_{1−α} + z_{1−β})² s² / Δ²`` (unpaired; ``s²`` the mean of
the two arms' variances), ``(z_{1−α} + z_{1−β})² s_d² / Δ²`` (paired), inflated by π/3 for the
rank tests (their asymptotic relative efficiency to the t test under normality).

Pure numpy and the standard library: the normal and Student-t quantiles, the rank tests' exact
small-sample distributions and their normal approximations with the tie correction are written
here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np

from fuzzyrl.errors import ConfigError

Outcome = Literal["agrees", "disagrees", "inconclusive"]
OUTCOMES: tuple[str, ...] = ("agrees", "disagrees", "inconclusive")
ALPHA = 0.05
POWER = 0.8
#: resamples of the bootstrap tests (seeded)
N_BOOT = 4000
#: exact rank-test distributions up to this many observations per arm (no ties)
EXACT_MAX = 25

ArrayLike = Sequence[float] | np.ndarray


@dataclass(frozen=True)
class Verdict:
    """The outcome of one claim's test, stated for the reader.

    ``test`` names the test ("one-sided Mann–Whitney U, α = 0.05"), ``n`` the sample sizes
    ("10 vs 10 seeds"), ``margin`` the stated margin ("" where none applies), ``estimate`` the
    estimate with its interval, ``note`` e.g. the power estimate of an inconclusive row.
    """

    outcome: Outcome
    test: str
    n: str
    margin: str
    estimate: str
    note: str = ""

    def __post_init__(self) -> None:
        if self.outcome not in OUTCOMES:
            raise ConfigError(f"verdict outcome {self.outcome!r} is not one of {', '.join(OUTCOMES)}")

    @property
    def agrees(self) -> bool | None:
        """``True`` / ``False`` / ``None`` for agrees / disagrees / inconclusive."""
        return {"agrees": True, "disagrees": False, "inconclusive": None}[self.outcome]

    def to_json(self) -> dict[str, str]:
        return {
            "outcome": self.outcome,
            "test": self.test,
            "n": self.n,
            "margin": self.margin,
            "estimate": self.estimate,
            "note": self.note,
        }


# ------------------------------------------------------------------ formatting
def fmt(x: float) -> str:
    """A number as the tables show it: three significant digits, whole numbers above 1000."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "nan"
    if math.isinf(x):
        return "∞" if x > 0 else "−∞"
    if x == 0:
        return "0"
    if abs(x) >= 1000:
        return f"{x:.0f}"
    return f"{x:.3g}"


def _ci(centre: float, lo: float, hi: float) -> str:
    return f"{fmt(centre)} [{fmt(lo)}, {fmt(hi)}]"


def _p(p: float) -> str:
    return f"p = {p:.2g}" if p >= 1e-4 else "p < 0.0001"


def _alpha(alpha: float) -> str:
    return f"α = {alpha:g}"


def _level(alpha: float) -> str:
    return f"{100 * (1 - 2 * alpha):g} %"


# ------------------------------------------------------------------ distributions
def normal_cdf(z: float) -> float:
    """Φ(z), the standard normal distribution function."""
    return 0.5 * math.erfc(-z / math.sqrt(2.0))


@lru_cache(maxsize=256)
def normal_quantile(p: float) -> float:
    """Φ⁻¹(p) (Acklam's rational approximation, one Newton step on ``erfc``)."""
    if not 0.0 < p < 1.0:
        if p == 0.0:
            return -math.inf
        if p == 1.0:
            return math.inf
        raise ValueError(f"normal_quantile: p = {p!r} is not in [0, 1]")
    a = (-3.969683028665376e01, 2.209460984245205e02, -2.759285104469687e02, 1.383577518672690e02,
         -3.066479806614716e01, 2.506628277459239e00)  # fmt: skip
    b = (-5.447609879822406e01, 1.615858368580409e02, -1.556989798598866e02, 6.680131188771972e01,
         -1.328068155288572e01)  # fmt: skip
    c = (-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e00, -2.549732539343734e00,
         4.374664141464968e00, 2.938163982698783e00)  # fmt: skip
    d = (7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e00, 3.754408661907416e00)
    lo = 0.02425
    if p < lo:
        q = math.sqrt(-2 * math.log(p))
        x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / (
            (((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1
        )
    elif p > 1 - lo:
        q = math.sqrt(-2 * math.log(1 - p))
        x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / (
            (((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1
        )
    else:
        q = p - 0.5
        r = q * q
        x = (
            (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5])
            * q
            / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1)
        )
    e = normal_cdf(x) - p
    u = e * math.sqrt(2 * math.pi) * math.exp(x * x / 2)
    return x - u / (1 + x * u / 2)


def _betacf(a: float, b: float, x: float) -> float:
    """Continued fraction of the incomplete beta function (modified Lentz)."""
    tiny = 1e-300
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
        if abs(delta - 1.0) < 1e-15:
            break
    return h


def _betainc(a: float, b: float, x: float) -> float:
    """The regularised incomplete beta function I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    lbt = math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    if x < (a + 1.0) / (a + b + 2.0):
        return math.exp(lbt) * _betacf(a, b, x) / a
    return 1.0 - math.exp(lbt) * _betacf(b, a, 1.0 - x) / b


def t_cdf(t: float, df: float) -> float:
    """The distribution function of Student's t with ``df`` (> 0, not necessarily whole) degrees
    of freedom."""
    if math.isinf(t):
        return 1.0 if t > 0 else 0.0
    t2 = t * t
    if t2 < df:  # near the centre: I_{t²/(df+t²)}(1/2, df/2) keeps the precision
        half = 0.5 * _betainc(0.5, df / 2.0, t2 / (df + t2))
        return 0.5 + half if t > 0 else 0.5 - half
    tail = 0.5 * _betainc(df / 2.0, 0.5, df / (df + t2))
    return 1.0 - tail if t > 0 else tail


def _t_pdf(t: float, df: float) -> float:
    lg = math.lgamma((df + 1) / 2) - math.lgamma(df / 2) - 0.5 * math.log(df * math.pi)
    return math.exp(lg - (df + 1) / 2 * math.log1p(t * t / df))


@lru_cache(maxsize=4096)
def t_quantile(p: float, df: float) -> float:
    """The ``p`` quantile of Student's t with ``df`` degrees of freedom (> 0, not necessarily
    whole): Newton's method on :func:`t_cdf` from the Cornish–Fisher expansion, bisection where
    Newton does not settle; ``inf`` for ``df`` ≤ 0, the normal quantile for ``df = inf``."""
    if not 0.0 < p < 1.0:
        raise ValueError(f"t_quantile: p = {p!r} is not in (0, 1)")
    if math.isinf(df):
        return normal_quantile(p)
    if df <= 0 or math.isnan(df):
        return math.inf if p > 0.5 else -math.inf
    if p < 0.5:
        return -t_quantile(1.0 - p, df)
    if p == 0.5:
        return 0.0
    z = normal_quantile(p)
    x = z + (z**3 + z) / (4 * df) + (5 * z**5 + 16 * z**3 + 3 * z) / (96 * df**2)
    for _ in range(50):
        step = (t_cdf(x, df) - p) / _t_pdf(x, df)
        x_new = x - step
        if not math.isfinite(x_new) or x_new <= 0:
            break
        if abs(x_new - x) < 1e-12 * max(1.0, abs(x)):
            return x_new
        x = x_new
    lo, hi = 0.0, 1.0  # bisection fallback (very small df, far tails)
    while t_cdf(hi, df) < p:
        hi *= 2.0
        if hi > 1e12:
            return math.inf
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if t_cdf(mid, df) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12 * max(1.0, hi):
            break
    return 0.5 * (lo + hi)


def wilson(k: int, n: int, alpha: float = ALPHA) -> tuple[float, float]:
    """Wilson's score interval of ``k`` successes in ``n`` at two-sided level 1 − 2α (each bound
    a one-sided level-α bound)."""
    if n <= 0:
        return 0.0, 1.0
    z = normal_quantile(1 - alpha)
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


# ------------------------------------------------------------------ rank tests
def _ranks(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Average ranks (1-based) of ``x`` and the sizes of its tie groups."""
    _, inverse, counts = np.unique(x, return_inverse=True, return_counts=True)
    ends = np.cumsum(counts)
    mid = ends - 0.5 * (counts - 1)
    return mid[inverse].astype(np.float64), counts[counts > 1].astype(np.float64)


@lru_cache(maxsize=64)
def _mw_exact_counts(m: int, n: int) -> np.ndarray:
    """Number of orderings of ``m`` + ``n`` distinct values giving each U of the first sample."""
    # f[i][j] = counts over u for i values of A and j of B; f(i, j, u) = f(i-1, j, u-j) + f(i, j-1, u)
    size = m * n + 1
    prev = [np.zeros(size) for _ in range(n + 1)]
    for j in range(n + 1):
        prev[j][0] = 1.0  # i = 0
    for _ in range(1, m + 1):
        cur = [np.zeros(size) for _ in range(n + 1)]
        cur[0][0] = 1.0
        for j in range(1, n + 1):
            shifted = np.zeros(size)
            shifted[j:] = prev[j][: size - j]
            cur[j] = shifted + cur[j - 1]
        prev = cur
    return prev[n]


def mann_whitney(a: ArrayLike, b: ArrayLike) -> tuple[float, float]:
    """``(U, p)``: Mann–Whitney U of ``a`` against ``b`` and the one-sided p-value of "``a``
    tends to be larger".  Exact without ties and up to :data:`EXACT_MAX` per sample, otherwise
    the normal approximation with the tie and continuity corrections."""
    x, y = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    m, n = x.size, y.size
    ranks, ties = _ranks(np.concatenate([x, y]))
    u = float(ranks[:m].sum() - m * (m + 1) / 2)
    if ties.size == 0 and m <= EXACT_MAX and n <= EXACT_MAX:
        counts = _mw_exact_counts(m, n)
        k = int(round(u))
        return u, float(counts[k:].sum() / counts.sum())
    big_n = m + n
    var = m * n / 12.0 * ((big_n + 1) - float((ties**3 - ties).sum()) / (big_n * (big_n - 1)))
    if var <= 0:
        return u, 1.0
    z = (u - m * n / 2.0 - 0.5) / math.sqrt(var)
    return u, 1.0 - normal_cdf(z)


@lru_cache(maxsize=64)
def _wilcoxon_exact_counts(n: int) -> np.ndarray:
    """Number of sign patterns of ranks 1 … n giving each signed-rank sum W⁺."""
    size = n * (n + 1) // 2 + 1
    f = np.zeros(size)
    f[0] = 1.0
    for r in range(1, n + 1):
        g = f.copy()
        g[r:] += f[: size - r]
        f = g
    return f


def wilcoxon(d: ArrayLike) -> tuple[float, float]:
    """``(W⁺, p)``: Wilcoxon's signed-rank statistic of the paired differences ``d`` and the
    one-sided p-value of "the differences tend to be positive" (zeros dropped; exact without
    ties up to :data:`EXACT_MAX` pairs, otherwise normal with tie and continuity corrections)."""
    x = np.asarray(d, dtype=np.float64)
    x = x[x != 0]
    n = x.size
    if n == 0:
        return 0.0, 1.0
    ranks, ties = _ranks(np.abs(x))
    w = float(ranks[x > 0].sum())
    if ties.size == 0 and n <= EXACT_MAX:
        counts = _wilcoxon_exact_counts(n)
        return w, float(counts[int(round(w)) :].sum() / counts.sum())
    var = n * (n + 1) * (2 * n + 1) / 24.0 - float((ties**3 - ties).sum()) / 48.0
    if var <= 0:
        return w, 1.0
    z = (w - n * (n + 1) / 4.0 - 0.5) / math.sqrt(var)
    return w, 1.0 - normal_cdf(z)


def _cut(cdf_counts: np.ndarray | None, total: int, var: float, alpha: float) -> int:
    """How many of the ``total`` ordered pairwise statistics lie below the distribution-free
    lower bound: the largest ``c`` with P(statistic ≤ c − 1) ≤ α (exact counts, or the normal
    approximation with the continuity correction)."""
    if cdf_counts is not None:
        cdf = np.cumsum(cdf_counts) / cdf_counts.sum()
        return int(np.searchsorted(cdf, alpha * (1 + 1e-12), side="right"))
    if var <= 0:
        return 0
    return max(0, math.floor(total / 2 + 0.5 - normal_quantile(1 - alpha) * math.sqrt(var)))


def hodges_lehmann(a: ArrayLike, b: ArrayLike | None = None, alpha: float = ALPHA) -> tuple[float, float, float]:
    """``(shift, low, high)``: the Hodges–Lehmann estimate of the shift A − B (the median of the
    pairwise differences; with ``b=None``, of the paired differences ``a``: the median of their
    Walsh averages) and its distribution-free (1 − 2α) interval, the one that inverts the
    one-sided Mann–Whitney / Wilcoxon tests (Hollander & Wolfe, Nonparametric Statistical
    Methods, §3.2 and §4.3)."""
    x = np.asarray(a, dtype=np.float64)
    if b is None:
        i, j = np.triu_indices(x.size)
        stats_ = np.sort((x[i] + x[j]) / 2.0)
        n = x.size
        _, ties = _ranks(np.abs(x[x != 0])) if (x != 0).any() else (None, np.zeros(0))
        exact = _wilcoxon_exact_counts(n) if ties.size == 0 and n <= EXACT_MAX and (x != 0).all() else None
        var = n * (n + 1) * (2 * n + 1) / 24.0 - float((ties**3 - ties).sum()) / 48.0
    else:
        y = np.asarray(b, dtype=np.float64)
        stats_ = np.sort((x[:, None] - y[None, :]).ravel())
        m, n = x.size, y.size
        _, ties = _ranks(np.concatenate([x, y]))
        exact = _mw_exact_counts(m, n) if ties.size == 0 and m <= EXACT_MAX and n <= EXACT_MAX else None
        big = m + n
        var = m * n / 12.0 * ((big + 1) - float((ties**3 - ties).sum()) / (big * (big - 1)))
    total = stats_.size
    c = _cut(exact, total, var, alpha)
    lo = float(stats_[c - 1]) if c >= 1 else -math.inf
    hi = float(stats_[total - c]) if c >= 1 else math.inf
    return float(np.median(stats_)), lo, hi


# ------------------------------------------------------------------ helpers
def _array(values: ArrayLike, what: str, *, min_size: int = 1, allow_inf: bool = False) -> np.ndarray:
    x = np.asarray(values, dtype=np.float64).ravel()
    if x.size < min_size:
        raise ConfigError(f"{what}: {x.size} values given, at least {min_size} needed")
    if np.isnan(x).any() or (not allow_inf and np.isinf(x).any()):
        raise ConfigError(f"{what}: values must be finite numbers, got {x.tolist()[:8]}")
    return x


def _to_log(x: np.ndarray, what: str) -> np.ndarray:
    if (x <= 0).any():
        raise ConfigError(f"{what}: scale='log' needs values > 0, got {x.min()!r}")
    return np.log(x)


def _check_alpha(alpha: float) -> None:
    if not 0.0 < alpha < 0.5:
        raise ConfigError(f"alpha = {alpha!r} must lie in (0, 0.5)")


def _seeds_needed(delta: float, var_sum: float, alpha: float, inflate: float = 1.0) -> int | None:
    """Sample size giving power :data:`POWER` to a one-sided level-α test for an effect
    ``delta`` (> 0) when the variance of the estimate times n is ``var_sum``."""
    if delta <= 0 or var_sum <= 0:
        return None
    z = normal_quantile(1 - alpha) + normal_quantile(POWER)
    return max(2, math.ceil(inflate * z * z * var_sum / (delta * delta)))


def _power_note(n: int | None, delta: float, unit: str, what: str = "Δ") -> str:
    if n is None:
        if delta <= 0:
            return (
                f"the measured effect points the other way ({what} = {fmt(delta)}): "
                f"more {unit} would not be expected to show the claim"
            )
        return "no spread measured: the power cannot be estimated"
    return (
        f"≈ {n} {unit} would detect {what} = {fmt(delta)} at {POWER:.0%} power, {_alpha(ALPHA)} "
        "(normal approximation from the measured spread)"
    )


def _expanded_alpha(alpha: float, n: int) -> float:
    """Hesterberg's expanded-percentile level: Φ(√(n/(n−1)) · t_{α, n−1})."""
    if n < 2:
        return alpha
    return normal_cdf(math.sqrt(n / (n - 1)) * t_quantile(alpha, n - 1))


def _welch(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """Difference of means, its standard error and Welch–Satterthwaite degrees of freedom."""
    vx = float(x.var(ddof=1)) / x.size if x.size > 1 else 0.0
    vy = float(y.var(ddof=1)) / y.size if y.size > 1 else 0.0
    se2 = vx + vy
    diff = float(x.mean() - y.mean())
    if se2 <= 0:
        return diff, 0.0, math.inf
    dfs = [(v * v / (s.size - 1)) for v, s in ((vx, x), (vy, y)) if s.size > 1]
    df = se2 * se2 / sum(dfs) if sum(dfs) > 0 else math.inf
    return diff, math.sqrt(se2), df


def _one_sample(x: np.ndarray) -> tuple[float, float, float]:
    """Mean, standard error and degrees of freedom of one sample (a single value: exact)."""
    if x.size < 2:
        return float(x.mean()), 0.0, math.inf
    return float(x.mean()), float(x.std(ddof=1)) / math.sqrt(x.size), float(x.size - 1)


def _t_interval(centre: float, se: float, df: float, alpha: float) -> tuple[float, float]:
    if se == 0:
        return centre, centre
    h = t_quantile(1 - alpha, df) * se
    return centre - h, centre + h


# ------------------------------------------------------------------ the tests
def direction(
    a: ArrayLike,
    b: ArrayLike,
    *,
    higher_is_better: bool = True,
    paired: bool = False,
    alpha: float = ALPHA,
    negligible: float | None = None,
    method: Literal["rank", "bootstrap"] = "rank",
    seed: int = 0,
    resamples: int = N_BOOT,
    unit: str = "seeds",
) -> Verdict:
    """The claim "A is better than B", one-sided at level ``alpha``.

    Agrees when A > B is shown (lower is better with ``higher_is_better=False``); disagrees
    when B > A is shown by the reverse one-sided test, or — with ``negligible`` — when the
    (1 − 2α) interval of the difference of means lies inside ±negligible (the effect shown
    absent); otherwise inconclusive, with the number of ``unit`` per arm that would detect the
    measured difference.  ``method="rank"``: Mann–Whitney U (Wilcoxon signed-rank when
    ``paired``); values may be ``inf`` (never reached: later than every finite time).
    ``method="bootstrap"``: expanded percentile bootstrap of the difference of means.
    """
    _check_alpha(alpha)
    if method not in ("rank", "bootstrap"):
        raise ConfigError(f"direction: method {method!r} is not 'rank' or 'bootstrap'")
    x = _array(a, "direction: A", allow_inf=method == "rank")
    y = _array(b, "direction: B", allow_inf=method == "rank")
    if paired and x.size != y.size:
        raise ConfigError(f"direction: paired samples differ in size ({x.size} vs {y.size})")
    sign = 1.0 if higher_is_better else -1.0
    better = "higher" if higher_is_better else "lower"
    n_text = f"{x.size} pairs" if paired else f"{x.size} vs {y.size} {unit}"
    finite = bool(np.isfinite(x).all() and np.isfinite(y).all())
    # the estimate: difference of means with its (1 − 2α) interval; medians when some are ∞
    if finite:
        if paired:
            diff, se, df = _one_sample(x - y)
        else:
            diff, se, df = _welch(x, y)
        lo, hi = _t_interval(diff, se, df, alpha)
    else:
        diff, se, df, lo, hi = math.nan, math.nan, math.nan, math.nan, math.nan

    if method == "rank":
        if paired:
            d = sign * (x - y)
            _, p_better = wilcoxon(d)
            _, p_worse = wilcoxon(-d)
            test = f"one-sided Wilcoxon signed-rank ({better} is better), {_alpha(alpha)}"
        else:
            _, p_better = mann_whitney(sign * x, sign * y)
            _, p_worse = mann_whitney(sign * y, sign * x)
            test = f"one-sided Mann–Whitney U ({better} is better), {_alpha(alpha)}"
        shown_better, shown_worse = p_better < alpha, p_worse < alpha
        stat = f"; one-sided {_p(p_better)}"
    else:
        rng = np.random.default_rng(seed)
        if paired:
            d = x - y
            boots = d[rng.integers(0, d.size, (resamples, d.size))].mean(axis=1)
            n_eff = d.size
        else:
            boots = x[rng.integers(0, x.size, (resamples, x.size))].mean(axis=1) - y[
                rng.integers(0, y.size, (resamples, y.size))
            ].mean(axis=1)
            n_eff = min(x.size, y.size)
        a_exp = _expanded_alpha(alpha, n_eff)
        lo, hi = (float(v) for v in np.quantile(boots, [a_exp, 1 - a_exp]))
        # Δ = A − B: A better is Δ > 0 when higher is better, Δ < 0 when lower is better
        shown_better = lo > 0 if higher_is_better else hi < 0
        shown_worse = hi < 0 if higher_is_better else lo > 0
        test = (
            f"one-sided bootstrap of the {'paired ' if paired else ''}difference of means "
            f"({better} is better; expanded percentile, {resamples} resamples), {_alpha(alpha)}"
        )
        stat = ""
    if finite and method == "rank":
        shift = hodges_lehmann(x - y) if paired else hodges_lehmann(x, y)
        estimate = (
            f"A {fmt(float(x.mean()))} vs B {fmt(float(y.mean()))} (means); Hodges–Lehmann shift A − B = "
            f"{_ci(*shift)} ({_level(alpha)} interval, the rank test's){stat}"
        )
    elif finite:
        estimate = (
            f"A {fmt(float(x.mean()))} vs B {fmt(float(y.mean()))} (means); "
            f"Δ = A − B = {_ci(diff, lo, hi)} ({_level(alpha)} interval){stat}"
        )
    else:
        estimate = f"A {fmt(float(np.median(x)))} vs B {fmt(float(np.median(y)))} (medians; ∞ = never){stat}"
    margin = f"negligible |Δ| < {fmt(negligible)}" if negligible is not None else ""

    if shown_better:
        return Verdict("agrees", test, n_text, margin, estimate)
    if shown_worse:
        return Verdict("disagrees", test, n_text, margin, estimate, "the opposite direction is shown")
    if negligible is not None and finite and -negligible < lo and hi < negligible:
        return Verdict(
            "disagrees", test + f"; TOST within ±{fmt(negligible)}", n_text, margin, estimate,
            f"the difference of means is shown negligible (its {_level(alpha)} Welch interval "
            f"{_ci(diff, lo, hi)} lies within ±{fmt(negligible)})",
        )  # fmt: skip
    if finite:
        delta = sign * diff
        if paired:
            var = float((x - y).var(ddof=1)) if x.size > 1 else 0.0
            need = _seeds_needed(delta, var, alpha, math.pi / 3 if method == "rank" else 1.0)
            note = _power_note(need, delta, "pairs")
        else:
            var = (float(x.var(ddof=1)) if x.size > 1 else 0.0) + (float(y.var(ddof=1)) if y.size > 1 else 0.0)
            need = _seeds_needed(delta, var, alpha, math.pi / 3 if method == "rank" else 1.0)
            note = _power_note(need, delta, f"{unit} per arm")
    else:
        note = "some runs never got there (∞): no power estimate from the spread"
    return Verdict("inconclusive", test, n_text, margin, estimate, note)


def _margin_text(margin: float, scale: str, of: str = "") -> str:
    """How a row states its margin: multiplicative on the log scale, ± on the linear one."""
    if scale == "log":
        return f"within ×/÷ {fmt(math.exp(margin))}{of}" + ("" if of else f" (±{fmt(margin)} on the log scale)")
    return f"±{fmt(margin)}{of}"


def _tost(
    diff: float, se: float, df: float, margin: float, alpha: float, scale: str, test: str, n_text: str, label: str,
    unit: str, n_per: int,
) -> Verdict:  # fmt: skip
    lo, hi = _t_interval(diff, se, df, alpha)
    margin_text = _margin_text(margin, scale)
    if scale == "log":
        estimate = f"{label} = {_ci(math.exp(diff), math.exp(lo), math.exp(hi))} ({_level(alpha)} interval, log scale)"
    else:
        estimate = f"{label} = {_ci(diff, lo, hi)} ({_level(alpha)} interval)"
    if -margin < lo and hi < margin:
        return Verdict("agrees", test, n_text, margin_text, estimate)
    if lo >= margin or hi <= -margin:
        return Verdict("disagrees", test, n_text, margin_text, estimate, "the difference is shown to exceed the margin")
    if abs(diff) < margin and se > 0:
        # seeds for the interval of the measured spread to fit in the band around the estimate
        var_n = se * se * n_per  # the variance of one observation (per arm)
        need = _seeds_needed(margin - abs(diff), var_n, alpha)
        note = _power_note(need, margin - abs(diff), unit, "margin − |Δ|")
    else:
        note = "the estimate lies outside the margin but its interval reaches inside: more runs could show either"
    return Verdict("inconclusive", test, n_text, margin_text, estimate, note)


def equivalence(
    values: ArrayLike,
    target: float,
    margin: float,
    *,
    scale: Literal["linear", "log"] = "linear",
    alpha: float = ALPHA,
    unit: str = "seeds",
) -> Verdict:
    """The claim "our value ≈ target": two one-sided t tests of the mean against ``target`` ± ``margin``.

    Agrees when the (1 − 2α) interval of mean − target lies inside the band, disagrees when it
    lies wholly outside it, inconclusive otherwise.  ``scale="log"`` compares the mean of
    log(values) with log(target) (the margin is multiplicative: 0.1 means within ×/÷ e^0.1).
    A single value is compared as exact (no spread).
    """
    _check_alpha(alpha)
    _check_margin(margin)
    x = _array(values, "equivalence: values")
    t = float(target)
    if scale == "log":
        x = _to_log(x, "equivalence: values")
        if t <= 0:
            raise ConfigError(f"equivalence: scale='log' needs target > 0, got {target!r}")
        t = math.log(t)
    elif scale != "linear":
        raise ConfigError(f"equivalence: scale {scale!r} is not 'linear' or 'log'")
    mean, se, df = _one_sample(x)
    test = f"TOST (two one-sided t tests) against the target {float(target):.4g}, {_alpha(alpha)}"
    label = "ours / target" if scale == "log" else "ours − target"
    return _tost(mean - t, se, df, margin, alpha, scale, test, f"{x.size} {unit}", label, unit, x.size)


def similar(
    a: ArrayLike,
    b: ArrayLike,
    margin: float,
    *,
    paired: bool = False,
    scale: Literal["linear", "log"] = "linear",
    alpha: float = ALPHA,
    unit: str = "seeds",
) -> Verdict:
    """The claim "A and B are similar": TOST of the difference of means (Welch, or paired) against
    ±``margin``; on the log scale the ratio of geometric means within ×/÷ e^margin."""
    _check_alpha(alpha)
    _check_margin(margin)
    x, y = _array(a, "similar: A"), _array(b, "similar: B")
    if scale == "log":
        x, y = _to_log(x, "similar: A"), _to_log(y, "similar: B")
    elif scale != "linear":
        raise ConfigError(f"similar: scale {scale!r} is not 'linear' or 'log'")
    if paired:
        if x.size != y.size:
            raise ConfigError(f"similar: paired samples differ in size ({x.size} vs {y.size})")
        diff, se, df = _one_sample(x - y)
        n_text = f"{x.size} pairs"
    else:
        diff, se, df = _welch(x, y)
        n_text = f"{x.size} vs {y.size} {unit}"
    test = f"TOST (two one-sided {'paired ' if paired else 'Welch '}t tests), {_alpha(alpha)}"
    label = "A / B" if scale == "log" else "A − B"
    return _tost(diff, se, df, margin, alpha, scale, test, n_text, label, f"{unit} per arm", min(x.size, y.size))


def _check_margin(margin: float) -> None:
    if not (margin > 0 and math.isfinite(margin)):
        raise ConfigError(f"margin = {margin!r} must be a positive finite number")


def single_run(
    paper_value: float,
    runs: ArrayLike,
    margin: float,
    *,
    scale: Literal["linear", "log"] = "linear",
    alpha: float = ALPHA,
    unit: str = "runs",
) -> Verdict:
    """The paper reports ONE run: where does it fall in the spread of our single runs?

    The (1 − α) prediction interval for one new run is mean ± t_{1−α/2, n−1} · s · √(1 + 1/n)
    (log scale for ratios).  Agrees when the whole prediction interval lies within ±``margin``
    of the paper's value (our runs are all practically the paper's); disagrees when the paper's
    value lies outside the prediction interval (a run like the paper's is not what we get);
    inconclusive otherwise (the paper's run is one of ours, but ours spread wider than the
    margin).
    """
    _check_alpha(alpha)
    _check_margin(margin)
    x = _array(runs, "single_run: runs", min_size=2)
    p = float(paper_value)
    if scale == "log":
        x = _to_log(x, "single_run: runs")
        if p <= 0:
            raise ConfigError(f"single_run: scale='log' needs paper_value > 0, got {paper_value!r}")
        p = math.log(p)
    elif scale != "linear":
        raise ConfigError(f"single_run: scale {scale!r} is not 'linear' or 'log'")
    m, s = float(x.mean()), float(x.std(ddof=1))
    h = t_quantile(1 - alpha / 2, x.size - 1) * s * math.sqrt(1 + 1 / x.size)
    lo, hi = m - h, m + h
    back = math.exp if scale == "log" else (lambda v: v)
    level = f"{100 * (1 - alpha):g} %"
    test = f"the paper's single run against a {level} prediction interval of one of our runs"
    estimate = (
        f"our runs {fmt(back(m))}, one new run in [{fmt(back(lo))}, {fmt(back(hi))}]; paper {fmt(float(paper_value))}"
    )
    margin_text = _margin_text(margin, scale, of=" of the paper")
    n_text = f"{x.size} {unit}"
    if p - margin < lo and hi < p + margin:
        return Verdict("agrees", test, n_text, margin_text, estimate)
    if p < lo or p > hi:
        return Verdict(
            "disagrees", test, n_text, margin_text, estimate, "the paper's run lies outside the spread of ours"
        )
    spread = normal_quantile(1 - alpha / 2) * s  # the prediction interval's half-width with many runs
    more = (
        "more runs cannot narrow it (single runs vary by ±" + fmt(spread) + (" on the log scale)" if scale == "log"
                                                                              else ")")
        if spread >= margin else "more runs may narrow it"
    )  # fmt: skip
    return Verdict(
        "inconclusive", test, n_text, margin_text, estimate,
        f"the paper's run is within the spread of ours, but our runs spread wider than the margin; {more}",
    )  # fmt: skip


def trend(
    xs: ArrayLike,
    ys: ArrayLike,
    *,
    claim: Literal["falls", "rises"],
    negligible: float | None = None,
    kind: Literal["slope", "first_last"] = "slope",
    alpha: float = ALPHA,
    seed: int = 0,
    resamples: int = N_BOOT,
    unit: str = "runs",
) -> Verdict:
    """The claim "falls" / "rises": the mean over runs of each run's least-squares slope of ``ys``
    (runs × points) against ``xs`` — or of its last-minus-first difference with
    ``kind="first_last"`` — with an expanded-percentile bootstrap interval over runs (a single
    run: the slope's t interval from its residuals, df = points − 2).

    Agrees when the (1 − 2α) interval excludes 0 on the claimed side; disagrees when it lies
    wholly on the other side, or inside ±``negligible``; otherwise inconclusive.
    """
    _check_alpha(alpha)
    if claim not in ("falls", "rises"):
        raise ConfigError(f"trend: claim {claim!r} is not 'falls' or 'rises'")
    x = _array(xs, "trend: xs", min_size=2)
    y = np.asarray(ys, dtype=np.float64)
    if y.ndim == 1:
        y = y[None, :]
    if y.ndim != 2 or y.shape[1] != x.size:
        raise ConfigError(f"trend: ys has shape {np.shape(ys)}, expected (runs, {x.size})")
    if not np.isfinite(y).all():
        raise ConfigError("trend: ys must be finite numbers")
    runs = y.shape[0]
    if kind == "slope":
        xc = x - x.mean()
        sxx = float((xc * xc).sum())
        if sxx == 0:
            raise ConfigError("trend: xs are all equal")
        per_run = (y - y.mean(axis=1, keepdims=True)) @ xc / sxx
        what = "mean slope"
    elif kind == "first_last":
        per_run = y[:, -1] - y[:, 0]
        what = "mean last − first"
    else:
        raise ConfigError(f"trend: kind {kind!r} is not 'slope' or 'first_last'")
    est = float(per_run.mean())
    if runs >= 2:
        rng = np.random.default_rng(seed)
        boots = per_run[rng.integers(0, runs, (resamples, runs))].mean(axis=1)
        a_exp = _expanded_alpha(alpha, runs)
        lo, hi = (float(v) for v in np.quantile(boots, [a_exp, 1 - a_exp]))
        how = f"expanded percentile bootstrap over runs, {resamples} resamples"
    elif kind == "slope" and x.size > 2:
        resid = y[0] - y[0].mean() - est * (x - x.mean())
        se = math.sqrt(float((resid * resid).sum()) / (x.size - 2) / sxx)
        lo, hi = _t_interval(est, se, x.size - 2, alpha)
        how = f"t interval from the residuals, df = {x.size - 2}"
    else:
        raise ConfigError(f"trend: {kind} from a single run of {x.size} points has no interval")
    test = f"{what} ({claim}), {_level(alpha)} interval ({how}), one-sided {_alpha(alpha)}"
    estimate = f"{what} = {_ci(est, lo, hi)}"
    margin = f"negligible |·| < {fmt(negligible)}" if negligible is not None else ""
    n_text = f"{runs} {unit} × {x.size} points"
    on_side = hi < 0 if claim == "falls" else lo > 0
    other_side = lo > 0 if claim == "falls" else hi < 0
    if on_side:
        return Verdict("agrees", test, n_text, margin, estimate)
    if other_side:
        return Verdict("disagrees", test, n_text, margin, estimate, "the opposite trend is shown")
    if negligible is not None and -negligible < lo and hi < negligible:
        return Verdict(
            "disagrees", test, n_text, margin, estimate, f"the trend is shown negligible (within ±{fmt(negligible)})"
        )
    signed = -est if claim == "falls" else est
    if runs >= 2:
        need = _seeds_needed(signed, float(per_run.var(ddof=1)), alpha)
        note = _power_note(need, signed, unit, "the trend")
    else:
        note = "a single run: more runs would give an interval over runs"
    return Verdict("inconclusive", test, n_text, margin, estimate, note)


def proportion(
    k: int, n: int, threshold: float, *, at_most: bool = False, alpha: float = ALPHA, unit: str = "runs"
) -> Verdict:
    """A rate as a proportion with Wilson's score interval at level 1 − 2α: the claim
    "rate ≥ threshold" (``at_most``: "rate ≤ threshold").

    Agrees when the bound on the claimed side clears the threshold (lower bound above it;
    upper bound below it with ``at_most``), disagrees when the other bound lies on the wrong
    side of it; otherwise inconclusive, with the number of runs that would be needed.
    """
    _check_alpha(alpha)
    if not (isinstance(n, int | np.integer) and isinstance(k, int | np.integer)) or n < 1 or not 0 <= k <= n:
        raise ConfigError(f"proportion: k = {k!r} of n = {n!r} is not a count 0 ≤ k ≤ n, n ≥ 1")
    if not 0.0 <= threshold <= 1.0:
        raise ConfigError(f"proportion: threshold {threshold!r} is not in [0, 1]")
    lo, hi = wilson(int(k), int(n), alpha)
    rate = k / n
    claim = (
        "rate > 0 (shown by any run)"
        if threshold == 0 and not at_most
        else (f"rate {'≤' if at_most else '≥'} {fmt(threshold)}")
    )
    test = f"Wilson score interval ({_level(alpha)}), one-sided {_alpha(alpha)}: {claim}"
    estimate = f"{k}/{n} = {fmt(rate)} [{fmt(lo)}, {fmt(hi)}]"
    margin = f"threshold {fmt(threshold)}"
    n_text = f"{n} {unit}"
    if (hi < threshold) if at_most else (lo > threshold):
        return Verdict("agrees", test, n_text, margin, estimate)
    if (lo > threshold) if at_most else (hi < threshold):
        return Verdict(
            "disagrees", test, n_text, margin, estimate, "the rate is shown on the other side of the threshold"
        )
    delta = (threshold - rate) if at_most else (rate - threshold)
    if delta > 0:
        za, zb = normal_quantile(1 - alpha), normal_quantile(POWER)
        need = math.ceil(
            ((za * math.sqrt(threshold * (1 - threshold)) + zb * math.sqrt(rate * (1 - rate))) / delta) ** 2
        )
        note = (
            f"≈ {max(need, n + 1)} {unit} would show a rate of {fmt(rate)} against {fmt(threshold)} "
            f"at {POWER:.0%} power"
        )
    else:
        note = (
            f"the measured rate {fmt(rate)} is on the other side of {fmt(threshold)}: "
            f"more {unit} would not be expected to show the claim"
        )
    return Verdict("inconclusive", test, n_text, margin, estimate, note)


def check(passed: bool, test: str, n: str = "", estimate: str = "") -> Verdict:
    """A pass/fail check without a statistical test — for ``kind="sanity"`` rows."""
    return Verdict("agrees" if passed else "disagrees", test, n, "", estimate)


def inconclusive(test: str, n: str = "", margin: str = "", estimate: str = "", note: str = "") -> Verdict:
    """A row whose test could not be decided at this budget (say why in ``note``)."""
    return Verdict("inconclusive", test, n, margin, estimate, note)


def all_of(parts: dict[str, Verdict]) -> Verdict:
    """One verdict for a claim made for several cases (worlds, arms, …): agrees when every
    case agrees, disagrees when any case disagrees, inconclusive otherwise.  The fields list
    the cases ("two_arm: …; ten_arm: …"); the test is the first case's (they share one)."""
    if not parts:
        raise ConfigError("all_of: no verdicts given")
    outcomes = [v.outcome for v in parts.values()]
    outcome: Outcome = (
        "disagrees" if "disagrees" in outcomes else "agrees" if all(o == "agrees" for o in outcomes) else "inconclusive"
    )
    first = next(iter(parts.values()))

    def join(field: str) -> str:
        values = {k: getattr(v, field) for k, v in parts.items()}
        if len(set(values.values())) == 1:
            return next(iter(values.values()))
        return "; ".join(f"{k}: {x}" for k, x in values.items() if x)

    notes = "; ".join(f"{k}: {v.note}" for k, v in parts.items() if v.note)
    test = first.test if len({v.test for v in parts.values()}) == 1 else join("test")
    return Verdict(outcome, f"{test} (each case)", join("n"), join("margin"), join("estimate"), notes)
