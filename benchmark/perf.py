"""Performance figures of the harness itself (``uavbench bench-perf``).

- **Scaling**: wall time and throughput (runs per minute) of the same sweep with 1 and
  with 2 worker processes, measured in one invocation; the speed-up is their ratio.
- **Harness overhead per run** versus a bare ``SimpleSetup.solve`` loop on the same
  world and planner: (wall time − time inside ``solve``) / runs, for both; the harness
  figure includes OMPL's own result extraction, our verification, log writing and the
  worker's process start, amortised over its runs.
- **Instrumentation cost**: the timing wrapper evaluates one Python termination check per
  planner iteration; measured as segment checks per second of solve time of RRT*
  (anytime: it uses its whole budget) wrapped versus bare.
"""

from __future__ import annotations

import gc
import sqlite3
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

__all__ = ["measure_instrumentation", "measure_overhead", "measure_scaling"]


def _solve_times(db: Path) -> list[float]:
    with sqlite3.connect(db) as conn:
        return [r[0] for r in conn.execute("SELECT time FROM runs")]


def measure_scaling(cfg, workers=(1, 2)) -> list[dict[str, Any]]:
    """Run the same sweep with each worker count (fresh output folders)."""
    from .runner import run_sweep

    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for w in workers:
            c = replace(cfg, workers=w, out=str(Path(tmp) / f"w{w}"))
            t0 = time.perf_counter()
            res = run_sweep(c, show_progress=False)
            wall = time.perf_counter() - t0
            out.append(
                {
                    "workers": w,
                    "wall_s": wall,
                    "runs": res.runs_done,
                    "runs_per_min": 60.0 * res.runs_done / wall,
                    "failed_shards": len(res.failed_shards),
                }
            )
    base = out[0]["wall_s"]
    for row in out:
        row["speedup"] = base / row["wall_s"]
    return out


def measure_overhead(world, planner: str, runs: int, time_s: float) -> dict[str, float]:
    """Per-run overhead of the harness and of a bare SimpleSetup.solve loop.

    The harness is run twice, with ``runs`` and ``2 * runs`` runs, so its fixed cost
    (worker process start, imports, problem construction, log merge, database) and its
    marginal cost per run (OMPL's result extraction, our verification and bookkeeping)
    are separated: marginal = (overhead(2N) - overhead(N)) / N.
    """
    from ompl import geometric as og

    from ..planners import registry
    from .config import BenchConfig, WorldSpec
    from .ompl_setup import build_problem, quiet_ompl
    from .runner import run_sweep
    from .world import save_world

    quiet_ompl("error")
    problem = build_problem(world)
    problem.ss.setPlanner(registry.allocate(planner, problem.si))
    problem.ss.setup()
    inside = 0.0
    t0 = time.perf_counter()
    for _ in range(runs):
        problem.ss.clear()
        s = time.perf_counter()
        problem.ss.solve(time_s)
        inside += time.perf_counter() - s
        path = og.PathGeometric(problem.ss.getSolutionPath())  # what a script keeps
        del path
    wall_b = time.perf_counter() - t0
    problem.close()
    del problem
    gc.collect()

    harness = {}
    with tempfile.TemporaryDirectory() as tmp:
        wfile = Path(tmp) / "w.json"
        save_world(world, wfile)
        for n in (runs, 2 * runs):
            cfg = BenchConfig(
                planners=(planner,),
                runs=n,
                time=time_s,
                workers=1,
                out=str(Path(tmp) / f"o{n}"),
                worlds=(WorldSpec("file", str(wfile)),),
            )
            t0 = time.perf_counter()
            res = run_sweep(cfg, show_progress=False)
            wall = time.perf_counter() - t0
            harness[n] = (wall, wall - sum(_solve_times(res.db)))
    marginal = (harness[2 * runs][1] - harness[runs][1]) / runs
    fixed = harness[runs][1] - runs * marginal
    return {
        "planner": planner,
        "runs": runs,
        "bare_overhead_ms": 1e3 * (wall_b - inside) / runs,
        "harness_marginal_ms": 1e3 * marginal,
        "harness_fixed_s": fixed,
        "harness_overhead_ms": 1e3 * harness[runs][1] / runs,
        "bare_wall_s": wall_b,
        "harness_wall_s": harness[runs][0],
    }


def measure_instrumentation(world, time_s: float = 0.5, calls: int = 200_000) -> dict:
    """Extra cost of the wrapper's termination check, per call and relative to RRT*.

    The wrapper's check is called once per planner iteration. Its extra cost over the
    bare termination condition is timed directly (both called from Python), and related
    to RRT*'s bare iteration rate (``numIterations()`` over a timed solve).
    """
    from ompl import base as ob
    from ompl import geometric as og

    from .instrument import InstrumentedPlanner
    from .ompl_setup import build_problem, quiet_ompl

    quiet_ompl("error")
    problem = build_problem(world)
    inner = og.RRTstar(problem.si)
    inner.setProblemDefinition(problem.ss.getProblemDefinition())
    inner.setup()
    t0 = time.perf_counter()
    inner.solve(ob.timedPlannerTerminationCondition(time_s))
    dt = time.perf_counter() - t0
    iters_per_s = inner.numIterations() / dt

    # the wrapper's check, captured from a solve of a planner that records its ptc
    captured = {}

    class _Capture(ob.Planner):
        def __init__(self, si):
            super().__init__(si, "capture")
            self.bestCost = inner.bestCost  # the RRT*-style cost watch path

        def solve(self, ptc):
            captured["ptc"] = ptc
            return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)

    problem.ss.getProblemDefinition().clearSolutionPaths()
    inner.clear()
    inner.setup()
    cap = _Capture(problem.si)
    wrapped = InstrumentedPlanner(problem.si, cap, problem.checker, world.dim)
    wrapped.is_python = False  # exercise the C++-planner path (bestCost polling)
    wrapped.setProblemDefinition(problem.ss.getProblemDefinition())
    wrapped.setup()
    outer = ob.timedPlannerTerminationCondition(3600.0)
    wrapped.solve(outer)
    wrapped_ptc = captured["ptc"]

    def per_call(fn) -> float:
        best = []
        for _ in range(3):
            t0 = time.perf_counter()
            for _ in range(calls):
                fn()
            best.append((time.perf_counter() - t0) / calls)
        return min(best)

    bare_us = per_call(outer) * 1e6
    wrapped_us = per_call(wrapped_ptc) * 1e6
    extra = wrapped_us - bare_us
    problem.close()
    gc.collect()
    return {
        "bare_check_us": bare_us,
        "wrapped_check_us": wrapped_us,
        "extra_us_per_iteration": extra,
        "rrtstar_iterations_per_s": iters_per_s,
        "rrtstar_slowdown": extra * 1e-6 * iters_per_s,
    }
