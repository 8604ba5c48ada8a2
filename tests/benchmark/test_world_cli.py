"""``uavbench world``: bad input gives exit 2, one stderr line and no file; edge worlds work."""

import json
import math

import pytest

from uavbench.benchmark.collision import ExactChecker
from uavbench.benchmark.world import MAX_CYLINDERS, default_world, load_world, world_to_dict
from uavbench.cli import main


def run_cli(*args) -> int:
    try:
        return main([str(a) for a in args])
    except SystemExit as exc:  # argparse's errors exit through the parser
        return int(exc.code)


BAD = [
    ("--cylinders", 10_000_000),
    ("--cylinders", MAX_CYLINDERS + 1),
    ("--cylinders", "9" * 5000),
    ("--cylinders", -4),
    ("--seed", 2**63),
    ("--size", "0,100,30"),
    ("--size", "1e308,100,30"),
    ("--size", "nan,100,30"),
    ("--size", "100,100"),
    ("--size", "a,b,c"),
    ("--dim", 2, "--size", "100,100,30"),
]


@pytest.mark.parametrize("args", BAD, ids=lambda a: " ".join(map(str, a))[:40])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, monkeypatch, capsys, args):
    monkeypatch.chdir(tmp_path)
    code = run_cli("world", *args, "--out", tmp_path / "w.json")
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and "error" in err, err
    assert list(tmp_path.iterdir()) == []


def test_obstacle_free_world_is_written_and_checks_work(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "free.json"
    assert run_cli("world", "--cylinders", 0, "--out", out) == 0
    w = load_world(out)
    assert w.cylinders == ()
    ex = ExactChecker(w)
    assert ex.is_valid(w.start) and ex.segment_valid(w.start, w.goal)
    assert ex.clearance(w.start) == math.inf and ex.path_clearance([w.start, w.goal]) == math.inf


def test_sized_world_is_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "city.json"
    assert run_cli("world", "--cylinders", 300, "--size", "400,300,40", "--out", out) == 0
    w = load_world(out)
    assert w.high == (400.0, 300.0, 40.0) and len(w.cylinders) == 300
    assert "dense300_400x300x40" in capsys.readouterr().out


def test_plan_refuses_start_on_goal_and_a_goal_region_holding_the_start(
    tmp_path, monkeypatch, capsys
):
    monkeypatch.chdir(tmp_path)
    d = world_to_dict(default_world())
    d["goal"] = list(d["start"])
    (tmp_path / "same.json").write_text(json.dumps(d))
    cases = [
        (("--world", "same.json"), "goal: must be more than 0.5 m from start"),
        (("--goal-tolerance", 100), "goal_tolerance: must be below the start-goal distance"),
    ]
    for args, needle in cases:
        code = run_cli("plan", "--planner", "RRTConnect", "--time", 1, *args, "--out", "p.json")
        err = capsys.readouterr().err
        assert code == 2 and len(err.strip().splitlines()) == 1 and needle in err, err
        assert not (tmp_path / "p.json").exists()
