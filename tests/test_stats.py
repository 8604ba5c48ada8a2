"""Report statistics against hand-computed cases and scipy."""

import math

import numpy as np
import pytest
from scipy import stats as sps

from uavbench.benchmark.stats import a12, compare_all, holm, median_ci, wilson_interval

Z95 = 1.959963984540054


def test_wilson_matches_the_formula_and_edge_cases():
    # hand computation for 7 of 10
    n, k = 10, 7
    p = k / n
    centre = (p + Z95**2 / (2 * n)) / (1 + Z95**2 / n)
    half = Z95 * math.sqrt(p * (1 - p) / n + Z95**2 / (4 * n * n)) / (1 + Z95**2 / n)
    lo, hi = wilson_interval(k, n)
    assert (lo, hi) == pytest.approx((centre - half, centre + half), abs=1e-12)
    assert (lo, hi) == pytest.approx((0.3968, 0.8922), abs=1e-4)
    # all or nothing: closed forms n / (n + z^2) and z^2 / (n + z^2)
    assert wilson_interval(0, 10) == pytest.approx((0.0, Z95**2 / (10 + Z95**2)), abs=1e-12)
    assert wilson_interval(10, 10) == pytest.approx((10 / (10 + Z95**2), 1.0), abs=1e-12)
    assert all(math.isnan(v) for v in wilson_interval(0, 0))
    with pytest.raises(ValueError):
        wilson_interval(11, 10)


def test_holm_by_hand():
    # sorted 0.005, 0.01, 0.03, 0.04 -> x4, x3, x2, x1 = 0.02, 0.03, 0.06, 0.04 -> monotone
    assert holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])  # monotone: never below a smaller p
    assert holm([0.01, 0.02]) == pytest.approx([0.02, 0.02])
    assert holm([]).size == 0


def test_a12_by_counting_and_by_scipy_u():
    rng = np.random.default_rng(5)
    x = rng.integers(0, 6, 23).astype(float)
    y = rng.integers(1, 7, 17).astype(float)
    gt = sum(float(a > b) + 0.5 * float(a == b) for a in x for b in y) / (x.size * y.size)
    assert a12(x, y) == pytest.approx(gt)
    u = sps.mannwhitneyu(x, y).statistic
    assert a12(x, y) == pytest.approx(u / (x.size * y.size))
    assert a12([1, 2, 3], [4, 5, 6]) == 0.0 and a12([4, 5], [1, 2]) == 1.0
    assert a12([1, 1], [1, 1]) == 0.5


def test_compare_all_matches_scipy_and_holm():
    rng = np.random.default_rng(11)
    samples = {
        "fast": rng.normal(1.0, 0.2, 30),
        "slow": rng.normal(2.0, 0.2, 30),
        "fast2": rng.normal(1.0, 0.2, 30),
    }
    comps = compare_all(samples)
    raw = {}
    for a, b in (("fast", "slow"), ("fast", "fast2"), ("slow", "fast2")):
        raw[(a, b)] = sps.mannwhitneyu(samples[a], samples[b], alternative="two-sided").pvalue
    adjusted = dict(zip(raw, holm(list(raw.values())), strict=True))
    by = {(c.a, c.b): c for c in comps}
    for (a, b), p in raw.items():
        assert by[(a, b)].p_value == pytest.approx(p)
        assert by[(a, b)].p_holm == pytest.approx(adjusted[(a, b)])
        assert by[(b, a)].a12 == pytest.approx(1 - by[(a, b)].a12)
    assert by[("fast", "slow")].verdict == "better"
    assert by[("slow", "fast")].verdict == "worse"
    assert by[("fast", "fast2")].verdict == "no difference"


def test_failures_are_censored_not_dropped():
    # b solves faster when it solves, but fails half its runs: it must not look better
    a = [1.0] * 10
    b = [0.5] * 5 + [math.inf] * 5
    by = {(c.a, c.b): c for c in compare_all({"a": a, "b": b})}
    assert by[("b", "a")].a12 == pytest.approx(0.5)  # half better, half infinitely worse
    med, lo, hi = median_ci(b)
    assert math.isinf(hi)
    assert median_ci([1.0, math.inf, math.inf])[0] == math.inf


def test_median_ci_ranks_and_coverage():
    x = np.arange(1.0, 11.0)  # n = 10: ranks (2, 9) are the smallest window with >= 95 %
    med, lo, hi = median_ci(x)
    assert (med, lo, hi) == (5.5, 2.0, 9.0)
    coverage = sps.binom.cdf(8, 10, 0.5) - sps.binom.cdf(1, 10, 0.5)
    assert coverage >= 0.95
    assert sps.binom.cdf(7, 10, 0.5) - sps.binom.cdf(2, 10, 0.5) < 0.95
    # simulated coverage of the true median (0.5 for U(0, 1)), fixed seed
    rng = np.random.default_rng(3)
    hits = 0
    trials = 2000
    for _ in range(trials):
        _, a, b = median_ci(rng.uniform(size=25))
        hits += a <= 0.5 <= b
    assert hits / trials >= 0.94
