"""``uavbench compare`` and the sensitivity figures: matching, verdicts, outputs, exit codes.

The sweeps are real (``uavbench bench`` on a small generated world). A and B run at the
same time, so machine load — which moves wall times — falls on both alike; their planners
have the same seeds, so first-solution planners even return identical paths.
"""

import json
import shutil
import sqlite3
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as sps

from uavbench.benchmark import compare as cmp
from uavbench.benchmark import sensitivity as sens
from uavbench.benchmark.report import load_runs
from uavbench.cli import main

HERE = Path(__file__).resolve().parent
PLANNERS = ["RRTConnect", "RRTstar", "BDIPRRTstar+greedy[k_e=1.1]", "BDIPRRTstar+greedy[k_e=2.0]"]
RUNS = 10
TIME_S = 5.0  # a safety cap: the budget ends every anytime run
#: checks per run (RRT* reaches it in about 0.1 s here)
BUDGET = 8000
#: The planted regression: RRTstar's steering range cut from its automatic ~29 m to 0.5 m
#: under the same name, as a changed default would be (measured on this world: half the
#: runs fail and solved paths are 1.2x longer).
BAD_RANGE_M = 0.5


def _toml(path: Path, planners: list[str], extra: str = "") -> Path:
    names = ", ".join(f'"{p}"' for p in planners)
    path.write_text(
        f"planners = [{names}]\nruns = {RUNS}\ntime = {TIME_S}\nseeds = [0]\ncylinders = 60\n"
        f"budget_checks = {BUDGET}\n" + extra
    )
    return path


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    """A and B: the same sweep, same seeds; C: RRTstar with a bad range, same name."""
    root = tmp_path_factory.mktemp("compare")
    full = _toml(root / "full.toml", PLANNERS)
    short = _toml(root / "bad.toml", ["RRTstar"], f"[params.RRTstar]\nrange = {BAD_RANGE_M}\n")
    # one after the other: sweeps run side by side on 2 cores get unequal shares of the CPU,
    # and their times differ for that alone (measured: B's BDIP-RRT* first solutions came
    # out 0.55x A's, every run of B faster); under a check budget every other metric is
    # the same whatever the load
    procs = {}
    for name, cfg in (("a", full), ("b", full), ("c", short)):
        procs[name] = p = subprocess.run(
            [sys.executable, "-m", "uavbench", "bench", "--config", cfg, "--out", root / name]
            + ["--no-report"],
            capture_output=True,
            text=True,
            cwd=root,
            timeout=600,
        )
        assert p.returncode == 0, f"sweep {name}: {p.stderr}"
    return {name: root / name / "benchmark.db" for name in procs}


def _compare(a, b, out, *extra):
    code = main(["compare", str(a), str(b), "--out", str(out), *map(str, extra)])
    return code


def _rows(out: Path) -> list[dict]:
    return json.loads((out / "compare.json").read_text())["rows"]


def test_same_seeds_and_settings_give_no_verdict(sweeps, tmp_path, capsys):
    out = tmp_path / "same"
    assert _compare(sweeps["a"], sweeps["b"], out) == 0
    captured = capsys.readouterr()
    assert captured.err == ""  # same machine, same settings: no warning
    rows = _rows(out)
    assert {(r["planner"], r["metric"]) for r in rows} == {
        (p, m) for p in PLANNERS for m in cmp.METRICS
    }
    assert [r for r in rows if r["verdict"] != "same"] == []
    for r in rows:
        assert set(r) >= {"experiment", "planner", "metric", "a", "b", "p_holm", "a12", "verdict"}
        assert 0.0 <= r["a12"] <= 1.0 and r["p_holm"] >= r["p"]
        # no warnings; only runs that went to the budget (RRT* always) get the checks note
        anytime = r["planner"] == "RRTstar" and r["metric"] == "checks"
        assert r["flags"] in ([], [cmp.BUDGET_CHECKS_FLAG])
        assert bool(r["flags"]) <= (r["metric"] == "checks") and bool(r["flags"]) >= anytime
    # identical seeds: first-solution planners return the very same paths
    length = next(r for r in rows if r["planner"] == "RRTConnect" and r["metric"] == "final_length")
    assert length["a"] == length["b"] and length["diff"] == 0.0
    html = (out / "compare.html").read_text()
    assert html.count("data:image/png;base64,") >= 3 and 'src="forest' not in html
    for png in ("forest", "ecdf", "cost_time"):
        assert len(list(out.glob(f"{png}_*.png"))) == 1


