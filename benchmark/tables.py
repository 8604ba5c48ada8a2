"""Tables of a benchmark report: summaries, pairwise comparisons, the methods paragraph.

Numbers are formatted once here (:func:`fmt_number`) for every report and index.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

from . import stats

__all__ = [
    "DETERMINISTIC_UNDER_BUDGET",
    "ENDINGS_HEADER",
    "ENDINGS_NOTE",
    "STATUS_LABELS",
    "SUMMARY_HEADER",
    "crash_messages",
    "endings_rows",
    "comparison_table",
    "fmt_number",
    "mean_sd",
    "median_iqr",
    "methods_paragraph",
    "summary_rows",
    "verified_deterministic",
]


def fmt_number(x: float, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    if math.isinf(x):
        return "∞"
    return f"{x:.{digits}g}" if abs(x) < 10**digits else f"{x:.0f}"


def mean_sd(v: np.ndarray, digits: int = 3) -> str:
    v = v[np.isfinite(v)]
    if v.size == 0:
        return "–"
    sd = float(v.std(ddof=1)) if v.size > 1 else 0.0
    return f"{fmt_number(float(v.mean()), digits)} ± {fmt_number(sd, 2)}"


def median_iqr(v: np.ndarray, digits: int = 3) -> str:
    """Median [IQR] over all runs; failures count as +inf (censored)."""
    if v.size == 0:
        return "–"
    q = np.percentile(v, [25, 50, 75]) if np.isfinite(v).all() else _inf_percentiles(v)
    return f"{fmt_number(q[1], digits)} [{fmt_number(q[0], digits)}–{fmt_number(q[2], digits)}]"


def _inf_percentiles(v: np.ndarray) -> list[float]:
    s = np.sort(v)
    return [float(s[min(len(s) - 1, int(round(p * (len(s) - 1))))]) for p in (0.25, 0.5, 0.75)]


def summary_rows(runs: pd.DataFrame, planners: list[str]) -> list[list[Any]]:
    rows = []
    for p in planners:
        r = runs[runs["planner"] == p]
        k, n = int(r["ok"].sum()), len(r)
        lo, hi = stats.wilson_interval(k, n)
        tf = r["t_first"].to_numpy(float)
        ln = r["length"].to_numpy(float)
        rel = r["rel_best"].to_numpy(float)
        rows.append(
            [
                p,
                r["language"].iloc[0] if n else "",
                f"{k}/{n}",
                f"{k / n:.0%} [{lo:.0%}–{hi:.0%}]" if n else "–",
                mean_sd(tf),
                median_iqr(tf),
                mean_sd(ln, 4),
                median_iqr(ln, 4),
                median_iqr(rel, 4),
                median_iqr(r["rel_straight"].to_numpy(float), 4) if "rel_straight" in r else "–",
                median_iqr(r["checks"].to_numpy(float)) if "checks" in r else "–",
                median_iqr(r["checks_first"].to_numpy(float)) if "checks_first" in r else "–",
            ]
        )
    return rows


SUMMARY_HEADER = [
    "planner",
    "code",
    "solved",
    "success [95 % CI]",
    "t first (s) mean ± sd",
    "t first (s) median [IQR]",
    "length (m) mean ± sd",
    "length (m) median [IQR]",
    "length / best known",
    "length / straight",
    "checks per run",
    "checks to first solution",
]


def comparison_table(runs: pd.DataFrame, planners: list[str], column: str) -> list[list[str]]:
    samples = {p: runs.loc[runs["planner"] == p, column].to_numpy(float) for p in planners}
    comps = {(c.a, c.b): c for c in stats.compare_all(samples)}
    rows = []
    for a in planners:
        row = [a]
        for b in planners:
            if a == b:
                row.append("·")
                continue
            c = comps.get((a, b))
            if c is None:
                row.append("–")
                continue
            mark = {"better": "better", "worse": "worse", "no difference": "≈"}[c.verdict]
            row.append(f"{mark} (A={c.a12:.2f}, p={c.p_holm:.2g})")
        rows.append(row)
    return rows


#: OMPL's ``ob.PlannerStatus`` values as the ``runs.status`` column stores them.
STATUS_LABELS = {
    0: "unknown",
    1: "invalid start",
    2: "invalid goal",
    3: "unrecognized goal type",
    4: "timeout",
    5: "approximate solution",
    6: "exact solution",
    7: "crash",
    8: "abort",
    9: "infeasible",
}

ENDINGS_HEADER = [
    "planner",
    "runs",
    "exact",
    "approximate",
    "no solution",
    "crash",
    "stopped by budget",
    "by time",
    "by first solution",
    "returned early",
]

ENDINGS_NOTE = (
    "What ended each run (`stopped_by`): the collision-check budget; the time limit (a "
    "safety cap when a budget is set); the planner itself returning with its first exact "
    "solution (first-solution planners: P-RRT*, BDIP-RRT*, RRTConnect, Bi-TRRT and their "
    "+greedy forms stop there); the planner returning without a solution before any limit "
    "(for example an invalid start or goal); or a crash (an exception inside the planner, "
    "recorded with its message; the run counts as failed). An exact solution reaches the "
    "goal within the goal tolerance; an approximate one ends elsewhere and counts as failed; "
    "'no solution' runs found nothing within their limit."
)


def _column(r: pd.DataFrame, name: str, default: Any) -> pd.Series:
    """``r[name]`` with missing values (or a missing column) as ``default``."""
    if name in r:
        return r[name].fillna(default)
    return pd.Series(default, index=r.index)


def endings_rows(runs: pd.DataFrame, planners: list[str]) -> list[list[Any]]:
    """Per planner: how many runs ended with which status and what stopped them."""
    rows = []
    for p in planners:
        r = runs[runs["planner"] == p]
        ok = r["ok"].to_numpy(bool)
        crash = (_column(r, "crashed", 0).astype(bool) | (_column(r, "status", 0) == 7)).to_numpy()
        approx = (_column(r, "approximate_solution", 0).astype(bool).to_numpy()) & ~ok & ~crash
        by = _column(r, "stopped_by", "")
        counts = [
            int((by == k).sum()) if "stopped_by" in r else "–"
            for k in ("budget", "time", "first_solution", "returned")
        ]
        n_ok, n_approx, n_crash = int(ok.sum()), int(approx.sum()), int(crash.sum())
        rows.append(
            [p, len(r), n_ok, n_approx, len(r) - n_ok - n_approx - n_crash, n_crash, *counts]
        )
    return rows


def crash_messages(runs: pd.DataFrame) -> list[str]:
    """``planner: count × message`` for every distinct crash message recorded."""
    if "error" not in runs:
        return []
    r = runs[runs["error"].notna() & (runs["error"].astype(str) != "")]
    counts = r.groupby(["planner", "error"]).size()
    return [f"{p}: {n} × {msg}" for (p, msg), n in counts.items()]


#: Planners measured to give identical runs under a check budget on any worker count and
#: under CPU load (tests/benchmark/test_reproducible.py, tests/planners/test_determinism.py;
#: docs/reproducibility.md). ``X+greedy`` and variants ``X[k=v]`` inherit X's.
DETERMINISTIC_UNDER_BUDGET = frozenset(
    {
        "RRTstar",
        "InformedRRTstar",
        "RRTConnect",
        "AORRTC",
        "BITstar",
        "SORRTstar",
        "PRRTstar",
        "BDIPRRTstar",
        "BiTRRT",
        "BiTRRTclearance",
    }
)


def verified_deterministic(label: str) -> bool:
    """Whether planner ``label`` is one whose determinism under a budget was measured."""
    base = label.split("[", 1)[0]
    while base.endswith("+greedy"):
        base = base.removesuffix("+greedy")
    return base in DETERMINISTIC_UNDER_BUDGET


def methods_paragraph(
    config: dict[str, Any] | None, runs: pd.DataFrame, *, effort: int | None = None
) -> str:
    langs = runs.groupby("planner")["language"].first()
    py = [p for p, lang in langs.items() if "Python" in lang]
    cpp = [p for p, lang in langs.items() if "Python" not in lang]
    parts = []
    if config:
        b = config.get("bench", {})
        cpu = config.get("cpu", {})
        ver = config.get("versions", {})
        workers = b.get("workers", 1)
        usable = cpu.get("usable_cores") or cpu.get("logical_cores") or 1
        shared = (
            f"{workers} worker processes on {usable} usable cores: "
            + ("workers did not share cores" if workers <= usable else "workers shared cores")
            + " (other load on the machine is not controlled)"
        )
        engine = (config.get("engine") or {}).get("engine", "local")
        if engine != "local":
            shared = f"on a Dask cluster ({engine} {config['engine'].get('address', '')})"
        hosts, models = config.get("hosts") or [], config.get("cpu_models") or []
        if hosts:
            shared += (
                f"; the runs ran on {len(hosts)} host{'s' if len(hosts) > 1 else ''} with "
                f"{len(models)} CPU model{'s' if len(models) > 1 else ''} "
                f"({'; '.join(models)})"
                + (
                    ": wall times from different CPUs are not comparable (checks and samples are)"
                    if len(models) > 1 or len(hosts) > 1
                    else ""
                )
            )
        git = config.get("git") or {}
        parts.append(
            f"Each planner ran {b.get('runs')} times per world with a {b.get('time')} s limit "
            f"inside OMPL's own `ompl.tools.Benchmark` (ompl {ver.get('ompl', '?')}), one "
            f"fresh worker process per block of runs of one planner on one world; {shared}. "
            f"CPU: {cpu.get('model', 'unknown')}; Python {cpu.get('python', '?')}; "
            f"uavbench {ver.get('uavbench', '?')}"
            + (
                f" at git {git.get('commit', '')[:10]}{' (dirty)' if git.get('dirty') else ''}"
                if git
                else ""
            )
            + f". Collision checker: {b.get('checker', 'exact')} (exact analytic segment checks); "
            f"goal tolerance {b.get('goal_tolerance')} m; OMPL path simplification "
            f"{'on' if b.get('simplify') else 'off'}. Base seed {b.get('seed')}; each block's "
            "OMPL seed is derived from it and recorded in config.json, and "
            f"`{config.get('rerun', 'uavbench bench --config config.json --out .')}`, run in "
            "the sweep's folder, reruns it."
        )
    parts.append(
        "Which code ran where: "
        + (f"C++ (OMPL built-ins): {', '.join(cpp)}. " if cpp else "")
        + (
            f"Python (our `ob.Planner` subclasses, incl. greedy post-processing): {', '.join(py)}. "
            if py
            else ""
        )
        + "All collision checks, for every planner, run in the same Python checker called "
        "from OMPL and are counted there, so effort is hardware-independent: `checks` "
        "(state checks + segment checks) compares across planners, while its two parts do "
        "not: OMPL's RRT* and Informed RRT* test a new sample only through the segment that "
        "would connect it (their one state check is OMPL's check of the start), while "
        "RRTConnect, AORRTC and our Python planners also test samples as states; a segment "
        "check is one exact continuous test of a straight motion, never a series of state "
        "checks, and checks made after the planner returns (OMPL's solution checks and "
        "simplification) are not counted. Samples "
        "and tree nodes are hardware-independent too; wall times are not: "
        "a Python planner pays a higher per-operation cost than a C++ one. Every planner "
        "ran inside a thin timing wrapper that stamps each new best solution to within one "
        "planner iteration (first-solution times are exact, not on OMPL's 50 ms grid)."
    )
    budget = config.get("bench", {}).get("budget_checks") if config else None
    if budget:
        unverified = sorted(p for p in runs["planner"].unique() if not verified_deterministic(p))
        parts.append(
            f"Runs ended at a budget of {budget} collision checks (state + segment), checked "
            "once per planner iteration, with the time limit as a safety cap: a run's result "
            "does not depend on how fast or how busy the machine was, and the same seeds give "
            "the same runs on any machine (time columns aside). This was verified for every "
            "built-in and every planner of ours"
            + (
                f"; not for {', '.join(unverified)}, whose determinism under a budget is "
                "unknown (it holds only for a planner that draws from OMPL's RNG or its own "
                "seed and decides nothing on elapsed time)."
                if unverified
                else "."
            )
        )
    parts.append(
        f"The tables compare every run as it stood after {effort} collision checks (equal "
        "effort), not at its time limit."
        if effort is not None
        else "The tables compare runs as they ended (at their time limit, budget or first "
        "solution); the cost-against-checks figure shows the same runs at equal effort."
    )
    parts.append(
        "Statistics: success rates with Wilson 95 % intervals; a failed run counts as +inf "
        "time and length (censored, never dropped); medians with order-statistic 95 % "
        "bands; pairwise two-sided Mann–Whitney U tests with Holm correction (family-wise "
        f"α = {stats.ALPHA}) and Vargha–Delaney A12 (A < 0.5: the row planner tends to be "
        "lower, i.e. better)."
    )
    return "\n\n".join(parts)
