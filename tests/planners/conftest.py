"""Fixtures for the planner tests: worlds, OMPL problems, a first-solution solve helper.

OMPL's RNG is seeded once for this process before any OMPL object exists (if another
test module created one first, the seed has no effect and the built-ins' runs are merely
unseeded; our planners are always seeded through their ``seed`` parameter).
"""

from __future__ import annotations

import math
import time

import pytest
from ompl import base as ob
from ompl import util as ou

from uavbench.benchmark.ompl_setup import build_problem, quiet_ompl
from uavbench.benchmark.world import Cylinder, CylinderWorld, default_world

#: OMPL's global seed for this test process.
OMPL_TEST_SEED = 20250211

ou.RNG.setSeed(OMPL_TEST_SEED)
quiet_ompl("error")


@pytest.fixture(scope="session")
def world3d() -> CylinderWorld:
    return default_world("dense250")


@pytest.fixture(scope="session")
def world2d() -> CylinderWorld:
    return default_world("dense2d")


def walled_world(dim: int = 3) -> CylinderWorld:
    """The goal enclosed by a ring of overlapping full-height cylinders: no solution."""
    gx, gy = 20.0, 20.0
    ring_r, cyl_r, n = 4.0, 1.0, 24  # chord 2 * 4 sin(pi / 24) = 1.04 m < 2 (r + inflation)
    cyl = tuple(
        Cylinder(
            gx + ring_r * math.cos(2 * math.pi * k / n),
            gy + ring_r * math.sin(2 * math.pi * k / n),
            cyl_r,
            *((0.0, 30.0) if dim == 3 else (-math.inf, math.inf)),
        )
        for k in range(n)
    )
    if dim == 3:
        return CylinderWorld((0, 0, 0), (30, 30, 30), cyl, (3.0, 3.0, 5.0), (gx, gy, 15.0))
    return CylinderWorld((0, 0), (30, 30), cyl, (3.0, 3.0), (gx, gy))


def first_solution_ptc(pdef, seconds: float):
    """Stop at ``seconds`` or at the first exact solution (for anytime built-ins)."""
    return ob.plannerOrTerminationCondition(
        ob.timedPlannerTerminationCondition(seconds),
        ob.exactSolnPlannerTerminationCondition(pdef),
    )


def budget_ptc(checker, checks: int):
    """Stop when ``checker`` has counted ``checks`` state + segment checks (effort, not time)."""
    return ob.PlannerTerminationCondition(
        lambda: checker.state_checks + checker.segment_checks >= checks
    )


def solve_once(
    problem, planner, seconds: float, *, first: bool = True, checks: int | None = None
) -> dict:
    """Solve ``problem`` with ``planner``; return status, time, path points and the planner.

    With ``first`` the objective's cost threshold is infinite (OMPL's anytime planners
    then return at their first solution) and the termination condition also stops at
    the first exact solution in the problem definition. With ``checks`` the run also
    ends after that many collision checks (``seconds`` is then only a hang guard).
    """
    ss = problem.ss
    pdef = ss.getProblemDefinition()
    if first:
        pdef.getOptimizationObjective().setCostThreshold(ob.Cost(math.inf))
    ss.clear()
    ss.setPlanner(planner)
    ss.setup()
    ptc = (
        first_solution_ptc(pdef, seconds) if first else ob.timedPlannerTerminationCondition(seconds)
    )
    if checks is not None:
        problem.checker.reset_counters()
        ptc = ob.plannerOrTerminationCondition(ptc, budget_ptc(problem.checker, checks))
    t0 = time.perf_counter()
    status = planner.solve(ptc)
    elapsed = time.perf_counter() - t0
    exact = bool(pdef.hasExactSolution())
    points = []
    if pdef.hasSolution():
        dim = problem.world.dim
        points = [tuple(s[i] for i in range(dim)) for s in pdef.getSolutionPath().getStates()]
    return {"status": status, "time": elapsed, "exact": exact, "points": points}


def make_problem(world, **kw):
    return build_problem(world, **kw)


@pytest.fixture(scope="session")
def helpers():
    """The helper functions above, for test modules (importlib mode cannot import conftest)."""
    import types

    return types.SimpleNamespace(
        make_problem=make_problem,
        solve_once=solve_once,
        walled_world=walled_world,
        first_solution_ptc=first_solution_ptc,
        budget_ptc=budget_ptc,
    )
