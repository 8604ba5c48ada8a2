"""``uavbench world`` and ``uavbench plan``: outputs, exit codes, no noise, nothing half-written."""

import json
import math
import subprocess
import sys

import pytest

from uavbench.benchmark.collision import FCLChecker
from uavbench.benchmark.world import (
    Cylinder,
    CylinderWorld,
    default_world,
    load_world,
    save_world,
    world_to_dict,
)


def uavbench(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "uavbench", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=120,
    )


def test_world_command_writes_a_loadable_world(tmp_path):
    out = tmp_path / "w.json"
    proc = uavbench("world", "--seed", 4, "--cylinders", 100, "--out", out, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    w = load_world(out)
    assert len(w.cylinders) == 100 and w.seed == 4
    out2 = tmp_path / "d.json"
    assert uavbench("world", "--dim", "2", "--out", out2, cwd=tmp_path).returncode == 0
    assert load_world(out2).dim == 2


def test_plan_on_default_world(tmp_path):
    out = tmp_path / "path.json"
    proc = uavbench(
        "plan",
        "--planner",
        "RRTConnect",
        "--time",
        2,
        "--planner-seed",
        3,
        "--out",
        out,
        cwd=tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""  # no nanobind leak warnings, no OMPL chatter
    assert sorted(p.name for p in tmp_path.iterdir()) == ["path.json"]  # no .console files
    res = json.loads(out.read_text())
    for key in (
        "planner",
        "solved",
        "waypoints",
        "length_m",
        "planning_time_s",
        "state_checks",
        "segment_checks",
        "world",
    ):
        assert key in res
    assert res["solved"] is True and res["planner"] == "RRTConnect"
    w = default_world()
    assert res["waypoints"][0] == list(w.start) and res["waypoints"][-1] == list(w.goal)
    assert FCLChecker(w).path_valid(res["waypoints"])
    assert res["length_m"] >= w.straight_line_m
    assert res["segment_checks"] > 0
    assert res["world"] == "dense250"


def test_plan_without_solution_exits_1_and_writes_solved_false(tmp_path):
    # the goal is enclosed by a ring of touching cylinders
    angles = [i * 2 * math.pi / 12 for i in range(12)]
    ring = tuple(Cylinder(15 + 3 * math.cos(a), 15 + 3 * math.sin(a), 1.2) for a in angles)
    w = CylinderWorld((0, 0), (30, 30), ring, (2, 2), (15, 15))
    wf = tmp_path / "walled.json"
    save_world(w, wf)
    out = tmp_path / "p.json"
    proc = uavbench(
        "plan", "--world", wf, "--planner", "RRTConnect", "--time", 0.3, "--out", out, cwd=tmp_path
    )
    assert proc.returncode == 1, proc.stderr
    res = json.loads(out.read_text())
    assert res["solved"] is False


def _bad_world_file(tmp_path, mutate):
    d = world_to_dict(default_world())
    mutate(d)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d))
    return p


BAD_INPUTS = {
    "unknown planner": lambda t: ["--planner", "NoSuchPlanner", "--time", 1],
    "zero time": lambda t: ["--planner", "RRTConnect", "--time", 0],
    "negative time": lambda t: ["--planner", "RRTConnect", "--time", -1],
    "nan time": lambda t: ["--planner", "RRTConnect", "--time", "nan"],
    "missing world file": lambda t: [
        "--world",
        t / "nope.json",
        "--planner",
        "RRTConnect",
        "--time",
        1,
    ],
    "start in collision": lambda t: [
        "--world",
        _bad_world_file(
            t,
            lambda d: d.__setitem__("start", [d["cylinders"][0]["x"], d["cylinders"][0]["y"], 5.0]),
        ),
        "--planner",
        "RRTConnect",
        "--time",
        1,
    ],
    "goal outside bounds": lambda t: [
        "--world",
        _bad_world_file(t, lambda d: d.__setitem__("goal", [75, 75, 31])),
        "--planner",
        "RRTConnect",
        "--time",
        1,
    ],
    "malformed json": lambda t: [
        "--world",
        (t / "m.json", (t / "m.json").write_text("{"))[0],
        "--planner",
        "RRTConnect",
        "--time",
        1,
    ],
    "negative radius": lambda t: [
        "--world",
        _bad_world_file(t, lambda d: d["cylinders"][3].__setitem__("radius", -2)),
        "--planner",
        "RRTConnect",
        "--time",
        1,
    ],
    "bad param": lambda t: ["--planner", "RRTConnect", "--time", 1, "--param", "nosuch=3"],
    "world and seed": lambda t: [
        "--world",
        "dense250",
        "--seed",
        3,
        "--planner",
        "RRTConnect",
        "--time",
        1,
    ],
}


@pytest.mark.parametrize("case", sorted(BAD_INPUTS))
def test_bad_input_exits_2_with_one_line_and_no_file(tmp_path, case):
    args = BAD_INPUTS[case](tmp_path)
    out = tmp_path / "out.json"
    proc = uavbench("plan", *args, "--out", out, cwd=tmp_path)
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "error" in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr
    assert not out.exists()


def test_world_command_bad_input(tmp_path):
    proc = uavbench("world", "--seed", -1, "--out", tmp_path / "w.json", cwd=tmp_path)
    assert proc.returncode == 2 and not (tmp_path / "w.json").exists()
