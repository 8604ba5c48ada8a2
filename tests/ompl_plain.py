"""Write a benchmark database the way a plain OMPL user would: no uavbench involved.

``python ompl_plain.py OUT.db --time T --runs N --seed S`` benchmarks OMPL's RRTConnect and
RRTstar with ``ompl.tools.Benchmark`` on a 10 x 10 plane with one disc obstacle and converts
the log with OMPL's own ``readBenchmarkLog``. Run as a script (its own process), so OMPL's
RNG is seeded first thing and no OMPL object outlives a test.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import io
import math
import sys
from pathlib import Path

#: The obstacle: a disc centred in the plane (m).
DISC_CENTRE = (5.0, 5.0)
DISC_RADIUS = 2.0


def write_plain_db(out: Path, time_s: float, runs: int, seed: int, name: str) -> None:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import tools as ot
    from ompl import util as ou

    ou.RNG.setSeed(seed)
    ou.setLogLevel(ou.LOG_NONE)
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(10.0)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)

    def valid(state) -> bool:
        return bool(math.hypot(state[0] - DISC_CENTRE[0], state[1] - DISC_CENTRE[1]) > DISC_RADIUS)

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(0.002)
    start, goal = si.allocState(), si.allocState()
    start[0], start[1], goal[0], goal[1] = 1.0, 1.0, 9.0, 9.0
    ss.setStartAndGoalStates(start, goal, 0.05)
    ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    bench = ot.Benchmark(ss, name)
    bench.addPlanner(og.RRTConnect(si))
    bench.addPlanner(og.RRTstar(si))
    bench.benchmark(ot.Request(time_s, 1024.0, runs, 0.05, False, False, False))
    log = out.with_suffix(".log")
    bench.saveResultsToFile(str(log))
    with contextlib.redirect_stdout(io.StringIO()):  # the reader prints each file it reads
        ot.readBenchmarkLog(str(out), [str(log)], False)
    del bench, ss, si, start, goal
    gc.collect()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser()
    p.add_argument("out")
    p.add_argument("--time", type=float, default=0.1)
    p.add_argument("--runs", type=int, default=5)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--name", default="plain2d")
    a = p.parse_args(argv)
    write_plain_db(Path(a.out), a.time, a.runs, a.seed, a.name)
    return 0


if __name__ == "__main__":
    sys.exit(main())
