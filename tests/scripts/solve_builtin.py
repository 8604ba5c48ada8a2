"""Solve dense250 ``RUNS`` times with one OMPL built-in; print one JSON list of results.

Each run ends at the planner's first exact solution or at ``BUDGET`` collision checks
(a bound on effort, so the outcome does not depend on how fast or busy the machine is);
a generous time cap only guards against a hang. Every returned path is re-checked with
the python-fcl reference checker.

Usage: ``python tests/scripts/solve_builtin.py NAME RUNS``
"""

from __future__ import annotations

import json
import sys

from ompl import base as ob
from ompl import geometric as og

from uavbench.benchmark.collision import FCLChecker
from uavbench.benchmark.ompl_setup import build_problem, path_points, quiet_ompl
from uavbench.benchmark.world import default_world
from uavbench.planners import allocate
from uavbench.planning import seed_ompl

#: collision checks per run before it counts as unsolved
BUDGET = 200_000
#: a hang guard, s; never the limit that binds in practice
CAP_S = 120.0


def main(name: str, runs: int) -> None:
    quiet_ompl("error")
    seed_ompl(12345)
    world = default_world()
    ref = FCLChecker(world)
    out = []
    for _ in range(runs):
        pb = build_problem(world)
        pb.ss.setPlanner(allocate(name, pb.si))
        pdef = pb.ss.getProblemDefinition()
        pdef.getOptimizationObjective().setCostThreshold(ob.Cost(float("inf")))
        checker = pb.checker

        def spent(checker=checker) -> bool:
            return checker.state_checks + checker.segment_checks >= BUDGET

        # stop at the first exact solution (AORRTC ignores the cost threshold)
        ptc = ob.plannerOrTerminationCondition(
            ob.plannerOrTerminationCondition(
                ob.PlannerTerminationCondition(spent), ob.timedPlannerTerminationCondition(CAP_S)
            ),
            ob.exactSolnPlannerTerminationCondition(pdef),
        )
        pb.ss.solve(ptc)
        solved = pb.ss.haveExactSolutionPath()
        pts = path_points(og.PathGeometric(pb.ss.getSolutionPath()), 3) if solved else []
        out.append({"solved": bool(solved), "fine_valid": bool(pts) and ref.path_valid(pts)})
        pb.close()
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
