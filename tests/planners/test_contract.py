"""The contract suite every registered planner passes (built-ins and ours).

- >= 95 % of seeded runs solve within a budget of collision checks (effort, not wall
  time: about 2.5 times the most any planner needed in 20 seeded runs) on dense250
  (3-D) and dense2d, every path exactly collision-free as judged by the independent
  python-fcl checker;
- a 0.2 s time limit is honoured to within 0.1 s (time is what that test is about);
- a walled-in goal gives no exact solution and no exception;
- clearing forgets a run without reseeding the planner.

Same seed, same run in fresh processes (also under a budget, load, and another CPU's
numpy kernels): ``test_determinism.py``.
"""

from __future__ import annotations

import math

import pytest

from uavbench.benchmark.collision import FCLChecker
from uavbench.planners import HasLastError, HasParams, allocate, known_planners, resolve

#: Our Python planners that stop at their first solution.
FIRST_SOLUTION_PLANNERS = ("PRRTstar", "BDIPRRTstar", "BiTRRT", "BiTRRTclearance")
#: Every registered name plus the greedy variants the product names.
PLANNERS = tuple(known_planners()) + (
    "PRRTstar+greedy",
    "BDIPRRTstar+greedy",
    "RRTConnect+greedy",
    "RRTstar+greedy",
)
RUNS = 20  # 19 of 20 = 95 %
MIN_SOLVED = 19
#: Collision checks a run may use (measured: at most 7,800 for any planner, world, seed).
SOLVE_BUDGET_CHECKS = 20_000
#: Hang guard only (s); the budget ends every run long before.
HANG_GUARD_S = 60.0


def _allocate(name, si, seed):
    planner = allocate(name, si)
    if isinstance(planner, HasParams):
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
        planner = _allocate(name, problem.si, 1000 + k)
        res = helpers.solve_once(problem, planner, HANG_GUARD_S, checks=SOLVE_BUDGET_CHECKS)
        if not res["exact"]:
            continue
        pts = res["points"]
        assert pts[0] == pytest.approx(world.start)
        assert _end_to_goal_ok(pts, world, problem.goal_tolerance)
        assert fcl.path_valid(pts), f"{name} run {k}: path collides (fcl)"
        solved += 1
    problem.close()
    assert solved >= MIN_SOLVED, f"{name}: solved {solved}/{RUNS} in {SOLVE_BUDGET_CHECKS} checks"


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
    res = helpers.solve_once(problem, planner, HANG_GUARD_S, first=False, checks=3000)
    problem.close()
    assert not res["exact"]
    if isinstance(planner, HasLastError):
        assert planner.last_error is None, planner.last_error
    kind = res["status"].getStatus().name
    assert kind in ("TIMEOUT", "APPROXIMATE_SOLUTION"), kind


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
