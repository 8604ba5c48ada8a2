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

__all__ = ["cost_curves", "load_progress", "load_runs", "planner_order", "settings_dict"]


def settings_dict(settings: str) -> dict[str, str]:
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
    planner found on that world), ``rel_straight``.
    """
    with sqlite3.connect(db) as conn:
        runs = pd.read_sql("SELECT * FROM runs", conn)
        cfgs = pd.read_sql("SELECT id, name, settings FROM plannerConfigs", conn)
        exps = pd.read_sql("SELECT * FROM experiments", conn)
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
        c for c in ("straight_line", "world_seed", "cylinders", "dimension") if c in exps
    ]
    runs = runs.merge(
        exps[keep].rename(columns={"id": "eid", "name": "experiment"}),
        left_on="experimentid",
        right_on="eid",
    )
    ok = runs["solved"].fillna(0).astype(int).astype(bool)
    runs["ok"] = ok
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
    with sqlite3.connect(db) as conn:
        cols = [r[1] for r in conn.execute("PRAGMA table_info(progress)")]
        if "best_cost" not in cols:
            return pd.DataFrame(columns=["runid", "time", "best_cost"])
        return pd.read_sql("SELECT runid, time, best_cost FROM progress", conn)


def cost_curves(runs: pd.DataFrame, progress: pd.DataFrame, grid: np.ndarray) -> np.ndarray:
    """Best cost of each run (rows) at each grid time (columns); inf before a solution.

    A run's last recorded cost holds after it stops (a first-solution planner keeps its
    path); a run with no solution stays at inf.
    """
    out = np.full((len(runs), grid.size), np.inf)
    by_run = {rid: g.sort_values("time") for rid, g in progress.groupby("runid")}
    for i, rid in enumerate(runs["id"].to_numpy()):
        g = by_run.get(rid)
        if g is None:
            continue
        t = g["time"].to_numpy(float)
        c = g["best_cost"].to_numpy(float)
        c = np.where(np.isnan(c), np.inf, c)
        c = np.minimum.accumulate(c)
        idx = np.searchsorted(t, grid, side="right") - 1
        valid = idx >= 0
        out[i, valid] = c[idx[valid]]
    return out


def planner_order(runs: pd.DataFrame) -> list[str]:
    return list(dict.fromkeys(runs.sort_values("plannerid")["planner"]))