def test_planted_regression_is_worse_on_final_length(sweeps, tmp_path, capsys):
    out = tmp_path / "regression"
    assert _compare(sweeps["a"], sweeps["c"], out) == 0
    assert capsys.readouterr().err == ""  # same machine and limits: nothing to warn about
    rows = {r["metric"]: r for r in _rows(out)}
    assert {r["planner"] for r in _rows(out)} == {"RRTstar"}  # the only planner C has
    length = rows["final_length"]
    assert length["verdict"] == "worse", length
    assert length["a12"] < 0.5 and length["p_holm"] < cmp.ALPHA
    # strict JSON: an infinite median (more than half the runs failed) is null; else B's
    # median is the longer one
    a, b = length["a"], length["b"]
    assert b["failed"] >= a["failed"] == 0
    assert (b["median"] is None and length["diff"] is None) or length["diff"] > 0
    assert rows["final_length"]["flags"] == [] and rows["checks"]["flags"] == [
        cmp.BUDGET_CHECKS_FLAG
    ]
    doc = json.loads((out / "compare.json").read_text())
    assert set(doc["matched"][0]["only_a"]) == set(PLANNERS) - {"RRTstar"}
    # the changed setting is named beside the verdict
    assert f"range 28.9137 → {BAD_RANGE_M}" in (out / "compare.md").read_text()


def test_warnings_flag_time_but_not_effort(sweeps, tmp_path, capsys):
    """Another machine, uavbench version and time limit: times flagged, checks not."""
    (tmp_path / "b").mkdir()
    db = tmp_path / "b" / "benchmark.db"
    shutil.copy(sweeps["b"], db)
    config = json.loads((sweeps["b"].parent / "config.json").read_text())
    config["versions"]["uavbench"] = "9.9.9"
    (db.parent / "config.json").write_text(json.dumps(config))
    with sqlite3.connect(db) as conn:
        conn.execute("UPDATE experiments SET timelimit = 0.5, cpuinfo = 'Model name: Zilog Z80'")
    out = tmp_path / "out"
    assert _compare(sweeps["a"], db, out) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(e.startswith("uavbench compare: warning: ") for e in err)
    joined = "\n".join(err)
    for needle in (
        "uavbench version differs: A 0.1.0, B 9.9.9",
        "Zilog Z80",
        f"{TIME_S:g} s, B 0.5 s",
    ):
        assert needle in joined
    rows = _rows(out)
    for r in rows:
        differs = [
            f for f in r["flags"] if f not in (cmp.CLOCK_CHECKS_FLAG, cmp.BUDGET_CHECKS_FLAG)
        ]
        assert bool(differs) == (r["metric"] != "checks"), r
    assert "Warnings" in (out / "compare.md").read_text()
    # a different check budget makes effort setup-dependent too
    with sqlite3.connect(db) as conn:  # the parameters' side table of our databases
        conn.execute("UPDATE experimentParameters SET budget_checks = 5000")
    res = cmp.compare_databases(sweeps["a"], db)
    assert len(res.warnings) == 4
    assert res.warnings[-1] == f"check budget differs: A {BUDGET}, B 5000"
    assert all(r.flags for r in res.rows)


def test_map_pairs_renamed_planners(sweeps):
    old, new = PLANNERS[2], PLANNERS[3]
    res = cmp.compare_databases(
        sweeps["a"], sweeps["b"], mapping=cmp.parse_mapping([f"{old}={new}"])
    )
    mapped = [r for r in res.rows if r.planner == old]
    assert len(mapped) == len(cmp.METRICS) and all(r.planner_b == new for r in mapped)
    # B's k_e=2.0 is taken by the mapping: A's own k_e=2.0 has no partner left
    assert not [r for r in res.rows if r.planner == new]
    assert res.to_json()["matched"][0]["only_b"] == [old]


