"""Time, length and effort of every planner on held-back worlds; anytime first solutions.

Worlds: ``dense250`` (world seed 6) and the 250-cylinder worlds of seeds 3, 4 and 5 —
none of them used by ``benchmarks/tune_bdip.py`` (which tunes on seeds 100-111).
Each (world, planner seed) pair runs in a fresh process (``--workers`` at a time) whose
OMPL RNG is seeded with the planner seed; our planners get it as their ``seed`` too.
Each process first runs a discarded warm-up solve, so that one-off start-up costs do not
fall on the first planner measured.

Phase 1, per run: BDIPRRTstar(+greedy), PRRTstar(+greedy), BiTRRT, BiTRRTclearance,
RRTConnect(+greedy) to their first solution (limit ``--time``), and InformedRRTstar for
1 s. Phase 2: RRTstar and InformedRRTstar given BDIPRRTstar+greedy's median time on
that world. Printed per world and planner: success rate, median [IQR] of time to first
solution (the solve time; for X+greedy the shortcut is inside it), length (and relative
to the best path any run found on that world), state and segment checks (counted by the
problem's collision checker, hardware-independent), samples (our planners). Then the
ratios BDIP+greedy / P-RRT*+greedy, the dominance check at BDIP's median time, and BDIP
against InformedRRTstar at 1 s. ``--ablation`` adds the literal readings of Algorithm 1
and the k_e sweep.

``--anytime`` instead runs our anytime planners (``anytime=true``, and their +greedy
forms) for ``--anytime-time`` seconds inside the benchmark's timing wrapper and prints,
per world, the median time to the first solution as the wrapper records it (what the
database and ``uavbench plan`` report) beside the planner's own, and the number of
improvements the wrapper saw: the two times agree when every improvement reaches the
problem definition as it is found.

The machine is shared: wall times are noisy, the check counts are not.

Usage::

    python benchmarks/bench_planners.py            # 4 worlds x 30 seeds
    python benchmarks/bench_planners.py --quick    # 2 worlds x 8 seeds
    python benchmarks/bench_planners.py --ablation --json out.json
    python benchmarks/bench_planners.py --anytime --seeds 10
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor

WORLDS = (6, 3, 4, 5)  # 6 is dense250
QUICK_WORLDS = (6, 3)
PHASE1 = (
    ("BDIPRRTstar+greedy", None, {}),
    ("BDIPRRTstar", None, {}),
    ("PRRTstar+greedy", None, {}),
    ("PRRTstar", None, {}),
    ("BiTRRT", None, {}),
    ("BiTRRTclearance", None, {}),
    ("RRTConnect", None, {}),
    ("RRTConnect+greedy", None, {}),
    ("InformedRRTstar@1s", 1.0, {}),
)
ABLATION = (
    ("BDIP+greedy attractor=goal", None, {"attractor": "goal"}),
    ("BDIP+greedy connect=newest", None, {"connect": "newest"}),
    ("BDIP+greedy tree_b_nearest=x_new", None, {"tree_b_nearest": "x_new"}),
    ("BDIP+greedy dynamic=false", None, {"dynamic": False}),
    ("BDIP+greedy shell_p=0", None, {"shell_p": 0.0}),
    ("BDIP+greedy k_e=1.1", None, {"k_e": 1.1}),
    ("BDIP+greedy k_e=1.5", None, {"k_e": 1.5}),
    ("BDIP+greedy k_e=2.0", None, {"k_e": 2.0}),
    ("PRRTstar+greedy goal_bias=0.05", None, {"goal_bias": 0.05}),
)


def _registry_name(label: str) -> str:
    name = label.split("@")[0].split(" ")[0]
    return name.replace("BDIP+greedy", "BDIPRRTstar+greedy")


def _child(task: tuple) -> list[dict]:
    """One process: one world, one planner seed, a list of (label, time, params)."""
    world_seed, seed, jobs, default_time = task
    from ompl import util as ou

    ou.RNG.setSeed(seed)
    from ompl import base as ob

    from uavbench.benchmark.collision import ExactChecker
    from uavbench.benchmark.ompl_setup import build_problem, path_points, quiet_ompl
    from uavbench.benchmark.world import default_world, generate_world
    from uavbench.planners import HasParams, HasStats, allocate

    quiet_ompl("none")
    world = default_world("dense250") if world_seed == 6 else generate_world(world_seed)
    problem = build_problem(world)
    verifier = ExactChecker(world)
    # warm-up (discarded): the first solve in a process pays one-off costs (first numpy
    # calls, lazy imports) that would otherwise fall on whichever planner runs first
    for name in ("BDIPRRTstar+greedy", "PRRTstar+greedy", "RRTConnect"):
        warm = allocate(name, problem.si)
        if isinstance(warm, HasParams):
            warm.set_param("seed", 10**6 + seed)
        problem.ss.clear()
        problem.ss.setPlanner(warm)
        problem.ss.setup()
        warm.solve(ob.timedPlannerTerminationCondition(0.2))
        problem.ss.clear()
        del warm
    rows = []
    for label, t_lim, params in jobs:
        t_lim = default_time if t_lim is None else t_lim
        planner = allocate(_registry_name(label), problem.si)
        if isinstance(planner, HasParams):
            planner.set_param("seed", seed)
            for k, v in params.items():
                planner.set_param(k, v)
        ss = problem.ss
        ss.clear()
        ss.setPlanner(planner)
        ss.setup()
        problem.checker.reset_counters()
        t0 = time.perf_counter()
        planner.solve(ob.timedPlannerTerminationCondition(t_lim))
        wall = time.perf_counter() - t0
        counts = problem.checker.counters()
        pdef = ss.getProblemDefinition()
        solved = bool(pdef.hasExactSolution())
        length = math.nan
        valid = None
        if solved:
            pts = path_points(pdef.getSolutionPath(), world.dim)
            valid = verifier.path_valid(pts)
            length = sum(math.dist(a, b) for a, b in zip(pts[:-1], pts[1:], strict=True))
        st = planner.stats() if isinstance(planner, HasStats) else {}
        first = st.get("first_solution_time", math.nan)
        rows.append(
            {
                "world": world_seed,
                "seed": seed,
                "planner": label,
                "limit": t_lim,
                "solved": solved,
                "valid": valid,
                "time": first if solved and math.isfinite(first) else wall,
                "wall": wall,
                "length": length,
                "state_checks": counts["state_checks"],
                "segment_checks": counts["segment_checks"],
                "samples": st.get("samples", math.nan),
                "nodes": st.get("graph_states", math.nan),
            }
        )
        ss.clear()
        del planner
    problem.close()
    return rows


ANYTIME = ("BDIPRRTstar", "PRRTstar", "BDIPRRTstar+greedy", "PRRTstar+greedy")


def _anytime_child(task: tuple) -> list[dict]:
    """One process: each anytime planner once for one planner seed, in the timing wrapper."""
    world_name, seed, limit = task
    from ompl import util as ou

    ou.RNG.setSeed(seed)
    from ompl import base as ob

    from uavbench.benchmark.instrument import InstrumentedPlanner
    from uavbench.benchmark.ompl_setup import build_problem, quiet_ompl
    from uavbench.benchmark.world import default_world
    from uavbench.planners import allocate

    quiet_ompl("none")
    world = default_world(world_name)
    problem = build_problem(world)
    rows = []
    for name in ANYTIME:
        planner = allocate(name, problem.si, {"seed": seed, "anytime": True})
        wrapped = InstrumentedPlanner(problem.si, planner, problem.checker, world.dim)
        ss = problem.ss
        ss.clear()
        ss.setPlanner(wrapped)
        ss.setup()
        wrapped.solve(ob.timedPlannerTerminationCondition(limit))
        rec = wrapped.record
        rows.append(
            {
                "world": world_name,
                "planner": name,
                "wrapper_first": rec.first_solution_time,
                "planner_first": planner.stats()["first_solution_time"],
                "events": len(rec.events),
                "rows": len(planner.progress()),
                "solve": rec.solve_time,
            }
        )
        ss.clear()
        del wrapped, planner
    problem.close()
    return rows


def anytime_report(seeds: int, limit: float, workers: int) -> None:
    tasks = [(w, s, limit) for w in ("dense250", "dense2d") for s in range(1, 1 + seeds)]
    rows = []
    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(workers, mp_context=ctx, max_tasks_per_child=1) as ex:
        for out in ex.map(_anytime_child, tasks):
            rows.extend(out)
    print(f"anytime planners, {limit} s limit, {seeds} planner seeds per world")
    print(
        f"{'world':9s} {'planner':22s} {'first (wrapper) s':>18s} {'first (planner) s':>18s}"
        f" {'wrapper/limit':>13s} {'improvements seen':>17s} {'rows':>5s}"
    )
    for w in ("dense250", "dense2d"):
        for name in ANYTIME:
            rs = [r for r in rows if r["world"] == w and r["planner"] == name]
            wf = statistics.median(r["wrapper_first"] for r in rs)
            pf = statistics.median(r["planner_first"] for r in rs)
            ev = statistics.median(r["events"] for r in rs)
            nr = statistics.median(r["rows"] for r in rs)
            print(
                f"{w:9s} {name:22s} {wf:18.3f} {pf:18.3f} {wf / limit:13.3f} {ev:17.1f} {nr:5.1f}"
            )


def _pool(tasks: list[tuple], workers: int) -> list[dict]:
    ctx = mp.get_context("spawn")
    out: list[dict] = []
    with ProcessPoolExecutor(workers, mp_context=ctx, max_tasks_per_child=1) as ex:
        for rows in ex.map(_child, tasks):
            out.extend(rows)
    return out


def _q(values: list[float]) -> tuple[float, float, float]:
    vals = sorted(v for v in values if v is not None and math.isfinite(v))
    if not vals:
        return math.nan, math.nan, math.nan
    if len(vals) == 1:
        return vals[0], vals[0], vals[0]
    q = statistics.quantiles(vals, n=4, method="inclusive")
    return q[1], q[0], q[2]


def _fmt(q: tuple[float, float, float], scale: float = 1.0, digits: int = 1) -> str:
    m, lo, hi = (v * scale for v in q)
    if math.isnan(m):
        return "-"
    return f"{m:.{digits}f} [{lo:.{digits}f}-{hi:.{digits}f}]"


def summarise(rows: list[dict]) -> dict:
    worlds = sorted({r["world"] for r in rows}, key=lambda w: (w != 6, w))
    best = {
        w: min((r["length"] for r in rows if r["world"] == w and r["solved"]), default=math.nan)
        for w in worlds
    }
    table = {}
    for w in worlds:
        for label in dict.fromkeys(r["planner"] for r in rows if r["world"] == w):
            rs = [r for r in rows if r["world"] == w and r["planner"] == label]
            ok = [r for r in rs if r["solved"]]
            table[(w, label)] = {
                "n": len(rs),
                "success": len(ok) / len(rs),
                "invalid": sum(r["valid"] is False for r in rs),
                "time": _q([r["time"] for r in ok]),
                "length": _q([r["length"] for r in ok]),
                "length_all": statistics.median(
                    [r["length"] if r["solved"] else math.inf for r in rs]
                ),
                "rel": _q([r["length"] / best[w] for r in ok]),
                "state": _q([r["state_checks"] for r in rs]),
                "segment": _q([r["segment_checks"] for r in rs]),
                "samples": _q([r["samples"] for r in rs]),
                "limit": rs[0]["limit"],
            }
    return {"worlds": worlds, "best": best, "table": table}


def report(rows: list[dict]) -> None:
    s = summarise(rows)
    t = s["table"]
    hdr = (
        f"{'planner':34s} {'succ':>5s} {'time ms med [IQR]':>22s} {'length m med [IQR]':>24s}"
        f" {'L/best':>6s} {'state checks':>20s} {'segment checks':>20s} {'samples':>18s}"
    )
    for w in s["worlds"]:
        name = "dense250 (seed 6)" if w == 6 else f"seed {w}"
        print(f"\n== world {name}: best path found {s['best'][w]:.2f} m ==")
        print(hdr)
        for (ww, label), v in t.items():
            if ww != w:
                continue
            extra = "" if v["invalid"] == 0 else f"  INVALID PATHS: {v['invalid']}"
            print(
                f"{label:34s} {v['success']:5.2f} {_fmt(v['time'], 1000):>22s}"
                f" {_fmt(v['length'], 1, 2):>24s} {v['rel'][0]:6.3f} {_fmt(v['state'], 1, 0):>20s}"
                f" {_fmt(v['segment'], 1, 0):>20s} {_fmt(v['samples'], 1, 0):>18s}{extra}"
            )
    print("\n== BDIPRRTstar+greedy vs PRRTstar+greedy (ratio of medians) ==")
    tr, lr = [], []
    for w in s["worlds"]:
        b, p = t.get((w, "BDIPRRTstar+greedy")), t.get((w, "PRRTstar+greedy"))
        if not b or not p:
            continue
        rt = b["time"][0] / p["time"][0]
        rl = b["length"][0] / p["length"][0]
        tr.append(rt)
        lr.append(rl)
        print(f"world {w}: time {rt:.3f}  length {rl:.3f}")
    if tr:
        g = lambda xs: math.exp(sum(map(math.log, xs)) / len(xs))  # noqa: E731
        print(f"geometric mean over worlds: time {g(tr):.3f}  length {g(lr):.3f}")
    print("\n== at BDIPRRTstar+greedy's median time: built-ins (dominance) ==")
    for w in s["worlds"]:
        b = t.get((w, "BDIPRRTstar+greedy"))
        for label in ("RRTstar@bdip", "InformedRRTstar@bdip"):
            o = t.get((w, label))
            if not b or not o:
                continue
            ok_s = o["success"] <= b["success"]
            ok_l = math.isnan(o["length"][0]) or o["length"][0] >= b["length"][0]
            ok_all = o["length_all"] >= b["length_all"]
            if ok_s and ok_l:
                verdict = "dominated"
            elif ok_s and ok_all:
                verdict = "dominated over all runs only"
            else:
                verdict = "NOT dominated"
            print(
                f"world {w}: {label:22s} budget {1000 * o['limit']:.1f} ms: success"
                f" {o['success']:.2f} vs {b['success']:.2f}; median length of solved runs"
                f" {o['length'][0]:.2f} vs {b['length'][0]:.2f}"
                f" ({'no shorter' if ok_l else 'SHORTER'}); median over all runs"
                f" (unsolved = inf) {o['length_all']:.2f} vs {b['length_all']:.2f}"
                f" ({'no shorter' if ok_all else 'SHORTER'}) ->"
                f" {verdict}"
            )
    print("\n== BDIPRRTstar+greedy (first solution) vs InformedRRTstar given 1 s ==")
    for w in s["worlds"]:
        b, i = t.get((w, "BDIPRRTstar+greedy")), t.get((w, "InformedRRTstar@1s"))
        if not b or not i:
            continue
        print(
            f"world {w}: length {b['length'][0]:.2f} vs {i['length'][0]:.2f} m"
            f" ({b['length'][0] / i['length'][0]:.3f}); segment checks {b['segment'][0]:.0f}"
            f" vs {i['segment'][0]:.0f}; state checks {b['state'][0]:.0f} vs {i['state'][0]:.0f}"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 worlds x 8 seeds")
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--time", type=float, default=5.0, help="first-solution time limit, s")
    ap.add_argument("--ablation", action="store_true")
    ap.add_argument("--json", help="also write every run here")
    ap.add_argument("--report", metavar="JSON", help="only print the report of saved runs")
    ap.add_argument("--anytime", action="store_true", help="anytime first-solution times")
    ap.add_argument("--anytime-time", type=float, default=1.0, help="anytime limit, s")
    a = ap.parse_args()
    if a.anytime:
        anytime_report(a.seeds, a.anytime_time, a.workers)
        return
    if a.report:
        with open(a.report, encoding="utf-8") as f:
            rows = json.load(f)
        for r in rows:  # json wrote NaN/inf as floats, bools as bools
            r["valid"] = None if r["valid"] in (None, "None") else r["valid"]
        report(rows)
        return
    worlds = QUICK_WORLDS if a.quick else WORLDS
    seeds = range(1, 1 + (8 if a.quick else a.seeds))
    jobs = list(PHASE1) + (list(ABLATION) if a.ablation else [])
    t0 = time.time()
    rows = _pool([(w, s, jobs, a.time) for w in worlds for s in seeds], a.workers)
    budget = {}
    for w in worlds:
        ok = [
            r["time"]
            for r in rows
            if r["world"] == w and r["planner"] == "BDIPRRTstar+greedy" and r["solved"]
        ]
        budget[w] = statistics.median(ok) if ok else 0.05
    phase2 = [
        (w, s, [("RRTstar@bdip", budget[w], {}), ("InformedRRTstar@bdip", budget[w], {})], a.time)
        for w in worlds
        for s in seeds
    ]
    rows += _pool(phase2, a.workers)
    print(
        f"bench_planners: worlds {list(worlds)}, {len(seeds)} planner seeds each, "
        f"{a.workers} worker processes, {time.time() - t0:.0f} s wall;"
        f" python {sys.version.split()[0]}"
    )
    report(rows)
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump(rows, f, indent=0, default=str)


if __name__ == "__main__":
    main()
