"""Exact anytime progress: every improvement is visible to the timing wrapper when found.

An anytime planner of ours runs inside the benchmark's timing wrapper (which watches
``pdef.getSolutionCount()`` once per iteration) on a world where its first solution comes
early, for a collision-check budget some 25 times the effort of that first solution.
The wrapper's first-solution time must be the planner's own (below 10 % of the run,
not at its end as when solutions reached the problem definition only on return), and
the wrapper must see every improvement: the same number of rows with the same costs.
Inside X+greedy: the inner planner's improvements, then the shortened path.
"""

from __future__ import annotations

import pytest
from ompl import base as ob

from uavbench.benchmark.instrument import InstrumentedPlanner
from uavbench.benchmark.world import default_world
from uavbench.planners import allocate

BUDGET_CHECKS = 10_000
#: Path length (as OMPL sums it) against the tree's cost-to-come (m).
COST_TOL_M = 1e-6


@pytest.fixture(scope="module")
def problem(helpers):
    p = helpers.make_problem(default_world("dense2d"))
    yield p
    p.close()


@pytest.mark.parametrize(
    "name", ["BDIPRRTstar", "PRRTstar", "BDIPRRTstar+greedy", "PRRTstar+greedy"]
)
def test_first_solution_and_progress_are_exact(name, problem):
    planner = allocate(name, problem.si, {"seed": 3, "anytime": True})
    wrapped = InstrumentedPlanner(problem.si, planner, problem.checker, problem.world.dim)
    ss = problem.ss
    ss.clear()
    ss.setPlanner(wrapped)
    ss.setup()
    chk = problem.checker
    budget = ob.PlannerTerminationCondition(
        lambda: chk.state_checks + chk.segment_checks >= BUDGET_CHECKS
    )
    status = wrapped.solve(budget)
    rec = wrapped.record
    own = planner.stats()
    rows = planner.progress()
    assert status.getStatus() == ob.PlannerStatus.EXACT_SOLUTION
    assert rec.state_checks + rec.segment_checks >= BUDGET_CHECKS  # the budget ended it
    assert rec.first_solution_time < 0.1 * rec.solve_time, (rec.first_solution_time, rec.solve_time)
    # the wrapper stamps it one planner iteration after the planner found it
    assert own["first_solution_time"] <= rec.first_solution_time
    assert rec.first_solution_time - own["first_solution_time"] < 0.05 * rec.solve_time
    # every improvement reached the wrapper, in order, with its cost
    assert len(rows) >= 2, "no improvement after the first solution: nothing tested"
    assert [c for _, c in rec.events] == pytest.approx([c for _, c in rows], abs=COST_TOL_M)
    assert all(a[0] <= b[0] for a, b in zip(rec.events[:-1], rec.events[1:], strict=True))
    final = ss.getProblemDefinition().getSolutionPath().length()
    assert rows[-1][1] == pytest.approx(final, abs=COST_TOL_M)
    if name.endswith("+greedy"):  # the inner's rows, then the shortened path
        inner_rows = planner.inner.progress()
        assert rows[0] == (own["first_solution_time"], own["first_solution_length"])
        assert rows[0][1] == pytest.approx(inner_rows[0][1], abs=COST_TOL_M)
        assert final <= inner_rows[-1][1] + COST_TOL_M
        assert len(planner.solution_points()) == own["path_points_greedy"]
    ss.clear()
