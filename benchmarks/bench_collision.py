"""Cost of collision checks through OMPL, and how the exact checker's index scales.

Prints:

- on ``dense250``: median cost (µs) of ``si.isValid(state)`` and ``si.checkMotion(a, b)``
  called from Python into OMPL and back into our checker (an upper bound on the cost when
  a C++ planner calls them, which skips the Python -> C++ hop), for the exact and fcl
  checkers, and of the exact checker's ``clearance``;
- the cost of counting a check (the ``state_checks += 1`` every call makes);
- the exact checker's cost with several validity cell sizes on ``dense250``;
- the scale table: 250 / 2,500 / 10,000 cylinders x 100 m / 1 km / 5 km boxes -> index
  build time, resident memory of the index and of the whole process, state, segment
  (<= 3 m) and clearance cost through OMPL (each case in a fresh process);
- a whole ``uavbench plan`` on 10,000 cylinders in 1 km x 1 km x 50 m: wall time and peak
  resident memory;
- RRTConnect's median time to first solution on dense250 (separate processes so each
  run can be seeded).

Usage: ``python benchmarks/bench_collision.py [--states 20000] [--runs 30] [--no-scale]``
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

#: Boxes of the scale table: x-y extent (m) -> height (m). 100 m is dense250's box.
SCALE_BOXES = {100.0: 30.0, 1000.0: 50.0, 5000.0: 50.0}
SCALE_COUNTS = (250, 2500, 10000)
#: The stated goals (10,000 cylinders in 1 km x 1 km x 50 m, and dense250's figures).
GOAL_INDEX_S = 1.0
GOAL_PLAN_RSS_MB = 300.0
GOAL_STATE_US = 1.0
GOAL_SEGMENT_US = 5.0
GOAL_COUNT_US = 0.05


def _rss_mb() -> float:
    """Current resident set size of this process, MB (Linux)."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def _time_checks(world, checker, n_states: int, seg_len: float, rounds: int) -> dict[str, float]:
    """Median µs of state, segment and clearance checks through OMPL (timer cost removed).

    Each median is the smallest of ``rounds`` passes over the same queries: on a shared
    machine the quietest pass is the best estimate of the cost itself. The first pass's
    clearance median is reported apart (``clearance_cold_us``): in large worlds it pays for
    computing clearance cells on first use.
    """
    from uavbench.benchmark.ompl_setup import build_problem

    pb = build_problem(world, checker=checker)
    si = pb.si
    rng = np.random.default_rng(0)
    lo, hi = np.array(world.low), np.array(world.high)
    pts = rng.uniform(lo, hi, size=(n_states, world.dim))
    states = [pb.state(p) for p in pts]
    # segments of uniform random length <= seg_len from valid states
    valid = [p for p in pts if checker.is_valid(p)][: n_states // 4]
    segs = []
    for p in valid:
        d = rng.normal(size=world.dim)
        q = np.clip(p + d / np.linalg.norm(d) * rng.uniform(0, seg_len), lo, hi)
        segs.append((pb.state(p), pb.state(q)))
    vc = si.getStateValidityChecker()
    timer = time.perf_counter_ns

    def median_ns(call, items) -> float:
        samples = []
        for item in items:
            t0 = timer()
            call(*item)
            samples.append(timer() - t0)
        return statistics.median(samples)

    def timer_ns() -> float:
        samples = []
        for _ in range(n_states):
            t0 = timer()
            samples.append(timer() - t0)
        return statistics.median(samples)

    one = [(s,) for s in states]
    out = {"clearance_cold_us": math.inf}
    best = {"state_us": math.inf, "segment_us": math.inf, "clearance_us": math.inf}
    for k in range(rounds):
        overhead = timer_ns()
        clear = (median_ns(vc.clearance, one) - overhead) / 1e3
        if k == 0:
            out["clearance_cold_us"] = clear
        else:
            best["clearance_us"] = min(best["clearance_us"], clear)
        best["state_us"] = min(best["state_us"], (median_ns(si.isValid, one) - overhead) / 1e3)
        if segs:
            seg = (median_ns(si.checkMotion, segs) - overhead) / 1e3
            best["segment_us"] = min(best["segment_us"], seg)
    if rounds == 1:
        best["clearance_us"] = out["clearance_cold_us"]
    out.update(best)
    del states, segs, one, vc
    pb.close()
    gc.collect()
    return out


def _counting_cost_us(checker) -> float:
    """µs per ``checker.state_checks += 1``: two closures that differ only by it.

    Timed in short alternating bursts, keeping each closure's fastest burst: bursts a
    scheduler interrupted are discarded, which a shared machine needs.
    """
    me = checker
    point = (1.0, 2.0, 3.0)
    timer = time.perf_counter_ns

    def counted(p):
        me.state_checks += 1
        return p[0] < p[1]

    def plain(p):
        return p[0] < p[1]

    def burst(f, calls: int = 2000) -> float:
        t0 = timer()
        for _ in range(calls):
            f(point)
        return (timer() - t0) / calls

    best = {counted: math.inf, plain: math.inf}
    for _ in range(400):
        for f in best:
            best[f] = min(best[f], burst(f))
    return (best[counted] - best[plain]) / 1e3


# --------------------------------------------------------------------------- scale cases


def _scale_case(n: int, box: float, n_states: int, rounds: int) -> dict[str, float]:
    """One cell of the scale table, in this (fresh) process."""
    from uavbench.benchmark.collision import ExactChecker
    from uavbench.benchmark.ompl_setup import quiet_ompl
    from uavbench.benchmark.world import generate_world

    quiet_ompl("error")
    world = generate_world(0, n, size=(box, box, SCALE_BOXES[box]))
    ExactChecker(generate_world(1, 10))  # warm numpy's code paths outside the timing
    gc.collect()
    rss0 = _rss_mb()
    t0 = time.perf_counter()
    checker = ExactChecker(world)
    build_s = time.perf_counter() - t0
    index_mb = _rss_mb() - rss0
    out = {"build_s": build_s, "index_mb": index_mb, "lazy": float(checker.near_lazy)}
    out.update(_time_checks(world, checker, n_states, 3.0, rounds))
    import resource

    out["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3
    return out


def _run_scale_case(n: int, box: float, n_states: int, rounds: int) -> dict[str, float]:
    cmd = [sys.executable, __file__, "--scale-case", str(n), str(box)]
    cmd += ["--states", str(n_states), "--rounds", str(rounds)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def _whole_plan() -> dict[str, float]:
    """``uavbench plan`` (RRTConnect, 1 s) on 10,000 cylinders in 1 km x 1 km x 50 m."""
    from uavbench.benchmark.world import generate_world, save_world

    with tempfile.TemporaryDirectory() as tmp:
        wpath = os.path.join(tmp, "city.json")
        save_world(generate_world(0, 10000, size=(1000.0, 1000.0, 50.0)), wpath)
        cmd = [
            *(sys.executable, "-m", "uavbench.cli", "plan", "--world", wpath),
            *("--planner", "RRTConnect", "--time", "1", "--planner-seed", "1"),
            *("--out", os.path.join(tmp, "path.json")),
        ]
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        _pid, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - t0
        proc.returncode = os.waitstatus_to_exitcode(status)
        err = proc.stderr.read().decode() if proc.stderr else ""
        proc.stderr.close()
        if proc.returncode not in (0, 1):
            raise RuntimeError(f"uavbench plan failed: {err}")
    return {"wall_s": wall, "peak_rss_mb": usage.ru_maxrss / 1e3}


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


def _verdict(value: float, goal: float) -> str:
    return "ok" if value <= goal else "MISSED"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, default=20000)
    ap.add_argument("--runs", type=int, default=30, help="RRTConnect runs (0: skip)")
    ap.add_argument("--rounds", type=int, default=3, help="passes per figure (the quietest)")
    ap.add_argument("--no-scale", action="store_true", help="skip the scale table")
    ap.add_argument("--scale-case", nargs=2, metavar=("N", "BOX"), help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.scale_case:
        n, box = int(a.scale_case[0]), float(a.scale_case[1])
        print(json.dumps(_scale_case(n, box, a.states, a.rounds)))
        return

    from uavbench.benchmark.collision import ExactChecker, make_checker
    from uavbench.benchmark.ompl_setup import quiet_ompl
    from uavbench.benchmark.world import default_world

    quiet_ompl("error")
    w = default_world()
    print(f"world {w.name}: {len(w.cylinders)} cylinders; {a.states} random states")
    head = f"{'checker':<22}{'state µs':>10}{'segment ≤3 m µs':>17}{'segment ≤20 m µs':>18}"
    print(head + f"{'clearance µs':>14}")
    dense = {}
    for kind in ("exact", "fcl"):
        t0 = time.perf_counter()
        chk = make_checker(w, kind)
        build = time.perf_counter() - t0
        s3 = _time_checks(w, chk, a.states, 3.0, a.rounds)
        s20 = _time_checks(w, make_checker(w, kind), a.states // 4, 20.0, a.rounds)
        dense[kind] = s3 | {"build_s": build}
        clear = f"{s3['clearance_us']:>14.2f}" if kind == "exact" else ""
        print(
            f"{kind:<22}{s3['state_us']:>10.2f}{s3['segment_us']:>17.2f}"
            f"{s20['segment_us']:>18.2f}{clear}"
        )
    print(f"exact index build on {w.name}: {dense['exact']['build_s'] * 1e3:.1f} ms")
    count_us = _counting_cost_us(ExactChecker(w))
    print(
        f"counting one check (state_checks += 1): {count_us * 1e3:.1f} ns "
        f"(goal ≤ {GOAL_COUNT_US * 1e3:.0f} ns: {_verdict(count_us, GOAL_COUNT_US)})"
    )
    default_cell = ExactChecker(w).cell_size
    for cell in sorted((1.0, 1.5, 2.0, 3.0, 4.0, 6.0, default_cell)):
        s3 = _time_checks(w, ExactChecker(w, cell_size=cell), a.states // 2, 3.0, a.rounds)
        label = f"exact, cell {cell:.2f} m" + (" *" if cell == default_cell else "")
        print(f"{label:<22}{s3['state_us']:>10.2f}{s3['segment_us']:>17.2f}")
    print("  (* the default: the median inflated radius)")

    if not a.no_scale:
        print()
        print("scale table (exact checker; each case a fresh process; 3 m segments)")
        print(
            f"{'cylinders':>10}{'box m':>8}{'build s':>9}{'index MB':>10}{'peak MB':>9}"
            f"{'state µs':>10}{'segment µs':>12}{'clear. µs cold/warm':>21}"
        )
        table = {}
        for n in SCALE_COUNTS:
            for box in SCALE_BOXES:
                r = table[n, box] = _run_scale_case(n, box, a.states, a.rounds)
                print(
                    f"{n:>10}{box:>8.0f}{r['build_s']:>9.3f}{r['index_mb']:>10.1f}"
                    f"{r['peak_rss_mb']:>9.0f}{r['state_us']:>10.2f}{r['segment_us']:>12.2f}"
                    f"{r['clearance_cold_us']:>12.2f} / {r['clearance_us']:<6.2f}"
                )
        plan = _whole_plan()
        goal = table[10000, 1000.0]
        print(
            f"uavbench plan, RRTConnect 1 s, 10,000 cylinders in 1 km x 1 km x 50 m: "
            f"{plan['wall_s']:.1f} s wall, peak {plan['peak_rss_mb']:.0f} MB"
        )
        print("goals for 10,000 cylinders in 1 km x 1 km x 50 m:")
        print(
            f"  index build {goal['build_s']:.3f} s (≤ {GOAL_INDEX_S} s: "
            f"{_verdict(goal['build_s'], GOAL_INDEX_S)}); whole plan peak "
            f"{plan['peak_rss_mb']:.0f} MB (≤ {GOAL_PLAN_RSS_MB:.0f} MB: "
            f"{_verdict(plan['peak_rss_mb'], GOAL_PLAN_RSS_MB)})"
        )
        print(
            f"  state {goal['state_us']:.2f} µs (≤ {GOAL_STATE_US}: "
            f"{_verdict(goal['state_us'], GOAL_STATE_US)}); segment {goal['segment_us']:.2f} µs "
            f"(≤ {GOAL_SEGMENT_US}: {_verdict(goal['segment_us'], GOAL_SEGMENT_US)})"
        )
        base = table[250, 100.0]
        print(
            f"  index build relative to 250 cylinders in dense250's box: "
            f"{goal['build_s'] / base['build_s']:.1f}x for 40x the cylinders and 100x the area"
        )

    if a.runs > 0:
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
