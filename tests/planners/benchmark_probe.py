"""Run planners inside a small ``ompl.tools.Benchmark`` in a fresh process; print the runs.

Used by ``test_ompl_benchmark.py`` (an exception escaping into C++ aborts the whole
process, which must show up as a failed test, not as a dead test session). Usage::

    python benchmark_probe.py OUT_DIR INJECT RUNS NAME [NAME ...]

``INJECT`` 1 makes the first solve of every planner raise inside ``_solve``. Printed per
planner: the number of runs, their status and solved columns, the planner's
``last_error`` after the last run, and the log file written under ``OUT_DIR``.
"""

from __future__ import annotations

import gc
import json
import math
import sys


def main(argv: list[str]) -> dict:
    from ompl import util as ou

    ou.RNG.setSeed(5)  # first thing: OMPL takes one seed per process
    from ompl import base as ob
    from ompl import tools as ot

    from uavbench.benchmark.ompl_setup import build_problem, quiet_ompl
    from uavbench.benchmark.world import default_world
    from uavbench.planners import HasLastError, HasParams, allocate

    quiet_ompl("none")
    out_dir, inject, n_runs, names = argv[0], argv[1] == "1", int(argv[2]), argv[3:]
    problem = build_problem(default_world("dense2d"))
    objective = problem.ss.getProblemDefinition().getOptimizationObjective()
    objective.setCostThreshold(ob.Cost(math.inf))
    result = {}
    for name in names:
        bench = ot.Benchmark(problem.ss, "contract")
        made = []

        def alloc(si, name=name, made=made):
            planner = allocate(name, si)
            if isinstance(planner, HasParams):
                planner.set_param("seed", 3)
            if inject:
                orig = planner._solve
                calls = [0]

                def boom(ptc, orig=orig, calls=calls):
                    calls[0] += 1
                    if calls[0] == 1:
                        raise RuntimeError("injected failure")
                    return orig(ptc)

                planner._solve = boom
            made.append(planner)
            return planner

        bench.addPlannerAllocator(alloc)
        bench.benchmark(ot.Request(1.0, 4096.0, n_runs, 0.05, False, False, False))
        path = f"{out_dir}/{name.replace('+', '_')}_{int(inject)}.log"
        bench.saveResultsToFile(path)
        runs = bench.getRecordedExperimentData().planners[0].runs
        last = made[-1]
        result[name] = {
            "runs": len(runs),
            "status": [r["status ENUM"] for r in runs],
            "solved": [r["solved BOOLEAN"] for r in runs],
            "last_error": last.last_error if isinstance(last, HasLastError) else None,
            "log": path,
        }
        bench.setPostRunEvent(lambda p, r: None)  # no cycle through C++ left at exit
        del bench, made
        gc.collect()
    problem.close()
    return result


if __name__ == "__main__":
    out = main(sys.argv[1:])
    gc.collect()
    print(json.dumps(out))
