"""The benchmark harness: OMPL Benchmark → logs → database → report; robustness; resume."""

import json
import os
import sqlite3
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from uavbench.benchmark.config import ConfigError, load_config
from uavbench.benchmark.database import experiment_parameters
from uavbench.benchmark.runner import run_sweep

ROOT = Path(__file__).resolve().parents[1]
PLUGINS = Path(__file__).resolve().parent / "plugins"

METRIC_COLUMNS = [
    "state_checks",
    "segment_checks",
    "first_solution_time",
    "first_solution_length",
    "exact_clearance",
    "exactly_valid",
]


@pytest.fixture
def plugin_path(monkeypatch):
    """Make the example and test planners importable here and in worker processes."""
    path = os.pathsep.join([str(ROOT), str(PLUGINS), os.environ.get("PYTHONPATH", "")])
    monkeypatch.setenv("PYTHONPATH", path)
    monkeypatch.syspath_prepend(str(ROOT))
    monkeypatch.syspath_prepend(str(PLUGINS))


def _db(path):
    with sqlite3.connect(path) as conn:
        runs = pd.read_sql(
            "SELECT runs.*, plannerConfigs.name AS planner, plannerConfigs.settings AS settings,"
            " experiments.name AS experiment FROM runs JOIN plannerConfigs ON"
            " runs.plannerid = plannerConfigs.id JOIN experiments ON"
            " runs.experimentid = experiments.id",
            conn,
        )
        progress = pd.read_sql("SELECT * FROM progress", conn)
        exps = pd.read_sql("SELECT * FROM experiments", conn).merge(
            experiment_parameters(conn), left_on="id", right_on="experimentid"
        )
    return runs, progress, exps


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """2 worlds x 3 planners (2 C++ built-ins, 1 Python) x 3 runs x 0.3 s."""
    out = tmp_path_factory.mktemp("bench")
    env_path = os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])
    old = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = env_path
    sys.path.insert(0, str(ROOT))
    try:
        cfg = load_config(
            seeds=[0, 1],
            cylinders=100,
            planners=["RRTConnect", "RRTstar", "examples.simple_rrt:SimpleRRT"],
            runs=3,
            time=0.3,
            workers=2,
            out=str(out),
            params={"RRTstar": {"range": "4.0"}},
        )
        res = run_sweep(cfg, show_progress=False)
        from uavbench.benchmark.report import write_report

        write_report(res.db, out / "report", config=out / "config.json")
    finally:
        sys.path.remove(str(ROOT))
        if old is None:
            os.environ.pop("PYTHONPATH")
        else:
            os.environ["PYTHONPATH"] = old
    return out, res


def test_sweep_writes_logs_db_config(sweep):
    out, res = sweep
    assert res.complete == ["dense100_s0", "dense100_s1"]
    assert not res.failed_shards
    for exp in res.complete:
        log = out / "logs" / f"{exp}.log"
        assert log.exists()
        text = log.read_text()
        assert text.startswith("OMPL version 2.0.1") and "3 planners" in text
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["bench"]["runs"] == 3 and cfg["versions"]["ompl"] == "2.0.1"
    assert cfg["cpu"]["logical_cores"] >= 1
    assert len({b["ompl_seed"] for b in cfg["blocks"]}) == 6  # one seed per block
    assert cfg["database"] == {
        "path": "benchmark.db",
        "runs": 18,
        "blocks": 6,
        "complete": True,
        "interrupted": False,
    }
    assert not list(out.glob("*.console")) and not list(Path.cwd().glob("ompl_*.console"))


def test_metric_columns_present_and_filled(sweep):
    out, _ = sweep
    runs, progress, exps = _db(out / "benchmark.db")
    assert len(runs) == 2 * 3 * 3
    assert runs["solved"].all(), "easy worlds: every run should solve"
    for col in METRIC_COLUMNS:
        assert runs[col].notna().all(), col
    assert (runs["exactly_valid"] == 1).all()
    assert (runs["exact_clearance"] >= 0).all()
    # the first solution comes no later than the end of the run, and no shorter than the last
    assert (runs["first_solution_time"] <= runs["time"] + 1e-9).all()
    assert (runs["first_solution_length"] >= runs["solution_length"] - 1e-3).all()
    assert (runs["segment_checks"] > 0).all()
    py = runs[runs["planner"].str.contains("SimpleRRT")]
    assert (py["graph_states"] > 1).all() and py["samples"].notna().all()
    # experiment parameters
    assert set(exps["world_seed"]) == {0, 1} and set(exps["cylinders"]) == {100}
    assert set(exps["dimension"]) == {3}
    assert (exps["uav_radius"] == 0.25).all() and (exps["safety_margin"] == 0.5).all()
    # parameters land in plannerConfigs.settings
    rrtstar = runs[runs["planner"] == "geometric_RRTstar"]["settings"].iloc[0]
    assert "range = 4" in rrtstar and "language = C++" in rrtstar
    simple = runs[runs["planner"].str.contains("SimpleRRT")]["settings"].iloc[0]
    assert "language = Python" in simple


