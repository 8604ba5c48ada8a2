"""Declared parameters: validation, CLI strings, the log record, the README's tables;
extreme values; stats keys; plan --plot."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest
from ompl import base as ob

from uavbench.benchmark.world import default_world
from uavbench.planners import (
    SEED_MAX,
    STAT_KEYS,
    BDIPRRTstar,
    BiTRRT,
    GreedyPlanner,
    Param,
    PRRTstar,
    allocate,
    apply_params,
    params_table,
)

#: (registry name used to run it, class) for each of our planner classes
CLASSES = (
    ("PRRTstar", PRRTstar),
    ("BDIPRRTstar", BDIPRRTstar),
    ("BiTRRT", BiTRRT),
    ("BDIPRRTstar+greedy", GreedyPlanner),
)
ALL_PARAMS = [(run, p) for run, cls in CLASSES for p in cls.declared_params()]
NUMERIC = [(run, p) for run, p in ALL_PARAMS if p.kind in (int, float)]
README = Path(__file__).resolve().parents[2] / "planners" / "README.md"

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
    with pytest.raises(ValueError, match=r"param 'k_e': must be \(1.0, inf\)"):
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


def _refused(param: Param, value) -> None:
    msg = f"param '{param.name}': must be {re.escape(param.range_text())}, got"
    with pytest.raises(ValueError, match=msg):
        param.parse(value)


@pytest.mark.parametrize(("run", "param"), NUMERIC, ids=lambda x: getattr(x, "name", x))
def test_non_finite_values_refused_unless_meaningful(run, param):
    for bad in ("nan", math.nan, True, "1e400" if param.kind is int else 10**400):
        _refused(param, bad)
    for text, value in (("inf", math.inf), ("-inf", -math.inf)):
        low_ok = value > 0 or param.low is None
        high_ok = value < 0 or param.high is None
        if param.kind is float and param.allow_inf and low_ok and high_ok:
            assert param.parse(text) == value == param.parse(value)
        else:
            _refused(param, text)
            _refused(param, value)
    if param.allow_inf:  # infinity is allowed only where the declaration says what it means
        assert "inf" in param.description


def test_k_e_and_rgd_step_refuse_inf(problem):
    planner = allocate("BDIPRRTstar", problem.si)
    with pytest.raises(ValueError, match=r"param 'k_e': must be \(1.0, inf\), got inf"):
        planner.set_param("k_e", "inf")
    with pytest.raises(ValueError, match=r"param 'rgd_step': must be \(0.0, inf\), got inf"):
        planner.set_param("rgd_step", math.inf)
    with pytest.raises(ValueError, match=r"param 'range': must be \(0.0, 10000.0\]"):
        planner.set_param("range", "1e5")


def test_seed_range():
    seed = next(p for p in PRRTstar.declared_params() if p.name == "seed")
    assert seed.parse(str(SEED_MAX)) == SEED_MAX == 2**64 - 1
    assert seed.parse("none") is None
    for bad in (SEED_MAX + 1, -1, "2.5", 2.5):
        _refused(seed, bad)


def _extremes(param: Param) -> list:
    """The smallest and the largest value the declaration allows (finite stand-ins)."""
    big = param.high if param.high is not None else (10**12 if param.kind is int else 1e300)
    if param.low is None:
        small = -big
    elif param.low_open:
        small = param.low + 1 if param.kind is int else math.nextafter(param.low, math.inf)
    else:
        small = param.low
    return [small, big]


@pytest.mark.parametrize(
    ("run", "param"),
    [(r, p) for r, p in NUMERIC if p.name != "seed"],
    ids=lambda x: getattr(x, "name", x),
)
def test_extreme_allowed_values_never_crash(run, param, problem):
    # effort-bounded: 300 checks or 400 iterations (an ellipse far larger than the
    # bounds draws no in-bounds sample, so it makes no checks)
    chk = problem.checker
    for value in _extremes(param):
        planner = allocate(run, problem.si, {"seed": 2, param.name: value})
        problem.ss.clear()
        problem.ss.setPlanner(planner)
        problem.ss.setup()
        chk.reset_counters()
        calls = [0]

        def stop(calls=calls) -> bool:
            calls[0] += 1
            return calls[0] > 400 or chk.state_checks + chk.segment_checks >= 300

        st = planner.solve(ob.PlannerTerminationCondition(stop))
        assert planner.last_error is None, (param.name, value, planner.last_error)
        assert st.getStatus() != ob.PlannerStatus.CRASH
    problem.ss.clear()


def _readme_table(heading: str) -> list[str]:
    lines = README.read_text(encoding="utf-8").splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith(f"### {heading}"))
    table = []
    for line in lines[i + 1 :]:
        if line.startswith("|"):
            table.append(line)
        elif table:
            break
    return table


@pytest.mark.parametrize(
    ("heading", "cls"), [(c.NAME if c is not GreedyPlanner else "X+greedy", c) for _, c in CLASSES]
)
def test_readme_parameter_tables_match_declarations(heading, cls):
    assert _readme_table(heading) == params_table(cls.declared_params()).splitlines()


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


@pytest.mark.parametrize("bad", ["k_e=0.5", "k_e=inf", "rgd_step=inf", "rgd_step=nan"])
def test_cli_bad_param_is_input_error(bad, tmp_path, capsys):
    from uavbench.cli import main

    code = main(
        [
            "plan",
            "--planner",
            "BDIPRRTstar",
            "--time",
            "1",
            "--param",
            bad,
            "--out",
            str(tmp_path / "x.json"),
        ]
    )
    assert code == 2
    err = capsys.readouterr().err
    assert f"param '{bad.split('=')[0]}'" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.json").exists()
