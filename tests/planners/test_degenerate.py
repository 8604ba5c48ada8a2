"""Degenerate but valid worlds: no obstacles at all, so the clearance is infinite (or huge).

Every planner of ours must solve an obstacle-free world in 2-D and 3-D, whether the
validity checker's clearance there is ``inf`` (the exact checker of an empty world) or a
large finite number, and an X+greedy path must then be the straight segment. RGD's
straight walk is compared with its step-by-step definition for unbounded clearances.
"""

from __future__ import annotations

import math
import sys

import pytest
from ompl import base as ob

from uavbench.benchmark.collision import ExactChecker
from uavbench.benchmark.ompl_setup import build_problem, path_points
from uavbench.benchmark.world import generate_world
from uavbench.planners import allocate
from uavbench.planners.rgd import _rgd_steps, rgd_line

#: Every planner of ours, with the anytime variants (which run until the budget).
PLANNERS = (
    "PRRTstar",
    "BDIPRRTstar",
    "BiTRRT",
    "BiTRRTclearance",
    "PRRTstar+greedy",
    "BDIPRRTstar+greedy",
    "BiTRRT+greedy",
    "BiTRRTclearance+greedy",
)
ANYTIME = ("PRRTstar", "BDIPRRTstar", "PRRTstar+greedy", "BDIPRRTstar+greedy")
#: Clearances an empty world may report: the exact checker's own (inf) and finite stand-ins.
CLEARANCES = ("exact", 1e300, sys.float_info.max)
BUDGET_CHECKS = 3000
#: Straight-line tolerance of a shortened path's length (m).
STRAIGHT_TOL_M = 1e-9


def _problem(dim: int, clearance):
    world = generate_world(0, 0, dim)
    checker = ExactChecker(world)
    assert checker.clearance(world.start) == math.inf
    if clearance != "exact":
        checker.clearance = lambda p, c=clearance: c
    return build_problem(world, checker=checker)


def _solve(problem, planner):
    ss = problem.ss
    ss.clear()
    ss.setPlanner(planner)
    ss.setup()
    chk = problem.checker
    chk.reset_counters()
    ptc = ob.PlannerTerminationCondition(
        lambda: chk.state_checks + chk.segment_checks >= BUDGET_CHECKS
    )
    status = planner.solve(ptc)
    pdef = ss.getProblemDefinition()
    pts = path_points(pdef.getSolutionPath(), problem.world.dim) if pdef.hasSolution() else []
    return status, bool(pdef.hasExactSolution()), pts


@pytest.mark.parametrize("clearance", CLEARANCES, ids=str)
@pytest.mark.parametrize("dim", [3, 2])
def test_every_planner_solves_an_obstacle_free_world(dim, clearance):
    problem = _problem(dim, clearance)
    world = problem.world
    runs = [(name, {}) for name in PLANNERS] + [(name, {"anytime": True}) for name in ANYTIME]
    for name, params in runs:
        planner = allocate(name, problem.si, {"seed": 5, **params})
        status, exact, pts = _solve(problem, planner)
        label = f"{name}{params or ''}"
        assert planner.last_error is None, (label, planner.last_error)
        assert status.getStatus() == ob.PlannerStatus.EXACT_SOLUTION, (label, str(status))
        assert exact and pts[0] == pytest.approx(world.start)
        assert math.dist(pts[-1], world.goal) <= problem.goal_tolerance + 1e-9
        assert ExactChecker(world).path_valid(pts)
        if name.endswith("+greedy"):  # nothing in the way: the shortcut is one segment
            assert len(pts) == 2, (label, len(pts))
            best = planner.progress()[-1][1]
            assert best == pytest.approx(math.dist(pts[0], pts[1]), abs=STRAIGHT_TOL_M), label
    problem.close()


@pytest.mark.parametrize("clearance", [math.inf, 1e6, 1e300, sys.float_info.max])
@pytest.mark.parametrize("step", [0.3, 1e-3, 1e-300])
def test_rgd_line_with_unbounded_clearance_matches_its_definition(clearance, step):
    z, a = [1.0, 2.0, 3.0], [9.0, 4.0, 7.0]
    dist = math.dist(z, a)
    for k in (0, 1, 20, 10**9):
        got = rgd_line(list(z), list(a), lambda p: clearance, step, k, 0.5, 0.25)
        if k <= 1000:  # the step-by-step definition is affordable
            ref = _rgd_steps(
                list(z), list(a), lambda p: clearance, step, k, 0.5, 0.25, 0, 0, None, None
            )
            assert got[1:] == ref[1:]
            assert got[0] == pytest.approx(ref[0], abs=1e-9)
        # nothing stops the walk but its step count and the attractor's stop radius
        walked = min(k * step, dist)
        expect_steps = k if k * step < dist - 0.25 else math.ceil((dist - 0.25) / step)
        assert got[1] == expect_steps
        assert math.dist(got[0], z) == pytest.approx(min(walked, expect_steps * step), abs=1e-9)


def test_rgd_stops_on_a_nan_clearance():
    z, a = [1.0, 2.0, 3.0], [9.0, 4.0, 7.0]
    assert rgd_line(list(z), a, lambda p: math.nan, 0.3, 20, 0.5, 0.0) == (z, 0, "obstacle")
    ref = _rgd_steps(list(z), a, lambda p: math.nan, 0.3, 20, 0.5, 0.0, 0, 0, None, None)
    assert ref == (z, 0, "obstacle")
