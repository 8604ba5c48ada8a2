"""Benchmark results as data: a database's runs and progress rows as pandas frames.

Reads the OMPL benchmark database (``runs``, ``progress``, ``plannerConfigs``,
``experiments``). Failed runs are kept: their time to first solution and final length
are +inf (censored), so every statistic built on these frames counts them.
"""

from __future__ import annotations

import os
import sqlite3

import numpy as np
import pandas as pd

from .database import experiment_parameters, run_text

__all__ = [
    "at_effort",
    "cost_curves",
    "default_effort",
    "has_effort_progress",
    "load_progress",
    "load_runs",
    "planner_order",
    "resolve_effort",
    "settings_dict",
]


def settings_dict(settings: str | None) -> dict[str, str]:
    """A planner's ``settings`` text (``key = value`` parts joined by ``\\n;``) as a dict."""
    out = {}
    for part in (settings or "").split("\n;"):
        k, sep, v = part.strip().strip(";").partition(" = ")
        if sep:
            out[k.strip()] = v.strip()
    return out


def load_runs(db: str | os.PathLike) -> pd.DataFrame:
    """One row per run with experiment, planner, language and derived columns.

    Derived: ``ok`` (exact solution), ``t_first`` (time to first exact solution; inf if
    none), ``length`` (final length; inf if none), ``rel_best`` (length / best length any
    planner found on that world), ``rel_straight``, ``checks`` (state + segment checks
    of the run) and ``checks_first`` (checks to the first exact solution; inf if none).
    """
    with sqlite3.connect(db) as conn:
        runs = pd.read_sql("SELECT * FROM runs", conn)
        text = run_text(conn)
        cfgs = pd.read_sql("SELECT id, name, settings FROM plannerConfigs", conn)
        exps = pd.read_sql("SELECT id, name, timelimit FROM experiments", conn).merge(
            experiment_parameters(conn), left_on="id", right_on="experimentid", how="left"
        )
    runs = runs.drop(columns=[c for c in ("stopped_by", "error") if c in runs]).merge(
        text, left_on="id", right_on="runid", how="left"
    )
    cfgs["planner"] = cfgs["name"].str.replace(r"^(geometric_|control_)", "", regex=True)
    cfgs["language"] = [
        settings_dict(s).get("language", "C++") for s in cfgs["settings"].fillna("")
    ]
    runs = runs.merge(
        cfgs[["id", "planner", "language"]],
        left_on="plannerid",
        right_on="id",
        suffixes=("", "_cfg"),
    )
    keep = ["id", "name", "timelimit"] + [
        c
        for c in ("straight_line", "world_seed", "cylinders", "dimension", "budget_checks")
        if c in exps
    ]
    runs = runs.merge(
        exps[keep].rename(columns={"id": "eid", "name": "experiment"}),
        left_on="experimentid",
        right_on="eid",
    )
    ok = runs["solved"].fillna(0).astype(int).astype(bool)
    runs["ok"] = ok
    if "checks" not in runs and {"state_checks", "segment_checks"} <= set(runs):
        runs["checks"] = runs["state_checks"] + runs["segment_checks"]
    if "first_solution_checks" in runs:
        fc = runs["first_solution_checks"].astype(float)
        runs["checks_first"] = np.where(ok & fc.notna(), fc, np.inf)
    fst = runs.get("first_solution_time")
    t_first = fst.where(fst.notna(), runs["time"]) if fst is not None else runs["time"]
    runs["t_first"] = np.where(ok, t_first.astype(float), np.inf)
    runs["length"] = np.where(ok, runs["solution_length"].astype(float), np.inf)
    best = runs[ok].groupby("experiment")["length"].min()
    runs["best_known"] = runs["experiment"].map(best)
    runs["rel_best"] = runs["length"] / runs["best_known"]
    if "straight_line" in runs:
        runs["rel_straight"] = runs["length"] / runs["straight_line"].astype(float)
    return runs


def load_progress(db: str | os.PathLike) -> pd.DataFrame:
    """Progress rows: ``runid``, ``time`` (s), ``best_cost`` and, where recorded, ``checks``
    (cumulative collision checks of the run at that time)."""
    with sqlite3.connect(db) as conn:
        cols = [r[1] for r in conn.execute("PRAGMA table_info(progress)")]
        if "best_cost" not in cols:
            return pd.DataFrame(columns=["runid", "time", "best_cost"])
        want = [c for c in ("runid", "time", "best_cost", "checks") if c in cols]
        return pd.read_sql(f"SELECT {', '.join(want)} FROM progress", conn)


def has_effort_progress(progress: pd.DataFrame) -> bool:
    """True if the progress rows carry cumulative check counts (cost against effort)."""
    return "checks" in progress and bool(progress["checks"].notna().any())