def test_progress_rows_for_every_planner(sweep):
    out, _ = sweep
    runs, progress, _ = _db(out / "benchmark.db")
    for rid, fst in zip(runs["id"], runs["first_solution_time"], strict=True):
        rows = progress[progress["runid"] == rid]
        assert len(rows) >= 1, rid
        solved_rows = rows[rows["best_cost"].notna()]
        # a row at the first solution itself, exactly (not on the 50 ms grid)
        assert (abs(solved_rows["time"] - fst) < 1e-6).any()
        assert solved_rows["best_cost"].is_monotonic_decreasing


def test_planner_arena_reads_the_database(sweep):
    out, _ = sweep
    from plannerarena.database import load_database

    data = load_database(out / "benchmark.db")
    attrs = set(data["attributes"])
    for col in METRIC_COLUMNS:
        assert col.replace("_", " ") in attrs
    assert {"dense100_s0", "dense100_s1"} == set(data["problem_names"])
    assert data["parameters"] == []  # they live in experimentParameters (its Progress tab)
    progress = data["progress"]
    runs = data["runs"]
    py_ids = set(runs.filter(runs["planner"].cast(str).str.contains("SimpleRRT"))["id"])
    assert py_ids & set(progress["runid"].to_list())


def test_report_files(sweep):
    out, _ = sweep
    rep = out / "report"
    md = (rep / "report.md").read_text()
    assert "Wilson" in md and "Mann–Whitney" in md
    for img in ("success_pooled.png", "time_pooled.png", "ecdf_pooled.png", "cost_pooled.png"):
        assert (rep / img).stat().st_size > 1000
        assert img in md
    html = (rep / "report.html").read_text()
    assert html.count("data:image/png;base64,") >= 8
    assert "examples.simple_rrt:SimpleRRT" in md


def test_crashing_run_and_killed_worker_leave_the_rest(tmp_path, plugin_path):
    cfg = load_config(
        seeds=[0],
        cylinders=100,
        planners=[
            "RRTConnect",
            "harness_plugins:RaisesOnSecondRun",
            "harness_plugins:KillsItsWorker",
        ],
        runs=3,
        time=0.3,
        workers=2,
        out=str(tmp_path / "b"),
    )
    res = run_sweep(cfg, show_progress=False)
    failed = res.failed_shards
    assert [s.planner for s in failed] == ["harness_plugins:KillsItsWorker"]
    assert failed[0].returncode != 0 and res.complete == []
    # a killed process is recorded with its signal, after one retry
    assert failed[0].status == "crashed" and failed[0].signal == 9 and failed[0].attempts == 2
    assert "SIGKILL" in failed[0].message
    runs, _, _ = _db(res.db)
    by = runs.groupby("planner")
    assert by.size().to_dict() == {
        "geometric_RRTConnect": 3,
        "geometric_harness_plugins:RaisesOnSecondRun": 3,
    }
    raiser = runs[runs["planner"].str.contains("Raises")].sort_values("id")
    assert raiser["crashed"].tolist() == [0, 1, 0]
    crash_code = 7  # ompl::base::PlannerStatus::CRASH
    assert raiser["status"].tolist()[1] == crash_code
    assert raiser["solved"].tolist() == [1, 0, 1]
    shard = next(s for s in res.shards if "Raises" in s.planner)
    assert shard.ok and shard.errors and "injected failure" in shard.errors[0]["error"]


def test_resume_runs_only_what_is_missing(tmp_path):
    kw = dict(
        seeds=[0],
        cylinders=100,
        planners=["RRTConnect", "BITstar"],
        runs=2,
        time=0.2,
        workers=2,
        out=str(tmp_path / "r"),
    )
    first = run_sweep(load_config(**kw), show_progress=False)
    assert first.complete == ["dense100_s0"] and first.runs_done == 4
    shard = next(s for s in first.shards if s.planner == "BITstar")
    shard.log.unlink()
    again = run_sweep(load_config(**kw), show_progress=False)
    reused = {s.planner: s.reused for s in again.shards}
    assert reused == {"RRTConnect": True, "BITstar": False}
    assert again.runs_done == 2
    runs, _, _ = _db(again.db)
    assert len(runs) == 4
    # a changed configuration invalidates the shard it changes
    third = run_sweep(load_config(**{**kw, "runs": 3}), show_progress=False)
    assert not any(s.reused for s in third.shards) and third.runs_done == 6


def _bench(args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "uavbench", "bench", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=120,
    )


