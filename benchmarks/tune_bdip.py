"""Parameter sweeps for BDIP-RRT* (and P-RRT*) on *tuning* worlds only.

The defaults of ``planners/bdiprrtstar.py`` were chosen with this script on world seeds
100-111 (250 cylinders, the dense250 generator) — never on the held-back worlds that
``benchmarks/bench_planners.py`` reports on (dense250 = seed 6, and seeds 3, 4, 5).

Each configuration is run on every tuning world for ``--seeds`` planner seeds (our
planners seed their own RNG, so runs share a process). Reported per configuration:
success rate, median time to the (greedy-shortened) first solution, median length
relative to the best length any configuration found on that world (mean over worlds),
and median effort (state + segment checks, hardware-independent).

``--budget N`` ends every run at N collision checks (``--time`` stays as a cap): then
success rates, lengths and efforts are the same on any machine for the same seeds, and
only the times vary.

Usage::

    python benchmarks/tune_bdip.py --grid '{"connect_distance": [3, 6], "k_e": [1.3]}'
    python benchmarks/tune_bdip.py --configs '[{}, {"tree_b_nearest": "x_new"}]'
    python benchmarks/tune_bdip.py --budget 5000 --grid '{"k_e": [1.1, 1.3, 2.0]}'
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import multiprocessing
import statistics
from concurrent.futures import ProcessPoolExecutor

TUNING_WORLDS = tuple(range(100, 112))


def _run(task: tuple[str, dict, int, list[int], float, int | None]) -> list[dict]:
    """One fresh process: one configuration on one world for every planner seed."""
    planner_name, params, world_seed, seeds, time_s, budget = task
    import time

    from ompl import base as ob

    from uavbench.benchmark.ompl_setup import build_problem, quiet_ompl
    from uavbench.benchmark.world import generate_world
    from uavbench.planners import allocate

    quiet_ompl("none")
    params = dict(params)
    planner_name = params.pop("_planner", planner_name)
    problem = build_problem(generate_world(world_seed))
    rows = []
    for s in seeds:
        planner = allocate(planner_name, problem.si, dict(params, seed=s))
        ss = problem.ss
        ss.clear()
        ss.setPlanner(planner)
        ss.setup()
        problem.checker.reset_counters()
        ptc = ob.timedPlannerTerminationCondition(time_s)
        if budget is not None:
            chk = problem.checker
            ptc = ob.plannerOrTerminationCondition(
                ptc,
                ob.PlannerTerminationCondition(
                    lambda chk=chk: chk.state_checks + chk.segment_checks >= budget
                ),
            )
        t0 = time.perf_counter()
        planner.solve(ptc)
        wall = time.perf_counter() - t0
        pdef = ss.getProblemDefinition()
        solved = bool(pdef.hasExactSolution())
        c = problem.checker.counters()
        rows.append(
            {
                "world": world_seed,
                "seed": s,
                "solved": solved,
                "time": wall,
                "length": pdef.getSolutionPath().length() if solved else math.nan,
                "effort": c["state_checks"] + c["segment_checks"],
            }
        )
        ss.clear()
    problem.close()
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--planner", default="BDIPRRTstar+greedy")
    ap.add_argument("--grid", help="JSON object: parameter -> list of values (all combinations)")
    ap.add_argument(
        "--configs", help='JSON list of parameter dicts ("_planner" overrides --planner)'
    )
    ap.add_argument("--worlds", default=",".join(map(str, TUNING_WORLDS)))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--time", type=float, default=1.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--budget", type=int, help="collision checks per run (--time: a cap)")
    a = ap.parse_args()
    if a.budget is not None and a.budget < 1:
        ap.error(f"--budget: must be a positive integer, got {a.budget}")
    worlds = [int(w) for w in a.worlds.split(",")]
    if set(worlds) & {1, 2, 3, 4, 5, 6}:
        ap.error("--worlds: 1-6 are held back for reporting (dense250 is seed 6)")
    configs: list[dict] = [{}]
    if a.grid:
        grid = json.loads(a.grid)
        keys = sorted(grid)
        combos = itertools.product(*(grid[k] for k in keys))
        configs = [dict(zip(keys, vals, strict=True)) for vals in combos]
    if a.configs:
        configs = json.loads(a.configs)
    tasks = [
        (a.planner, cfg, w, list(range(1000, 1000 + a.seeds)), a.time, a.budget)
        for cfg in configs
        for w in worlds
    ]
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(a.workers, mp_context=ctx, max_tasks_per_child=1) as ex:
        results = list(ex.map(_run, tasks))
    per_cfg: dict[int, list[dict]] = {}
    for k, rows in enumerate(results):
        per_cfg.setdefault(k // len(worlds), []).extend(rows)
    best = {}
    for rows in per_cfg.values():
        for r in rows:
            if r["solved"]:
                best[r["world"]] = min(best.get(r["world"], math.inf), r["length"])
    limit = f"{a.time} s" + (f" or {a.budget} checks" if a.budget else "")
    print(f"{a.planner}, worlds {worlds}, {a.seeds} seeds, {limit}")
    print(f"{'config':60s} succ  t_med(ms)  L/best  effort")
    for k, cfg in enumerate(configs):
        rows = per_cfg[k]
        succ = sum(r["solved"] for r in rows) / len(rows)
        t_w, l_w, e_w = [], [], []
        for w in worlds:
            rw = [r for r in rows if r["world"] == w]
            t_w.append(statistics.median(r["time"] for r in rw))
            ok = [r["length"] / best[w] for r in rw if r["solved"]]
            l_w.append(statistics.median(ok) if ok else math.nan)
            e_w.append(statistics.median(r["effort"] for r in rw))
        print(
            f"{json.dumps(cfg):60s} {succ:4.2f} {1000 * statistics.mean(t_w):9.1f}"
            f"  {statistics.mean(l_w):6.4f} {statistics.mean(e_w):7.0f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
