"""Cost of state and segment checks through OMPL, exact vs fcl checker; RRTConnect on dense250.

Prints the figures the foundation issue asks for:

- median cost (µs) of ``si.isValid(state)`` and ``si.checkMotion(a, b)`` called from
  Python into OMPL and back into our checker (an upper bound on the cost when a C++
  planner calls them, which skips the Python -> C++ hop), for the exact and fcl checkers;
- the exact checker's cost with several grid cell sizes;
- RRTConnect's median time to first solution on dense250 (separate processes so each
  run can be seeded).

Usage: ``python benchmarks/bench_collision.py [--states 20000] [--runs 30]``
"""

from __future__ import annotations

import argparse
import gc
import json
import statistics
import subprocess
import sys
import time

import numpy as np


def _time_checks(world, checker_kind: str, n_states: int, seg_len: float, cell: float | None):
    from uavbench.benchmark.collision import ExactChecker, make_checker
    from uavbench.benchmark.ompl_setup import build_problem

    chk = ExactChecker(world, cell_size=cell) if cell else make_checker(world, checker_kind)
    pb = build_problem(world, checker=chk)
    si = pb.si
    rng = np.random.default_rng(0)
    lo, hi = np.array(world.low), np.array(world.high)
    pts = rng.uniform(lo, hi, size=(n_states, world.dim))
    states = [pb.state(p) for p in pts]
    # segments of uniform random length <= seg_len from valid states
    valid = [p for p in pts if chk.is_valid(p)][: n_states // 4]
    segs = []
    for p in valid:
        d = rng.normal(size=world.dim)
        q = np.clip(p + d / np.linalg.norm(d) * rng.uniform(0, seg_len), lo, hi)
        segs.append((pb.state(p), pb.state(q)))
    timer = time.perf_counter_ns
    empty = []
    for _s in states:
        t0 = timer()
        empty.append(timer() - t0)
    st = []
    for s in states:
        t0 = timer()
        si.isValid(s)
        st.append(timer() - t0)
    sg = []
    for a, b in segs:
        t0 = timer()
        si.checkMotion(a, b)
        sg.append(timer() - t0)
    overhead = statistics.median(empty)
    out = (
        (statistics.median(st) - overhead) / 1e3,
        (statistics.median(sg) - overhead) / 1e3,
        len(states),
        len(segs),
    )
    del states, segs
    pb.close()
    gc.collect()
    return out


_RRTC = r"""
import json, sys, time
from ompl import base as ob
from uavbench.benchmark.ompl_setup import build_problem, quiet_ompl
from uavbench.benchmark.world import default_world
from uavbench.planners import allocate
from uavbench.planning import seed_ompl
quiet_ompl("error"); seed_ompl(int(sys.argv[1]))
pb = build_problem(default_world())
pb.ss.setPlanner(allocate("RRTConnect", pb.si)); pb.ss.setup()
t0 = time.perf_counter(); pb.ss.solve(5.0); dt = time.perf_counter() - t0
print(json.dumps({"t": dt, "solved": bool(pb.ss.haveExactSolutionPath()),
                  "checks": pb.checker.counters()}))
pb.close()
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, default=20000)
    ap.add_argument("--runs", type=int, default=30)
    a = ap.parse_args()
    from uavbench.benchmark.ompl_setup import quiet_ompl
    from uavbench.benchmark.world import default_world

    quiet_ompl("error")
    w = default_world()
    print(f"world {w.name}: {len(w.cylinders)} cylinders; {a.states} random states")
    print(f"{'checker':<22}{'state check µs':>16}{'segment ≤3 m µs':>18}{'segment ≤20 m µs':>18}")
    for kind, cell in (("exact", None), ("fcl", None)):
        s3 = _time_checks(w, kind, a.states, 3.0, cell)
        s20 = _time_checks(w, kind, a.states // 4, 20.0, cell)
        print(f"{kind:<22}{s3[0]:>16.2f}{s3[1]:>18.2f}{s20[1]:>18.2f}")
    for cell in (1.0, 1.5, 2.0, 3.0, 4.0, 6.0):
        s3 = _time_checks(w, "exact", a.states // 2, 3.0, cell)
        print(f"{'exact, cell ' + str(cell) + ' m':<22}{s3[0]:>16.2f}{s3[1]:>18.2f}")
    times, checks = [], []
    for seed in range(1, a.runs + 1):
        out = subprocess.run(
            [sys.executable, "-c", _RRTC, str(seed)], capture_output=True, text=True, check=True
        )
        r = json.loads(out.stdout.strip().splitlines()[-1])
        if r["solved"]:
            times.append(r["t"])
            checks.append(r["checks"]["segment_checks"])
    q = np.percentile(times, [25, 50, 75]) * 1e3
    print(
        f"RRTConnect on {w.name}: solved {len(times)}/{a.runs}; time to first solution "
        f"median {q[1]:.1f} ms [IQR {q[0]:.1f}-{q[2]:.1f}]; "
        f"segment checks median {int(np.median(checks))}"
    )


if __name__ == "__main__":
    main()
