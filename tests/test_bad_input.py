"""Every command: bad input gives exit code 2, one line on stderr, and writes nothing.

Table-driven: each case is a command line run in-process through ``uavbench.cli.main``
from an empty working directory (so any file written is visible), with the files it
needs prepared under ``tmp_path/in``.
"""

from __future__ import annotations

import json
import os
import sqlite3
from pathlib import Path

import pytest

from uavbench.benchmark.world import default_world, save_world, world_to_dict
from uavbench.cli import main

#: (id, argv) with "{in}" replaced by the folder of prepared inputs
CASES = [
    # world
    ("world-negative-cylinders", ["world", "--cylinders", "-1", "--out", "w.json"]),
    ("world-dim-4", ["world", "--dim", "4", "--out", "w.json"]),
    ("world-seed-too-big", ["world", "--seed", str(2**64), "--out", "w.json"]),
    ("world-out-in-proc", ["world", "--out", "/proc/uavbench/w.json"]),
    ("world-out-is-folder", ["world", "--out", "{in}"]),
    ("world-out-under-file", ["world", "--out", "{in}/file.txt/w.json"]),
    # plan
    (
        "plan-unknown-planner",
        ["plan", "--planner", "NoSuchPlanner", "--time", "1", "--out", "p.json"],
    ),
    ("plan-time-zero", ["plan", "--planner", "RRTConnect", "--time", "0", "--out", "p.json"]),
    ("plan-time-nan", ["plan", "--planner", "RRTConnect", "--time", "nan", "--out", "p.json"]),
    ("plan-time-huge", ["plan", "--planner", "RRTConnect", "--time", "1e18", "--out", "p.json"]),
    (
        "plan-seed-huge",
        [
            "plan",
            "--planner",
            "RRTConnect",
            "--time",
            "1",
            "--planner-seed",
            str(2**64),
            "--out",
            "p.json",
        ],
    ),
    (
        "plan-budget-zero",
        [
            "plan",
            "--planner",
            "RRTConnect",
            "--time",
            "1",
            "--budget-checks",
            "0",
            "--out",
            "p.json",
        ],
    ),
    (
        "plan-bad-param",
        [
            "plan",
            "--planner",
            "BDIPRRTstar",
            "--time",
            "1",
            "--param",
            "k_e=0.5",
            "--out",
            "p.json",
        ],
    ),
    (
        "plan-unknown-param",
        ["plan", "--planner", "RRTConnect", "--time", "1", "--param", "nope=1", "--out", "p.json"],
    ),
    (
        "plan-plot-format",
        ["plan", "--planner", "RRTConnect", "--time", "1", "--out", "p.json", "--plot", "p.xyz"],
    ),
    (
        "plan-out-in-proc",
        ["plan", "--planner", "RRTConnect", "--time", "1", "--out", "/proc/uavbench/p.json"],
    ),
    (
        "plan-missing-world",
        [
            "plan",
            "--planner",
            "RRTConnect",
            "--time",
            "1",
            "--world",
            "{in}/none.json",
            "--out",
            "p.json",
        ],
    ),
    (
        "plan-malformed-world",
        [
            "plan",
            "--planner",
            "RRTConnect",
            "--time",
            "1",
            "--world",
            "{in}/bad.json",
            "--out",
            "p.json",
        ],
    ),
    (
        "plan-start-in-collision",
        [
            "plan",
            "--planner",
            "RRTConnect",
            "--time",
            "1",
            "--world",
            "{in}/blocked.json",
            "--out",
            "p.json",
        ],
    ),
    (
        "plan-cylinders-without-seed",
        ["plan", "--planner", "RRTConnect", "--time", "1", "--cylinders", "5", "--out", "p.json"],
    ),
    # bench
    ("bench-unknown-planner", ["bench", "--planners", "NoSuchPlanner", "--out", "b"]),
    ("bench-runs-zero", ["bench", "--planners", "RRTConnect", "--runs", "0", "--out", "b"]),
    ("bench-time-huge", ["bench", "--planners", "RRTConnect", "--time", "1e18", "--out", "b"]),
    ("bench-seed-huge", ["bench", "--planners", "RRTConnect", "--seed", str(2**64), "--out", "b"]),
    (
        "bench-seeds-huge",
        ["bench", "--planners", "RRTConnect", "--seeds", str(2**64), "--out", "b"],
    ),
    ("bench-dim-without-seeds", ["bench", "--planners", "RRTConnect", "--dim", "2", "--out", "b"]),
    (
        "bench-cylinders-without-seeds",
        ["bench", "--planners", "RRTConnect", "--cylinders", "9", "--out", "b"],
    ),
    ("bench-time-true-toml", ["bench", "--config", "{in}/time_true.toml", "--out", "b"]),
    ("bench-tiny-progress-interval", ["bench", "--config", "{in}/interval.toml", "--out", "b"]),
    ("bench-unknown-key", ["bench", "--config", "{in}/unknown.toml", "--out", "b"]),
    (
        "bench-colliding-names",
        [
            "bench",
            "--planners",
            "RRTConnect",
            "--world",
            "{in}/a b.json",
            "--world",
            "{in}/a_b.json",
            "--out",
            "b",
        ],
    ),
    (
        "bench-same-world-twice",
        [
            "bench",
            "--planners",
            "RRTConnect",
            "--world",
            "dense2d",
            "--world",
            "dense2d",
            "--out",
            "b",
        ],
    ),
    ("bench-out-is-file", ["bench", "--planners", "RRTConnect", "--out", "{in}/file.txt"]),
    ("bench-out-in-proc", ["bench", "--planners", "RRTConnect", "--out", "/proc/uavbench"]),
    (
        "bench-bad-param",
        ["bench", "--planners", "BDIPRRTstar", "--param", "BDIPRRTstar.k_e=0.5", "--out", "b"],
    ),
    (
        "bench-budget-zero",
        ["bench", "--planners", "RRTConnect", "--budget-checks", "0", "--out", "b"],
    ),
    # report
    ("report-missing-db", ["report", "{in}/none.db", "--out", "r"]),
    ("report-not-a-db", ["report", "{in}/file.txt", "--out", "r"]),
    ("report-empty-db", ["report", "{in}/empty.db", "--out", "r"]),
    ("report-out-in-proc", ["report", "{in}/empty.db", "--out", "/proc/uavbench"]),
    # run
    ("run-unknown-preset", ["run", "--preset", "nope", "--out", "r"]),
    ("run-bad-config", ["run", "--config", "{in}/unknown.toml", "--out", "r"]),
    ("run-out-in-proc", ["run", "--out", "/proc/uavbench"]),
    # trajectory
    ("trajectory-missing-path", ["trajectory", "--path", "{in}/none.json", "--out", "t.json"]),
    ("trajectory-not-a-path", ["trajectory", "--path", "{in}/bad.json", "--out", "t.json"]),
    (
        "trajectory-plot-format",
        ["trajectory", "--path", "{in}/path.json", "--out", "t.json", "--plot", "t.xyz"],
    ),
    (
        "trajectory-out-in-proc",
        ["trajectory", "--path", "{in}/path.json", "--out", "/proc/uavbench/t.json"],
    ),
    # track
    ("track-missing-trajectory", ["track", "--trajectory", "{in}/none.json", "--out", "k"]),
    ("track-not-a-trajectory", ["track", "--trajectory", "{in}/bad.json", "--out", "k"]),
    (
        "track-rate-too-low",
        ["track", "--trajectory", "{in}/none.json", "--rate", "1", "--out", "k"],
    ),
    ("track-out-is-file", ["track", "--trajectory", "{in}/none.json", "--out", "{in}/file.txt"]),
    # bench-perf
    ("bench-perf-runs-zero", ["bench-perf", "--runs", "0"]),
]


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("in")
    (d / "file.txt").write_text("not a folder, not a database\n")
    (d / "bad.json").write_text("{ not json")
    w = world_to_dict(default_world("dense2d"))
    blocked = dict(w, start=[w["cylinders"][0]["x"], w["cylinders"][0]["y"]])
    (d / "blocked.json").write_text(json.dumps(blocked))
    save_world(default_world("dense2d"), d / "dense2d.json")
    for name in ("a b", "a_b"):
        (d / f"{name}.json").write_text(json.dumps(dict(w, name=name)))
    (d / "time_true.toml").write_text('planners = ["RRTConnect"]\ntime = true\n')
    (d / "interval.toml").write_text('planners = ["RRTConnect"]\nprogress_interval = 1e-6\n')
    (d / "unknown.toml").write_text('planners = ["RRTConnect"]\nwhatever = 1\n')
    with sqlite3.connect(d / "empty.db") as conn:  # OMPL's tables, no runs
        conn.executescript(
            "CREATE TABLE experiments (id INTEGER PRIMARY KEY, name TEXT);"
            "CREATE TABLE plannerConfigs (id INTEGER PRIMARY KEY, name TEXT, settings TEXT);"
            "CREATE TABLE runs (id INTEGER PRIMARY KEY, experimentid INTEGER, plannerid INTEGER);"
        )
    path = {"waypoints": [[3.0, 3.0], [20.0, 20.0]], "world_name": "dense2d"}
    (d / "path.json").write_text(json.dumps(path))
    return d


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(case, inputs, tmp_path, capsys):
    _, argv = case
    argv = [a.replace("{in}", str(inputs)) for a in argv]
    work = tmp_path / "work"
    work.mkdir()
    before = sorted(p.name for p in inputs.iterdir())
    cwd = os.getcwd()
    os.chdir(work)
    try:
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's own errors
            code = exc.code
    finally:
        os.chdir(cwd)
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert "Traceback" not in err and lines[0].startswith("uavbench")
    assert list(work.iterdir()) == []
    assert sorted(p.name for p in inputs.iterdir()) == before
