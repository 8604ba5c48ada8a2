"""Every planner inside a small ``ompl.tools.Benchmark`` (2 runs), with and without an
exception injected into a run: the benchmark must not abort, and the crashed run is recorded.

The benchmark runs in a child process: an escaped exception aborts the process (OMPL_NOTES),
which must show up as a failed test, not as a dead test session.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

PYTHON_PLANNERS = (
    "PRRTstar",
    "BDIPRRTstar",
    "BiTRRT",
    "BiTRRTclearance",
    "PRRTstar+greedy",
    "BDIPRRTstar+greedy",
    "RRTConnect+greedy",
)
#: AORRTC is run alone with one run: the wheel's AORRTC, reused for a second run inside
#: ompl.tools.Benchmark, always times out and segfaults in about a third of the processes
#: (measured: 4 of 8, with or without a cost threshold or progress polling). It is OMPL's
#: C++ code; our harness must give AORRTC one run per Benchmark (or a fresh allocation).
BUILTINS = ("RRTstar", "InformedRRTstar", "RRTConnect", "BITstar", "SORRTstar")

_SCRIPT = r"""
import gc, json, math, sys
from ompl import base as ob, tools as ot, util as ou
ou.RNG.setSeed(5)
from uavbench.benchmark.world import default_world
from uavbench.benchmark.ompl_setup import build_problem, quiet_ompl
from uavbench.planners import allocate

quiet_ompl("none")
out_dir, inject, n_runs, names = sys.argv[1], sys.argv[2] == "1", int(sys.argv[3]), sys.argv[4:]


def main():
    problem = build_problem(default_world("dense2d"))
    problem.ss.getProblemDefinition().getOptimizationObjective().setCostThreshold(
        ob.Cost(math.inf)
    )
    result = {}
    for name in names:
        bench = ot.Benchmark(problem.ss, "contract")
        made = []

        def alloc(si, name=name):
            planner = allocate(name, si)
            if hasattr(planner, "set_param"):
                planner.set_param("seed", 3)
            if inject:
                orig = planner._solve
                calls = [0]

                def boom(ptc):
                    calls[0] += 1
                    if calls[0] == 1:
                        raise RuntimeError("injected failure")
                    return orig(ptc)

                planner._solve = boom
            made.append(planner)
            return planner

        bench.addPlannerAllocator(alloc)
        req = ot.Request(1.0, 4096.0, n_runs, 0.05, False, False, False)
        bench.benchmark(req)
        path = f"{out_dir}/{name.replace('+', '_')}_{int(inject)}.log"
        bench.saveResultsToFile(path)
        runs = bench.getRecordedExperimentData().planners[0].runs
        result[name] = {
            "runs": len(runs),
            "status": [r["status ENUM"] for r in runs],
            "solved": [r["solved BOOLEAN"] for r in runs],
            "last_error": getattr(made[-1], "last_error", None),
            "log": path,
        }
        bench.setPostRunEvent(lambda p, r: None)
        del bench, made
        gc.collect()
    problem.close()
    print(json.dumps(result))


main()
gc.collect()
"""


def _run(tmp_path, inject, names, runs=2):
    proc = subprocess.run(
        [sys.executable, "-c", _SCRIPT, str(tmp_path), "1" if inject else "0", str(runs), *names],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, f"benchmark aborted ({proc.returncode}): {proc.stderr[-2000:]}"
    return json.loads(proc.stdout.strip().splitlines()[-1])


CRASH = "7"  # ob.PlannerStatus values in the log's status ENUM
EXACT = "6"


@pytest.mark.parametrize("inject", [False, True])
def test_python_planners_in_benchmark(tmp_path, inject):
    res = _run(tmp_path, inject, PYTHON_PLANNERS)
    for name in PYTHON_PLANNERS:
        r = res[name]
        assert r["runs"] == 2, name
        if inject:
            assert r["status"][0] == CRASH, (name, r)
            assert r["solved"][0] == "0"
            assert r["status"][1] == EXACT, (name, r)
        else:
            assert r["status"] == [EXACT, EXACT], (name, r)
        text = open(r["log"], encoding="utf-8").read()
        assert name in text


def test_builtins_in_benchmark(tmp_path):
    res = _run(tmp_path, False, BUILTINS)
    for name in BUILTINS:
        assert res[name]["runs"] == 2
        assert res[name]["solved"][0] == "1", (name, res[name])
        assert CRASH not in res[name]["status"], (name, res[name])


def test_aorrtc_in_benchmark_one_run(tmp_path):
    res = _run(tmp_path, False, ("AORRTC",), runs=1)
    assert res["AORRTC"]["runs"] == 1
    assert res["AORRTC"]["solved"] == ["1"]
