"""Declared parameters: validation, CLI strings, the log record; stats keys; plan --plot."""

from __future__ import annotations

import json
import math

import pytest

from uavbench.benchmark.world import default_world
from uavbench.planners import STAT_KEYS, Param, allocate, apply_params

OURS = ("PRRTstar", "BDIPRRTstar", "BiTRRT", "BiTRRTclearance", "BDIPRRTstar+greedy")


@pytest.fixture(scope="module")
def problem():
    from uavbench.benchmark.ompl_setup import build_problem

    p = build_problem(default_world("dense2d"))
    yield p
    p.close()


def test_param_parse_and_range():
    p = Param("k_e", float, 1.3, low=1.0, low_open=True)
    assert p.parse("1.5") == 1.5
    with pytest.raises(ValueError, match=r"param 'k_e': must be \(1.0, inf\]"):
        p.parse("1.0")
    with pytest.raises(ValueError, match="k_e"):
        p.parse("abc")
    q = Param("n", int, 3, low=0)
    assert q.parse("7") == 7
    with pytest.raises(ValueError, match="an integer"):
        q.parse(2.5)
    b = Param("anytime", bool, False)
    assert b.parse("true") is True and b.parse("off") is False
    with pytest.raises(ValueError, match="true or false"):
        b.parse("maybe")
    c = Param("mode", str, "a", choices=("a", "b"))
    with pytest.raises(ValueError, match="one of a, b"):
        c.parse("z")


@pytest.mark.parametrize("name", OURS)
def test_every_planner_declares_seed_and_records_all(name, problem):
    planner = allocate(name, problem.si)
    rec = planner.params_record()
    assert "seed" in rec and rec["seed"].isdigit()
    assert all(isinstance(v, str) for v in rec.values())
    planner.set_param("seed", "42")
    assert planner.params_record()["seed"] == "42"


def test_set_param_errors_name_the_parameter(problem):
    planner = allocate("BDIPRRTstar", problem.si)
    with pytest.raises(ValueError, match="'shell_p'.*\\[0.0, 0.999\\]"):
        planner.set_param("shell_p", "1.5")
    with pytest.raises(ValueError, match="no parameter 'bogus'"):
        planner.set_param("bogus", 1)
    apply_params(planner, {"k_e": "1.5", "attractor": "goal", "anytime": "false"})
    rec = planner.params_record()
    assert (rec["k_e"], rec["attractor"], rec["anytime"]) == ("1.5", "goal", "false")


def test_greedy_wrapper_forwards_parameters(problem):
    planner = allocate("BDIPRRTstar+greedy", problem.si)
    planner.set_param("k_e", "1.4")
    planner.set_param("greedy_probe_spacing", "0")
    rec = planner.params_record()
    assert rec["k_e"] == "1.4" and rec["greedy_probe_spacing"] == "0.0"
    cpp = allocate("RRTConnect+greedy", problem.si)
    cpp.set_param("range", "5")
    cpp.set_param("seed", "9")
    assert cpp.inner.getRange() == 5.0
    assert cpp.params_record()["range"] == "5" and cpp.params_record()["seed"] == "9"


@pytest.mark.parametrize("name", [*OURS, "RRTConnect+greedy"])
def test_stats_keys_after_solve(name, problem, helpers):
    planner = allocate(name, problem.si, {"seed": 1})
    res = helpers.solve_once(problem, planner, 2.0)
    st = planner.stats()
    assert res["exact"]
    assert set(STAT_KEYS) <= set(st)
    assert all(isinstance(v, int | float) for v in st.values())
    assert st["first_solution_time"] > 0 and math.isfinite(st["first_solution_length"])
    assert st["path_points_raw"] >= st["path_points_greedy"] >= 2
    prog = planner.progress()
    assert prog and prog[0][0] > 0


def test_first_solution_planner_counts_its_checks(problem, helpers):
    planner = allocate("BDIPRRTstar", problem.si, {"seed": 1})
    problem.checker.reset_counters()
    helpers.solve_once(problem, planner, 2.0)
    st = planner.stats()
    c = problem.checker.counters()
    # every check the planner made went through OMPL into the problem's checker
    assert st["segment_checks"] == c["segment_checks"]
    assert st["state_checks"] <= c["state_checks"]
    assert st["samples"] >= st["samples_rejected_bounds"] + st["samples_rejected_collision"]
    assert st["graph_states"] == st["nodes_a"] + st["nodes_b"]


@pytest.mark.parametrize("cli_world", [[], ["--world", "dense2d"]])
def test_cli_plan_with_plot(tmp_path, cli_world):
    from uavbench.cli import main

    out = tmp_path / "p.json"
    png = tmp_path / "p.png"
    code = main(
        [
            "plan",
            *cli_world,
            "--planner",
            "BDIPRRTstar+greedy",
            "--time",
            "2",
            "--planner-seed",
            "3",
            "--param",
            "k_e=1.3",
            "--out",
            str(out),
            "--plot",
            str(png),
        ]
    )
    assert code == 0
    data = json.loads(out.read_text())
    assert data["solved"] and data["exactly_valid"]
    assert (
        data["planner_stats"]["path_points_greedy"] == len(data["waypoints"])
        or data["goal_appended"]
    )
    assert png.stat().st_size > 10_000
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_bad_param_is_input_error(tmp_path, capsys):
    from uavbench.cli import main

    code = main(
        [
            "plan",
            "--planner",
            "BDIPRRTstar",
            "--time",
            "1",
            "--param",
            "k_e=0.5",
            "--out",
            str(tmp_path / "x.json"),
        ]
    )
    assert code == 2
    assert "k_e" in capsys.readouterr().err
