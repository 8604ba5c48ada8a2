"""Collision-check budgets: identical runs on any worker count and under CPU load.

The same small sweep runs twice with the same seeds: once on one worker on a quiet
machine, once on two workers while a CPU hog competes for the cores. With a budget that
binds before the time cap, every column that does not measure time, and every
(best cost, checks) improvement of the progress rows, must be identical.
"""

from __future__ import annotations

import sqlite3
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from uavbench.benchmark.database import run_text

#: the planners the reproducibility promise is tested for (C++ built-ins and ours)
PLANNERS = (
    "RRTstar",
    "InformedRRTstar",
    "RRTConnect",
    "BDIPRRTstar+greedy",
    "PRRTstar+greedy",
    "BiTRRT",
)
BUDGET = 2500
#: a generous cap: the budget must end every anytime run first, even under load
TIME_CAP_S = 60.0
#: columns that measure wall time or process memory (everything else must match)
TIME_COLUMNS = {"time", "memory", "simplification_time"}


def _bench(out: Path, workers: int) -> None:
    cmd = [
        sys.executable,
        "-m",
        "uavbench",
        "bench",
        "--planners",
        ",".join(PLANNERS),
        "--runs",
        "3",
        "--time",
        str(TIME_CAP_S),
        "--budget-checks",
        str(BUDGET),
        "--workers",
        str(workers),
        "--seed",
        "7",
        "--out",
        str(out),
        "--no-report",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr


def _runs(db: Path) -> pd.DataFrame:
    with sqlite3.connect(db) as conn:
        runs = pd.read_sql(
            "SELECT r.*, p.name AS planner FROM runs r JOIN plannerConfigs p "
            "ON p.id = r.plannerid ORDER BY p.name, r.id",
            conn,
        )
        prog = pd.read_sql("SELECT runid, time, best_cost, checks FROM progress", conn)
        text = run_text(conn)
    runs = runs.drop(columns=["stopped_by"]).merge(text, left_on="id", right_on="runid")
    runs["run"] = runs.groupby("planner").cumcount()
    # the improvements of each run, in order: (best cost, checks), without grid times
    events = []
    for rid in runs["id"]:
        g = prog[(prog["runid"] == rid) & prog["best_cost"].notna()].sort_values("time")
        g = g[g["best_cost"].diff().fillna(-1.0) != 0.0]
        events.append(tuple(zip(g["best_cost"].round(9), g["checks"], strict=True)))
    runs["improvements"] = events
    return runs


@pytest.fixture(scope="module")
def two_sweeps(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("repro")
    _bench(tmp / "quiet", workers=1)
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        _bench(tmp / "loaded", workers=2)
    finally:
        hog.kill()
        hog.wait()
    return _runs(tmp / "quiet" / "benchmark.db"), _runs(tmp / "loaded" / "benchmark.db")


def _non_time(df: pd.DataFrame) -> list[str]:
    drop = TIME_COLUMNS | {"id", "experimentid", "plannerid", "runid"}
    return [c for c in df.columns if c not in drop and "time" not in c]


@pytest.mark.parametrize("planner", PLANNERS)
def test_identical_runs_on_one_and_two_workers_under_load(two_sweeps, planner):
    quiet, loaded = two_sweeps
    a = quiet[quiet["planner"] == f"geometric_{planner}"].reset_index(drop=True)
    b = loaded[loaded["planner"] == f"geometric_{planner}"].reset_index(drop=True)
    assert len(a) == len(b) == 3
    cols = _non_time(a)
    assert {
        "solution_length",
        "state_checks",
        "segment_checks",
        "improvements",
        "stopped_by",
    } <= set(cols)
    differing = [c for c in cols if not a[c].equals(b[c])]
    assert not differing, {c: (a[c].tolist(), b[c].tolist()) for c in differing}


def test_the_budget_binds_and_is_respected(two_sweeps):
    runs, _ = two_sweeps
    checks = runs["state_checks"] + runs["segment_checks"]
    anytime = runs["planner"].isin(["geometric_RRTstar", "geometric_InformedRRTstar"])
    assert (runs.loc[anytime, "stopped_by"] == "budget").all()
    # one iteration's worth: an RRT* iteration checks at most its near set's edges
    assert (checks[anytime] >= BUDGET).all() and (checks[anytime] <= BUDGET + 200).all()
    first = runs.loc[~anytime, "stopped_by"]
    assert set(first) <= {"first_solution", "budget"}, set(first)
    assert (runs["time"] < TIME_CAP_S).all()