@pytest.mark.parametrize(
    "args",
    [
        ["--planners", "NoSuchPlanner"],
        ["--planners", "RRTConnect", "--runs", "0"],
        ["--planners", "RRTConnect", "--time", "-1"],
        ["--planners", "RRTConnect", "--time", "0"],
        ["--planners", "RRTConnect", "--world", "missing.json"],
        ["--planners", "RRTConnect", "--param", "RRTConnect.nosuch=1"],
        ["--config", "bad.toml"],
        ["--config", "unknown_key.toml"],
        ["--config", "missing.toml"],
    ],
)
def test_bad_configs_fail_before_any_run(tmp_path, args):
    (tmp_path / "bad.toml").write_text("runs = [\n")
    (tmp_path / "unknown_key.toml").write_text('planners = ["RRTConnect"]\nrunz = 3\n')
    proc = _bench([*args, "--out", tmp_path / "out"], cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert not (tmp_path / "out").exists()


def test_config_file_and_overrides(tmp_path):
    p = tmp_path / "b.toml"
    p.write_text(
        'planners = ["RRTConnect", "RRTstar"]\nruns = 4\ntime = 0.5\nseeds = [3]\n'
        "cylinders = 120\n[params.RRTstar]\nrange = 2.5\n"
    )
    cfg = load_config(p, runs=7)
    assert cfg.runs == 7 and cfg.time == 0.5 and cfg.planners == ("RRTConnect", "RRTstar")
    assert cfg.worlds[0].value == 3 and cfg.worlds[0].cylinders == 120
    assert cfg.params == {"RRTstar": {"range": 2.5}}
    # a written config.json reads back to the same configuration; a relative output folder
    # in it is its own folder's (config.json moves with the folder it describes)
    j = tmp_path / "config.json"
    j.write_text(json.dumps({"bench": cfg.to_json()}))
    assert load_config(j) == replace(cfg, out=str(tmp_path / cfg.out))
    with pytest.raises(ConfigError, match="params.BITstar"):
        load_config(p, planners=["RRTConnect"], params={"BITstar": {"x": 1}})


def test_planner_variants(tmp_path):
    from uavbench.benchmark.config import split_variant

    assert split_variant("BDIPRRTstar[k_e=1.1, shell_p=0.9]") == (
        "BDIPRRTstar",
        {"k_e": "1.1", "shell_p": "0.9"},
    )
    assert split_variant("RRTConnect+greedy") == ("RRTConnect+greedy", {})
    for bad in ("RRTstar[range]", "RRTstar[range=2", "[range=2]"):
        with pytest.raises(ConfigError, match="malformed variant"):
            split_variant(bad)
    res = run_sweep(
        load_config(
            seeds=[0],
            cylinders=100,
            planners=["RRTstar[range=2]", "RRTstar[range=8]"],
            runs=1,
            time=0.2,
            out=str(tmp_path / "v"),
        ),
        show_progress=False,
    )
    runs, _, _ = _db(res.db)
    settings = dict(zip(runs["planner"], runs["settings"], strict=True))
    assert "range = 2" in settings["geometric_RRTstar[range=2]"]
    assert "range = 8" in settings["geometric_RRTstar[range=8]"]
    proc = _bench(["--planners", "RRTstar[nosuch=1]", "--out", tmp_path / "o"], cwd=tmp_path)
    assert proc.returncode == 2 and not (tmp_path / "o").exists()


def test_planner_stats_never_overwrite_ompls_columns(tmp_path):
    """BDIP-RRT* reports its raw `solution_length`; the log keeps OMPL's own (greedy) one."""
    res = run_sweep(
        load_config(
            seeds=[0],
            cylinders=150,
            planners=["BDIPRRTstar+greedy"],
            runs=3,
            time=0.5,
            out=str(tmp_path / "s"),
        ),
        show_progress=False,
    )
    runs, _, _ = _db(res.db)
    side = json.loads(next((tmp_path / "s" / "logs" / "shards").glob("*.json")).read_text())
    for (_, r), pts in zip(runs.iterrows(), side["paths"], strict=True):
        length = sum(
            float(np.linalg.norm(np.subtract(a, b))) for a, b in zip(pts[:-1], pts[1:], strict=True)
        )
        assert r["solution_length"] == pytest.approx(length, rel=1e-5)
        assert r["planner_solution_length"] >= r["solution_length"] - 1e-6  # the raw one
        assert r["solution_length"] == pytest.approx(r["first_solution_length"], rel=1e-5)


def test_progress_row_at_an_event_carries_its_cost():
    """Event times are rounded to 1e-9 s in the log; the event's own row has its cost."""
    from uavbench.benchmark.instrument import RunRecord
    from uavbench.benchmark.worker import _progress_rows

    rec = RunRecord(events=[(0.000700673001119867, 12.5), (0.0021, 11.0)], solve_time=0.003)
    rows = _progress_rows(rec, 0.001, 0.003)
    by_time = {float(r["time REAL"]): r["best cost REAL"] for r in rows}
    assert by_time[round(0.000700673001119867, 9)] == "12.5"
    # the grid: 50 even steps of 60 µs to the horizon; 720 µs is the first after the event
    assert by_time[0.0] == "" and by_time[0.00072] == "12.5" and by_time[0.0021] == "11.0"
