"""Statistics for benchmark reports: intervals, tests, effect sizes, censored medians.

Conventions: lower is better for every metric compared here (time, length, checks).
A failed run has no solution, so its time-to-solution and length are *censored*: they
are treated as +inf (worse than any solved run), never dropped. Ranks handle that
directly (Mann–Whitney U, A12, order-statistic medians).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps

__all__ = [
    "Comparison",
    "a12",
    "compare_all",
    "holm",
    "median_ci",
    "wilson_interval",
]

#: Default confidence level of every interval in the reports.
CONFIDENCE = 0.95
#: Family-wise error rate for the pairwise tests (Holm step-down).
ALPHA = 0.05


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (Wilson 1927).

    Returns ``(nan, nan)`` for ``n == 0``.
    """
    if n == 0:
        return math.nan, math.nan
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, n], got {successes} of {n}")
    z = float(sps.norm.ppf(0.5 + confidence / 2))
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def holm(pvalues: Sequence[float]) -> np.ndarray:
    """Holm–Bonferroni adjusted p-values (step-down, monotone, capped at 1)."""
    p = np.asarray(pvalues, dtype=float)
    m = p.size
    if m == 0:
        return p
    order = np.argsort(p, kind="stable")
    adjusted = np.empty(m)
    running = 0.0
    for rank, idx in enumerate(order):
        running = max(running, (m - rank) * p[idx])
        adjusted[idx] = min(1.0, running)
    return adjusted


def a12(x: Sequence[float], y: Sequence[float]) -> float:
    """Vargha–Delaney A12 = P(X > Y) + 0.5 P(X = Y) (0.5: no effect).

    For lower-is-better metrics, A12 < 0.5 means X tends to be better than Y.
    """
    xa = np.asarray(x, dtype=float)
    ya = np.asarray(y, dtype=float)
    if xa.size == 0 or ya.size == 0:
        return math.nan
    ranks = sps.rankdata(np.concatenate([xa, ya]))
    r1 = ranks[: xa.size].sum()
    m, n = xa.size, ya.size
    return float((r1 / m - (m + 1) / 2) / n)


def median_ci(x: Sequence[float], confidence: float = CONFIDENCE) -> tuple[float, float, float]:
    """Median with a distribution-free order-statistic interval (binomial ranks).

    Values may be +inf (censored failures): the median (or a bound) is then inf when
    that many runs failed. Returns ``(median, low, high)``; ``nan`` when empty.
    """
    a = np.sort(np.asarray(x, dtype=float))
    n = a.size
    if n == 0:
        return math.nan, math.nan, math.nan
    med = float(np.median(a))  # inf when a middle value is a censored failure
    # smallest symmetric rank window [l, u] (1-based) with coverage >= confidence
    lo_rank, hi_rank = 1, n
    for k in range(n // 2, -1, -1):
        lo, hi = k + 1, n - k  # ranks
        if lo > hi:
            continue
        coverage = sps.binom.cdf(hi - 1, n, 0.5) - sps.binom.cdf(lo - 1, n, 0.5)
        if coverage >= confidence:
            lo_rank, hi_rank = lo, hi
            break
    return med, float(a[lo_rank - 1]), float(a[hi_rank - 1])


@dataclass(frozen=True)
class Comparison:
    """One pairwise comparison of planner ``a`` against ``b`` on a lower-is-better metric."""

    a: str
    b: str
    n_a: int
    n_b: int
    p_value: float
    p_holm: float
    a12: float

    @property
    def verdict(self) -> str:
        """``better`` / ``worse`` (a vs b, Holm-significant) or ``no difference``."""
        if not (self.p_holm < ALPHA):
            return "no difference"
        return "better" if self.a12 < 0.5 else "worse"


def compare_all(samples: dict[str, Sequence[float]]) -> list[Comparison]:
    """Pairwise two-sided Mann–Whitney U tests with Holm correction and A12.

    ``samples`` maps planner → values (inf for censored failures). Each unordered pair
    is tested once; the returned list holds both orientations (a vs b and b vs a).
    """
    names = [k for k, v in samples.items() if len(v) > 0]
    pairs, pvals = [], []
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            x = np.asarray(samples[a], dtype=float)
            y = np.asarray(samples[b], dtype=float)
            both = np.concatenate([x, y])
            if np.all(both == both[0]):
                p = 1.0  # identical samples (e.g. all failed): no evidence either way
            else:
                # ranks only: replace inf by a finite value above every finite one
                finite = both[np.isfinite(both)]
                big = (finite.max() + 1.0) * 2 if finite.size else 1.0
                p = float(
                    sps.mannwhitneyu(
                        np.where(np.isinf(x), big, x),
                        np.where(np.isinf(y), big, y),
                        alternative="two-sided",
                    ).pvalue
                )
            pairs.append((a, b, x, y))
            pvals.append(p)
    adj = holm(pvals)
    out = []
    for (a, b, x, y), p, q in zip(pairs, pvals, adj, strict=True):
        e = a12(x, y)
        out.append(Comparison(a, b, x.size, y.size, p, float(q), e))
        out.append(Comparison(b, a, y.size, x.size, p, float(q), 1.0 - e))
    return out