def cost_curves(
    runs: pd.DataFrame, progress: pd.DataFrame, grid: np.ndarray, axis: str = "time"
) -> np.ndarray:
    """Best cost of each run (rows) at each grid point (columns); inf before a solution.

    ``axis`` is ``"time"`` (grid in seconds) or ``"checks"`` (grid in cumulative collision
    checks, needs :func:`has_effort_progress`). A run's last recorded cost holds after it
    stops (a first-solution planner keeps its path); a run with no solution stays at inf.
    """
    if axis not in ("time", "checks"):
        raise ValueError(f"axis: must be 'time' or 'checks', got {axis!r}")
    out = np.full((len(runs), grid.size), np.inf)
    rows = progress.dropna(subset=[axis]) if axis == "checks" else progress
    by_run = {rid: g.sort_values(["time"]) for rid, g in rows.groupby("runid")}
    for i, rid in enumerate(runs["id"].to_numpy()):
        g = by_run.get(rid)
        if g is None:
            continue
        x = np.maximum.accumulate(g[axis].to_numpy(float))
        c = g["best_cost"].to_numpy(float)
        c = np.where(np.isnan(c), np.inf, c)
        c = np.minimum.accumulate(c)
        idx = np.searchsorted(x, grid, side="right") - 1
        valid = idx >= 0
        out[i, valid] = c[idx[valid]]
    return out


def default_effort(runs: pd.DataFrame) -> int | None:
    """The effort (checks) at which equal-effort tables compare planners by default.

    The sweep's budget where it had one. Otherwise (a time-limited sweep) the smallest,
    over planners whose runs mostly went to the time limit, of their median checks per
    run: an effort every such planner typically reached. None if no run recorded checks.
    """
    if "budget_checks" in runs and runs["budget_checks"].notna().any():
        return int(runs["budget_checks"].dropna().min())
    if "checks" not in runs or not runs["checks"].notna().any():
        return None
    if "stopped_by" in runs:
        timed = runs[runs["stopped_by"] == "time"]
        counts = timed.groupby("planner").size()
        totals = runs.groupby("planner").size()
        keep = [p for p in counts.index if counts[p] >= 0.5 * totals[p]]
        med = timed[timed["planner"].isin(keep)].groupby("planner")["checks"].median()
        if len(med):
            return int(med.min())
    return int(runs["checks"].max())


def resolve_effort(
    effort: int | str | None, runs: pd.DataFrame, progress: pd.DataFrame
) -> int | None:
    """The equal-effort point a report asked for: None, an int, or ``"auto"``."""
    if effort is None:
        return None
    if not has_effort_progress(progress):
        raise ValueError("effort: this database's progress rows carry no check counts")
    if effort == "auto":
        return default_effort(runs)
    if isinstance(effort, bool) or not isinstance(effort, int) or effort <= 0:
        raise ValueError(f"effort: must be 'auto' or a positive integer, got {effort!r}")
    return effort


def at_effort(runs: pd.DataFrame, progress: pd.DataFrame, effort: int) -> pd.DataFrame:
    """``runs`` as they stood after ``effort`` collision checks (equal-effort comparison).

    ``ok`` becomes "an exact solution was found within ``effort`` checks", ``length`` the
    best cost by then (inf if none; path length is the objective), ``rel_best`` and
    ``rel_straight`` follow, and ``t_first`` keeps the time to first solution only for
    runs solved by then. ``checks_first`` is the checks to first solution (inf if none by
    ``effort``). Needs :func:`has_effort_progress`.
    """
    if not has_effort_progress(progress):
        raise ValueError("the database's progress rows carry no check counts")
    out = runs.copy()
    cost = cost_curves(out, progress, np.array([float(effort)]), axis="checks")[:, 0]
    first = (
        progress.dropna(subset=["checks", "best_cost"])
        .sort_values("time")
        .groupby("runid")["checks"]
        .first()
    )
    if "checks_first" in out:  # exact, from the run's own column
        checks_first = out["checks_first"].to_numpy(float)
    else:  # the first progress row with a cost: an upper bound
        checks_first = out["id"].map(first).to_numpy(float)
    ok = np.isfinite(cost) & out["ok"].to_numpy(bool)
    out["ok"] = ok
    out["length"] = np.where(ok, cost, np.inf)
    out["t_first"] = np.where(ok, out["t_first"].to_numpy(float), np.inf)
    out["checks_first"] = np.where(ok & (checks_first <= effort), checks_first, np.inf)
    best = out[ok].groupby("experiment")["length"].min()
    out["best_known"] = out["experiment"].map(best)
    out["rel_best"] = out["length"] / out["best_known"]
    if "straight_line" in out:
        out["rel_straight"] = out["length"] / out["straight_line"].astype(float)
    out["effort"] = int(effort)
    return out


def planner_order(runs: pd.DataFrame) -> list[str]:
    return list(dict.fromkeys(runs.sort_values("plannerid")["planner"]))