def test_sensitivity_figure_of_a_swept_parameter(sweeps, tmp_path):
    runs = load_runs(sweeps["a"])
    found = sens.find_sweeps(runs["planner"])
    assert [(s.base, s.parameter, s.values) for s in found] == [
        ("BDIPRRTstar+greedy", "k_e", ("1.1", "2.0"))
    ]
    table = sens.sensitivity_table(runs, found[0])
    for _, row in table.iterrows():
        r = runs[runs["planner"] == row["label"]]
        assert row["n"] == RUNS and row["successes"] == int(r["ok"].sum())
        ci = sps.binomtest(int(row["successes"]), int(row["n"])).proportion_ci(method="wilson")
        assert row["success_lo"] == pytest.approx(ci.low, abs=1e-9)
        assert row["success_hi"] == pytest.approx(ci.high, abs=1e-9)
        assert row["length"] == pytest.approx(float(np.median(r["length"])))
        assert row["length_lo"] <= row["length"] <= row["length_hi"]
        checks = r["state_checks"] + r["segment_checks"]
        assert row["checks"] == pytest.approx(float(np.median(checks)))
    paths = sens.sensitivity_figures(runs, tmp_path / "figs")
    assert [p.name for p in paths] == ["sensitivity_BDIPRRTstar_greedy_k_e.png"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sens.sensitivity_figures(runs[runs["planner"] == "RRTstar"], tmp_path / "none") == []
    assert not (tmp_path / "none").exists()


def test_find_sweeps_on_a_grid():
    labels = [f"X[a={a},b={b}]" for a in (1, 2, 3) for b in ("u", "v")] + ["X", "Y[a=1]"]
    found = {(s.parameter, s.fixed): s for s in sens.find_sweeps(labels)}
    assert set(found) == {
        ("a", (("b", "u"),)),
        ("a", (("b", "v"),)),
        ("b", (("a", "1"),)),
        ("b", (("a", "2"),)),
        ("b", (("a", "3"),)),
    }
    s = found[("a", (("b", "v"),))]
    assert s.numeric and s.values == ("1", "2", "3") and s.labels[0] == "X[a=1,b=v]"
    assert not found[("b", (("a", "1"),))].numeric


def _move_parameters_to_side_table(db: Path, layout: str) -> None:
    """Rewrite ``db`` with its experiment parameters in a side table (both layouts)."""
    with sqlite3.connect(db) as conn:
        params = cmp.experiment_parameters(conn)
        conn.execute("DROP TABLE IF EXISTS experimentParameters")  # our own layout
        cols = [r[1] for r in conn.execute("PRAGMA table_info(experiments)")]
        for c in cols:
            if c not in cmp.OMPL_EXPERIMENT_COLUMNS:
                conn.execute(f'ALTER TABLE experiments DROP COLUMN "{c}"')
        if layout == "long":
            conn.execute("CREATE TABLE experimentParameters (experimentid, name, value, type)")
            conn.executemany(
                "INSERT INTO experimentParameters VALUES (?, ?, ?, 'TEXT')",
                [(e, k, str(v)) for e, d in params.items() for k, v in d.items()],
            )
        else:
            keys = sorted({k for d in params.values() for k in d})
            conn.execute(
                "CREATE TABLE experiment_parameters (experiment_id, " + ", ".join(keys) + ")"
            )
            marks = ", ".join("?" * (len(keys) + 1))
            for e, d in params.items():
                conn.execute(
                    f"INSERT INTO experiment_parameters VALUES ({marks})",
                    [e, *(d.get(k) for k in keys)],
                )


@pytest.mark.parametrize("layout", ["long", "wide"])
def test_parameters_in_a_side_table(sweeps, tmp_path, layout):
    db = tmp_path / "side.db"
    shutil.copy(sweeps["b"], db)
    with sqlite3.connect(sweeps["b"]) as conn:
        before = cmp.experiment_parameters(conn)
    assert before and all(d.get("cylinders") == 60 for d in before.values())
    _move_parameters_to_side_table(db, layout)
    with sqlite3.connect(db) as conn:
        assert cmp.experiment_parameters(conn) == before
    res = cmp.compare_databases(sweeps["a"], db)
    assert len(res.rows) == len(PLANNERS) * len(cmp.METRICS)
    # a different world parameter stops the match: nothing to compare, nothing written
    with sqlite3.connect(db) as conn:
        if layout == "long":
            conn.execute("UPDATE experimentParameters SET value='61' WHERE name='cylinders'")
        else:
            conn.execute("UPDATE experiment_parameters SET cylinders=61")
    out2 = tmp_path / "out2"
    assert _compare(sweeps["a"], db, out2) == 2
    assert not out2.exists()


def test_cost_against_effort_when_progress_records_checks(sweeps, tmp_path):
    for name in ("a", "b"):  # our harness writes a cumulative check count per progress row
        with sqlite3.connect(sweeps[name]) as conn:
            cols = [r[1] for r in conn.execute("PRAGMA table_info(progress)")]
            assert "checks" in cols
            assert conn.execute("SELECT MAX(checks) FROM progress").fetchone()[0] > 0
    out = tmp_path / "out"
    assert _compare(sweeps["a"], sweeps["b"], out) == 0
    figs = sorted(p.name.split("_")[0] + "_" + p.name.split("_")[1] for p in out.glob("*.png"))
    assert "cost_checks" in figs
    assert "collision checks" in (out / "compare.md").read_text()


def _plain_db(path: Path, seed: int, time_s: float = 0.2) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, str(HERE / "ompl_plain.py"), str(path), "--time", str(time_s)]
        + ["--runs", "8", "--seed", str(seed)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    """Two databases written by OMPL alone (its Benchmark and readBenchmarkLog)."""
    root = tmp_path_factory.mktemp("plain")
    procs = {n: _plain_db(root / f"{n}.db", seed) for n, seed in (("a", 3), ("b", 4))}
    for n, p in procs.items():
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, f"plain {n}: {err}"
        assert err == ""
    return {n: root / f"{n}.db" for n in procs}


def test_compare_databases_written_by_plain_ompl(plain, tmp_path, capsys):
    with sqlite3.connect(plain["a"]) as conn:  # really OMPL's own schema, none of ours
        cols = {r[1] for r in conn.execute("PRAGMA table_info(runs)")}
    assert "first_solution_time" not in cols and "state_checks" not in cols
    out = tmp_path / "plain"
    assert _compare(plain["a"], plain["b"], out) == 0
    assert capsys.readouterr().err == ""
    doc = json.loads((out / "compare.json").read_text())
    assert {r["metric"] for r in doc["rows"]} == {"success", "first_solution_time", "final_length"}
    assert any("not recorded" in n for n in doc["notes"])
    assert {r["planner"] for r in doc["rows"]} == {"RRTConnect", "RRTstar"}
    assert all(r["verdict"] == "same" for r in doc["rows"])
    rrtstar = next(
        r for r in doc["rows"] if r["planner"] == "RRTstar" and r["metric"] == "final_length"
    )
    assert rrtstar["a"]["n"] == 8 and rrtstar["a"]["failed"] == 0
    # RRTConnect's paths are far from RRT*'s after 0.2 s of optimisation: a renamed
    # planner that got worse is found (through --map, on OMPL's columns only)
    res = cmp.compare_databases(plain["a"], plain["b"], mapping={"RRTstar": "RRTConnect"})
    rows = {r.metric: r for r in res.rows}
    assert (
        rows["final_length"].verdict == "worse" and rows["final_length"].planner_b == "RRTConnect"
    )


def test_nothing_matches_exits_2_and_writes_nothing(plain, sweeps, tmp_path, capsys):
    out = tmp_path / "out"
    assert _compare(plain["a"], sweeps["a"], out) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "nothing to compare" in err[0]
    assert not out.exists()


def test_bad_input_exits_2(sweeps, tmp_path, capsys):
    a = sweeps["a"]
    not_sqlite = tmp_path / "text.db"
    not_sqlite.write_text("hello\n" * 100)
    empty = tmp_path / "empty.db"
    sqlite3.connect(empty).close()
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    cases = [
        ([tmp_path / "missing.db", a, "--out", tmp_path / "o1"], "no such database"),
        ([a, not_sqlite, "--out", tmp_path / "o2"], "not an SQLite database"),
        ([empty, a, "--out", tmp_path / "o3"], "not an OMPL benchmark database"),
        ([a, a, "--out", a_file], "not a directory"),
        ([a, a, "--out", a_file / "sub"], "cannot create"),
        ([a, a, "--out", tmp_path / "o4", "--map", "NoSuch=RRTstar"], "no planner 'NoSuch'"),
        ([a, a, "--out", tmp_path / "o5", "--map", "RRTstar"], "expected OLD=NEW"),
    ]
    for args, needle in cases:
        assert main(["compare", *map(str, args)]) == 2, args
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and needle in err[0], (args, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file", "empty.db", "text.db"]


#: Two 4000-replicate Monte Carlo estimates of one percentile differ by about 0.004 (sd).
PERCENTILE_ATOL = 0.012


@pytest.mark.parametrize("statistic", ["median", "mean"])
def test_bootstrap_interval_matches_scipy(statistic):
    """Our bounds are the 2.5 and 97.5 percentiles of scipy's own bootstrap distribution.

    Medians of resamples take few distinct values (atoms), so the check is on
    probabilities: P(D < lo) <= 2.5 % <= P(D <= lo), likewise at 97.5 %.
    """
    rng = np.random.default_rng(7)
    if statistic == "median":
        a, b = rng.lognormal(0.0, 0.4, 40), rng.lognormal(0.3, 0.4, 35)
    else:
        a, b = (rng.random(30) < 0.6).astype(float), (rng.random(25) < 0.8).astype(float)
    stat = np.median if statistic == "median" else np.mean
    ours = cmp.bootstrap_difference(a, b, statistic, np.random.default_rng(1), n_boot=4000)
    dist = sps.bootstrap(
        (b, a),
        lambda y, x, axis=-1: stat(y, axis=axis) - stat(x, axis=axis),
        n_resamples=4000,
        method="percentile",
        rng=np.random.default_rng(2),
    ).bootstrap_distribution
    assert ours["diff"] == pytest.approx(stat(b) - stat(a))
    lo, hi = ours["diff_ci"]
    for bound, q in ((lo, 0.025), (hi, 0.975)):
        assert np.mean(dist < bound) <= q + PERCENTILE_ATOL
        assert np.mean(dist <= bound) >= q - PERCENTILE_ATOL


def test_bootstrap_with_censored_medians():
    more_than_half_failed = np.array([1.0] * 3 + [np.inf] * 6)
    res = cmp.bootstrap_difference(
        np.ones(9), more_than_half_failed, "median", np.random.default_rng(0)
    )
    assert res["diff"] == np.inf and res["ratio"] == np.inf
    both = cmp.bootstrap_difference(
        more_than_half_failed, more_than_half_failed, "median", np.random.default_rng(0)
    )
    assert both["diff"] is None and both["diff_ci"] is None  # inf - inf: undefined


def test_labels_and_mapping_parsing():
    assert cmp.canonical_label("X[b=2,a=1.50]") == cmp.canonical_label("X[a=1.5,b=2.0]")
    assert cmp.canonical_label("X[a=1]") != cmp.canonical_label("X[a=2]")
    assert cmp.parse_mapping(["X[k=1]=X[k=2]", "A = B"]) == {"X[k=1]": "X[k=2]", "A": "B"}
    for bad in (["X"], ["=B"], ["A="], ["A=B", "A=C"]):
        with pytest.raises(cmp.CompareError):
            cmp.parse_mapping(bad)
    assert cmp.verdict(0.01, 0.8) == "better" and cmp.verdict(0.01, 0.2) == "worse"
    assert cmp.verdict(0.2, 0.9) == "same"
