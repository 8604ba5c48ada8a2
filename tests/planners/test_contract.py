"""The contract suite every registered planner passes (built-ins and ours; STYLE "Tests").

- >= 95 % of seeded runs solve within 2 s on dense250 (3-D) and dense2d, every path
  exactly collision-free as judged by the independent python-fcl checker;
- a 0.2 s time limit is honoured to within 0.1 s;
- a walled-in goal gives no exact solution and no exception;
- our first-solution planners give the same path for the same seed, in fresh processes.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from uavbench.benchmark.collision import FCLChecker
from uavbench.planners import allocate, known_planners, resolve

#: Our Python planners that stop at their first solution (bit-reproducible for a seed).
FIRST_SOLUTION_PLANNERS = ("PRRTstar", "BDIPRRTstar", "BiTRRT", "BiTRRTclearance")
#: Every registered name plus the greedy variants the product names (issue 3).
PLANNERS = tuple(known_planners()) + (
    "PRRTstar+greedy",
    "BDIPRRTstar+greedy",
    "RRTConnect+greedy",
    "RRTstar+greedy",
)
RUNS = 20  # 19 of 20 = 95 %
MIN_SOLVED = 19


def _allocate(name, si, seed):
    planner = allocate(name, si)
    if hasattr(planner, "set_param"):
        planner.set_param("seed", seed)
    return planner


def _end_to_goal_ok(points, world, tol):
    return math.dist(points[-1], world.goal) <= tol + 1e-9


def test_registry_lists_ours():
    names = known_planners()
    for n in ("PRRTstar", "BDIPRRTstar", "BiTRRT", "BiTRRTclearance", "RRTstar", "RRTConnect"):
        assert n in names
    assert resolve("RRTConnect+greedy").language_text == "Python around C++"
    assert resolve("BDIPRRTstar+greedy").language == "Python"


@pytest.mark.parametrize("world_name", ["world3d", "world2d"])
@pytest.mark.parametrize("name", PLANNERS)
def test_solves_and_paths_are_exactly_free(name, world_name, request, helpers):
    world = request.getfixturevalue(world_name)
    problem = helpers.make_problem(world)
    fcl = FCLChecker(world)
    solved = 0
    for k in range(RUNS):
        res = helpers.solve_once(problem, _allocate(name, problem.si, 1000 + k), 2.0)
        if not res["exact"]:
            continue
        pts = res["points"]
        assert pts[0] == pytest.approx(world.start)
        assert _end_to_goal_ok(pts, world, problem.goal_tolerance)
        assert fcl.path_valid(pts), f"{name} run {k}: path collides (fcl)"
        solved += 1
    problem.close()
    assert solved >= MIN_SOLVED, f"{name}: solved {solved}/{RUNS} within 2 s"


@pytest.mark.parametrize("name", PLANNERS)
def test_time_limit_honoured(name, helpers):
    # an unreachable cost threshold keeps anytime planners busy until the limit
    problem = helpers.make_problem(helpers.walled_world(3))
    planner = _allocate(name, problem.si, 7)
    res = helpers.solve_once(problem, planner, 0.2, first=False)
    problem.close()
    assert res["time"] <= 0.3, f"{name}: 0.2 s limit, returned after {res['time']:.3f} s"


@pytest.mark.parametrize("dim", [3, 2])
@pytest.mark.parametrize("name", PLANNERS)
def test_walled_goal_has_no_exact_solution(name, dim, helpers):
    problem = helpers.make_problem(helpers.walled_world(dim))
    planner = _allocate(name, problem.si, 3)
    res = helpers.solve_once(problem, planner, 0.25, first=False)
    problem.close()
    assert not res["exact"]
    assert getattr(planner, "last_error", None) is None, planner.last_error
    kind = res["status"].getStatus().name
    assert kind in ("TIMEOUT", "APPROXIMATE_SOLUTION"), kind


REPRO_PLANNERS = (*FIRST_SOLUTION_PLANNERS, "BDIPRRTstar+greedy", "PRRTstar+greedy")

_REPRO = """
import json, sys
from uavbench.benchmark.world import default_world
from uavbench.planning import plan_once
out = {}
for world in ("dense250", "dense2d"):
    w = default_world(world)
    for name in sys.argv[2:]:
        r = plan_once(w, name, 5.0, planner_seed=int(sys.argv[1]))
        out[f"{name}@{world}"] = {"solved": r.solved, "waypoints": r.waypoints}
print(json.dumps(out))
"""


def _fresh_process_paths(seed):
    out = subprocess.run(
        [sys.executable, "-c", _REPRO, str(seed), *REPRO_PLANNERS],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def fresh_runs():
    return _fresh_process_paths(11), _fresh_process_paths(11), _fresh_process_paths(12)


@pytest.mark.parametrize("world", ["dense250", "dense2d"])
@pytest.mark.parametrize("name", REPRO_PLANNERS)
def test_same_seed_same_path_in_fresh_processes(name, world, fresh_runs):
    a, b, c = (runs[f"{name}@{world}"] for runs in fresh_runs)
    assert a["solved"] and b["solved"]
    assert a["waypoints"] == b["waypoints"]  # bit-identical floats
    assert c["waypoints"] != a["waypoints"]  # the seed matters


@pytest.mark.parametrize("name", FIRST_SOLUTION_PLANNERS)
def test_clear_resets_but_does_not_reseed(name, world2d, helpers):
    problem = helpers.make_problem(world2d)
    planner = _allocate(name, problem.si, 5)
    first = helpers.solve_once(problem, planner, 2.0)["points"]
    assert planner.stats()["graph_states"] > 0
    planner.clear()
    assert planner.stats()["graph_states"] == 0
    assert planner.trees() == []
    second = helpers.solve_once(problem, planner, 2.0)["points"]
    # the RNG runs on: a different path; reseeding reproduces the first
    assert second != first
    planner.set_param("seed", 5)
    planner.clear()
    third = helpers.solve_once(problem, planner, 2.0)["points"]
    problem.close()
    assert third == first
