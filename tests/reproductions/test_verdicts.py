"""The verdict framework on synthetic data: each test reaches each outcome, its false-agreement
rate is close to its α in seeded simulations, and its numbers match scipy's."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fuzzyrl.errors import ConfigError
from fuzzyrl.reproductions import verdicts as v
from fuzzyrl.reproductions.base import Comparison

ALPHA = 0.05


def _rates(outcomes: list[str]) -> dict[str, float]:
    return {o: outcomes.count(o) / len(outcomes) for o in v.OUTCOMES}


# ------------------------------------------------------------------ distributions against scipy
def test_quantiles_and_cdfs_match_scipy() -> None:
    stats = pytest.importorskip("scipy.stats")
    for p in (1e-6, 0.001, 0.05, 0.3, 0.5, 0.8, 0.95, 0.975, 0.999999):
        assert v.normal_quantile(p) == pytest.approx(stats.norm.ppf(p), abs=1e-9)
        for df in (0.5, 1, 2, 3.3, 7, 29, 31, 250, math.inf):
            assert v.t_quantile(p, df) == pytest.approx(stats.t.ppf(p, df), rel=1e-7, abs=1e-9)
    for df in (1, 4.5, 60):
        for t in (-40.0, -2.0, -1e-7, 0.0, 0.3, 2.5, 1e4):
            assert v.t_cdf(t, df) == pytest.approx(stats.t.cdf(t, df), abs=1e-10)
    for k, n in ((0, 10), (3, 10), (11, 30), (30, 30), (85, 120)):
        ci = stats.binomtest(k, n).proportion_ci(confidence_level=0.9, method="wilson")
        assert v.wilson(k, n, 0.05) == pytest.approx((ci.low, ci.high), abs=1e-9)


def test_rank_tests_match_scipy_exact_and_with_ties() -> None:
    stats = pytest.importorskip("scipy.stats")
    rng = np.random.default_rng(3)
    for m, n in ((4, 6), (10, 10), (25, 12), (40, 30)):
        a, b = rng.normal(0.4, 1, m), rng.normal(0, 1, n)
        method = "exact" if max(m, n) <= v.EXACT_MAX else "asymptotic"
        ref = stats.mannwhitneyu(a, b, alternative="greater", method=method)
        u, p = v.mann_whitney(a, b)
        assert u == ref.statistic and p == pytest.approx(ref.pvalue, rel=1e-9)
        a, b = np.round(a), np.round(b)  # ties: normal approximation with the tie correction
        ref = stats.mannwhitneyu(a, b, alternative="greater", method="asymptotic")
        assert v.mann_whitney(a, b)[1] == pytest.approx(ref.pvalue, rel=1e-9)
    for n in (6, 15, 25):
        d = rng.normal(0.3, 1, n)
        ref = stats.wilcoxon(d, alternative="greater", method="exact")
        assert v.wilcoxon(d)[1] == pytest.approx(ref.pvalue, rel=1e-9)
        d = np.round(2 * d)
        ref = stats.wilcoxon(d, alternative="greater", method="approx", correction=True)
        assert v.wilcoxon(d)[1] == pytest.approx(ref.pvalue, rel=1e-9)


# ------------------------------------------------------------------ each outcome reachable
@pytest.mark.parametrize("paired", [False, True])
@pytest.mark.parametrize("method", ["rank", "bootstrap"])
def test_direction_reaches_every_outcome(method: str, paired: bool) -> None:
    rng = np.random.default_rng(0)
    base = rng.normal(0, 1, 20)
    kw = {"method": method, "paired": paired}
    assert v.direction(base + 2, base + rng.normal(0, 0.1, 20), **kw).outcome == "agrees"
    worse = v.direction(base - 2, base + rng.normal(0, 0.1, 20), **kw)
    assert worse.outcome == "disagrees" and "opposite" in worse.note
    small = v.direction(base[:5], base[:5] + rng.normal(0, 1.0, 5) - 0.3, **kw)
    assert small.outcome == "inconclusive"
    # an effect shown absent within a negligible margin
    same = v.direction(base, base + rng.normal(0, 0.01, 20), negligible=0.5, **kw)
    assert same.outcome == "disagrees" and "negligible" in same.note
    # lower is better: the same numbers, the opposite verdict
    assert v.direction(base - 2, base + rng.normal(0, 0.1, 20), higher_is_better=False, **kw).outcome == "agrees"


def test_direction_rank_takes_never_as_later_than_every_time() -> None:
    fast = [10.0, 12.0, 9.0, 11.0, 10.0, 13.0, 8.0]
    slow = [30.0, math.inf, 25.0, math.inf, 28.0, 40.0, math.inf]
    verdict = v.direction(fast, slow, higher_is_better=False)
    assert verdict.outcome == "agrees" and "medians" in verdict.estimate
    with pytest.raises(ConfigError, match="finite"):
        v.direction(fast, slow, method="bootstrap")


def test_inconclusive_direction_names_the_seeds_needed_and_that_many_have_the_power() -> None:
    rng = np.random.default_rng(5)
    a, b = rng.normal(0.5, 1, 8), rng.normal(0, 1, 8)
    verdict = v.direction(a, b)
    assert verdict.outcome == "inconclusive" and "seeds per arm would detect" in verdict.note
    # the formula at the true spread and effect (Δ = 0.5, σ = 1): about 80 % power in simulation
    need = v._seeds_needed(0.5, 2.0, ALPHA, math.pi / 3)
    assert need is not None and 45 <= need <= 60
    sim = np.random.default_rng(6)
    hits = [v.direction(sim.normal(0.5, 1, need), sim.normal(0, 1, need)).outcome == "agrees" for _ in range(300)]
    assert 0.72 <= float(np.mean(hits)) <= 0.88
    # an effect measured the other way: no seed count, and the note says so
    other = v.direction(b, a + 0.1, method="bootstrap")
    assert other.outcome == "inconclusive" and "other way" in other.note


@pytest.mark.parametrize("scale", ["linear", "log"])
def test_equivalence_and_similar_reach_every_outcome(scale: str) -> None:
    rng = np.random.default_rng(1)
    noise = rng.normal(0, 0.02, 30)
    target = 2.0
    vals = (lambda c: target * np.exp(c + noise)) if scale == "log" else (lambda c: target + c + noise)
    assert v.equivalence(vals(0.0), target, 0.1, scale=scale).outcome == "agrees"
    assert v.equivalence(vals(0.5), target, 0.1, scale=scale).outcome == "disagrees"
    wide = v.equivalence(vals(0.0)[:3] + rng.normal(0, 0.2, 3), target, 0.1, scale=scale)
    assert wide.outcome == "inconclusive" and wide.note
    assert v.similar(vals(0.0), vals(0.01), 0.1, scale=scale).outcome == "agrees"
    assert v.similar(vals(0.0), vals(0.5), 0.1, scale=scale).outcome == "disagrees"
    noisy = vals(0.0)[:3] * np.exp(rng.normal(0, 0.2, 3)) if scale == "log" else vals(0.0)[:3] + rng.normal(0, 0.2, 3)
    assert v.similar(vals(0.0)[:3], noisy, 0.1, scale=scale).outcome == "inconclusive"
    paired = v.similar(vals(0.0), vals(0.0) + 0.001, 0.1, paired=True, scale=scale)
    assert paired.outcome == "agrees" and paired.n == "30 pairs"


def test_equivalence_is_not_easier_for_noisier_results() -> None:
    """A noisy mean whose interval covers the target is inconclusive, not agreeing."""
    rng = np.random.default_rng(2)
    precise = target = 1.0
    assert v.equivalence(precise + rng.normal(0, 0.01, 10), target, 0.05).outcome == "agrees"
    noisy = v.equivalence(precise + rng.normal(0, 1.0, 10), target, 0.05)
    assert noisy.outcome == "inconclusive"


def test_log_scale_intervals_of_ratios_stay_positive() -> None:
    verdict = v.equivalence([0.1, 3.0, 0.05, 2.0], 1.0, 0.1, scale="log")
    lo = float(verdict.estimate.split("[")[1].split(",")[0])
    assert lo > 0
    with pytest.raises(ConfigError, match="> 0"):
        v.equivalence([0.0, 1.0], 1.0, 0.1, scale="log")


def test_single_run_reaches_every_outcome() -> None:
    rng = np.random.default_rng(3)
    runs = 10.0 + rng.normal(0, 0.1, 20)
    assert v.single_run(10.0, runs, 1.0).outcome == "agrees"
    assert v.single_run(12.0, runs, 1.0).outcome == "disagrees"
    spread = 10.0 + rng.normal(0, 2.0, 20)
    wide = v.single_run(10.0, spread, 1.0)
    assert wide.outcome == "inconclusive" and "more runs cannot narrow it" in wide.note
    assert v.single_run(10.0, 10.0 * np.exp(rng.normal(0, 0.01, 10)), 0.1, scale="log").outcome == "agrees"


@pytest.mark.parametrize("kind", ["slope", "first_last"])
def test_trend_reaches_every_outcome(kind: str) -> None:
    rng = np.random.default_rng(4)
    xs = np.arange(8.0)
    falling = 10 - xs + rng.normal(0, 0.5, (12, 8))
    assert v.trend(xs, falling, claim="falls", kind=kind).outcome == "agrees"
    assert v.trend(xs, falling, claim="rises", kind=kind).outcome == "disagrees"
    flat = rng.normal(0, 1, (4, 8))
    assert v.trend(xs, flat, claim="falls", kind=kind).outcome == "inconclusive"
    level = 5 + rng.normal(0, 0.01, (12, 8))
    assert v.trend(xs, level, claim="rises", kind=kind, negligible=0.1).outcome == "disagrees"


def test_trend_of_a_single_mean_curve() -> None:
    xs = np.arange(20.0)
    curve = 0.1 * xs + np.random.default_rng(0).normal(0, 0.2, 20)
    verdict = v.trend(xs, curve, claim="rises")
    assert verdict.outcome == "agrees" and "residuals" in verdict.test and verdict.n == "1 runs × 20 points"


def test_proportion_reaches_every_outcome() -> None:
    assert v.proportion(27, 30, 0.5).outcome == "agrees"
    assert v.proportion(2, 30, 0.5).outcome == "disagrees"
    verdict = v.proportion(18, 30, 0.5)
    assert verdict.outcome == "inconclusive" and "would show" in verdict.note
    assert v.proportion(0, 30, 0.2, at_most=True).outcome == "agrees"
    assert v.proportion(20, 30, 0.2, at_most=True).outcome == "disagrees"
    with pytest.raises(ConfigError, match="not a count"):
        v.proportion(31, 30, 0.5)


def test_all_of_needs_every_case() -> None:
    yes, no, maybe = v.check(True, "t", "1"), v.check(False, "t", "2"), v.inconclusive("t", "3", note="why")
    assert v.all_of({"a": yes, "b": yes}).outcome == "agrees"
    assert v.all_of({"a": yes, "b": maybe}).outcome == "inconclusive"
    both = v.all_of({"a": maybe, "b": no})
    assert both.outcome == "disagrees" and both.n == "a: 3; b: 2" and both.note == "a: why"


def test_check_is_pass_or_fail() -> None:
    assert v.check(True, "identity").outcome == "agrees"
    assert v.check(False, "identity").outcome == "disagrees"


# ------------------------------------------------------------------ false-agreement rates
def test_direction_rank_false_agreement_rate_is_alpha() -> None:
    rng = np.random.default_rng(10)
    unpaired = _rates([v.direction(rng.normal(size=10), rng.normal(size=10)).outcome for _ in range(2000)])
    paired = _rates([v.direction(rng.normal(size=12), rng.normal(size=12), paired=True).outcome for _ in range(2000)])
    for r in (unpaired, paired):
        assert 0.02 <= r["agrees"] <= ALPHA + 0.02 and r["disagrees"] <= ALPHA + 0.02


def test_direction_bootstrap_false_agreement_rate_is_alpha() -> None:
    rng = np.random.default_rng(11)
    out = [
        v.direction(rng.normal(size=10), rng.normal(size=10), method="bootstrap", resamples=500, seed=i).outcome
        for i in range(800)
    ]
    assert _rates(out)["agrees"] <= ALPHA + 0.025


def test_equivalence_false_agreement_rate_at_the_margin_is_at_most_alpha() -> None:
    rng = np.random.default_rng(12)
    one = _rates([v.equivalence(rng.normal(1.0, 1, 10), 0.0, 1.0).outcome for _ in range(2000)])
    log = _rates([v.equivalence(np.exp(rng.normal(0.2, 0.3, 8)), 1.0, 0.2, scale="log").outcome for _ in range(2000)])
    two = _rates([v.similar(rng.normal(1.0, 1, 10), rng.normal(0, 1, 10), 1.0).outcome for _ in range(1000)])
    for r in (one, log, two):
        assert r["agrees"] <= ALPHA + 0.015


def test_single_run_rates() -> None:
    rng = np.random.default_rng(13)
    # the paper's run drawn from our distribution: wrongly "disagrees" about α of the time
    same = _rates([v.single_run(rng.normal(), rng.normal(size=10), 0.5).outcome for _ in range(2000)])
    assert abs(same["disagrees"] - ALPHA) <= 0.015
    # our runs a margin away from the paper's: practically never "agrees"
    away = _rates([v.single_run(0.0, rng.normal(0.5, 0.1, 10), 0.5).outcome for _ in range(2000)])
    assert away["agrees"] <= ALPHA


def test_trend_false_agreement_rate_is_alpha() -> None:
    rng = np.random.default_rng(14)
    xs = np.arange(6.0)
    slope = [v.trend(xs, rng.normal(size=(10, 6)), claim="falls", resamples=500, seed=i).outcome for i in range(800)]
    first_last = [
        v.trend(xs, rng.normal(size=(10, 6)), claim="rises", kind="first_last", resamples=500, seed=i).outcome
        for i in range(800)
    ]
    single = [v.trend(xs, rng.normal(size=6), claim="rises").outcome for _ in range(1000)]
    for out in (slope, first_last, single):
        assert _rates(out)["agrees"] <= ALPHA + 0.025


def test_proportion_false_agreement_rate_is_at_most_alpha() -> None:
    rng = np.random.default_rng(15)
    at_least = [v.proportion(int(rng.binomial(30, 0.5)), 30, 0.5).outcome for _ in range(2000)]
    at_most = [v.proportion(int(rng.binomial(40, 0.2)), 40, 0.2, at_most=True).outcome for _ in range(2000)]
    for out in (at_least, at_most):
        assert _rates(out)["agrees"] <= ALPHA + 0.015


# ------------------------------------------------------------------ rows
def test_comparison_derives_agrees_from_its_verdict_and_writes_the_fields() -> None:
    rows = {
        o: Comparison("q", 1, 2, verdict=v.Verdict(o, "a test", "3 seeds", "±1", "Δ = 1", "power")) for o in v.OUTCOMES
    }
    assert [rows[o].agrees for o in v.OUTCOMES] == [True, False, None]
    row = rows["inconclusive"].to_json()
    assert row["outcome"] == "inconclusive" and row["test"] == "a test" and row["n"] == "3 seeds"
    assert row["margin"] == "±1" and row["estimate"] == "Δ = 1" and row["note"] == "power"
    assert Comparison("q", 1, 2, None, "see", verdict=v.check(True, "t")).to_json()["note"] == "see"
    # rows built the old way keep working
    old = Comparison("q", 1, 2, False, "n", "claim")
    assert old.agrees is False and old.outcome == "disagrees" and old.to_json()["test"] == ""
    assert Comparison("q", 1, 2, None).outcome == ""
    with pytest.raises(ConfigError, match="contradicts"):
        Comparison("q", 1, 2, True, verdict=v.check(False, "t"))
    with pytest.raises(ConfigError, match="outcome"):
        v.Verdict("maybe", "", "", "", "")  # type: ignore[arg-type]


# ------------------------------------------------------------------ properties
_MIRROR = {"agrees": "disagrees", "disagrees": "agrees", "inconclusive": "inconclusive"}


def test_direction_is_antisymmetric_and_lower_is_better_mirrors_higher() -> None:
    from hypothesis import given, settings
    from hypothesis import strategies as st

    values = st.lists(st.integers(-5, 5).map(float), min_size=2, max_size=12)

    @settings(max_examples=150, deadline=None)
    @given(values, values, st.booleans())
    def check_pair(a: list[float], b: list[float], paired: bool) -> None:
        if paired:
            b = (b * 12)[: len(a)]
        forward = v.direction(a, b, paired=paired)
        assert v.direction(b, a, paired=paired).outcome == _MIRROR[forward.outcome]
        flipped = v.direction([-x for x in a], [-x for x in b], paired=paired, higher_is_better=False)
        assert flipped.outcome == forward.outcome

    check_pair()


def test_hodges_lehmann_interval_inverts_the_rank_tests() -> None:
    """Without ties the one-sided rank test shows A > B exactly when the distribution-free
    interval's lower end is above 0 (and the reverse test when its upper end is below 0)."""
    rng = np.random.default_rng(21)
    for trial in range(300):
        m, n = int(rng.integers(3, 30)), int(rng.integers(3, 30))
        shift = rng.normal(0, 0.8)
        a, b = rng.normal(shift, 1, m), rng.normal(0, 1, n)
        _, lo, hi = v.hodges_lehmann(a, b)
        assert (v.mann_whitney(a, b)[1] < ALPHA) == (lo > 0), trial
        assert (v.mann_whitney(b, a)[1] < ALPHA) == (hi < 0), trial
        d = rng.normal(shift, 1, m)
        _, lo, hi = v.hodges_lehmann(d)
        assert (v.wilcoxon(d)[1] < ALPHA) == (lo > 0), trial
    est, lo, hi = v.hodges_lehmann([1.0, 2.0, 3.0], [0.0])
    assert est == 2.0 and lo <= est <= hi
