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
- **Dispatch overhead**: each block run by the same task function through a one-worker
  local Dask cluster and directly in this process (what a plain pool did before Dask: one
  subprocess per block, started from the parent), back to back; the medians of the
  differences, plus the cluster's start and close, paid once per sweep.
- **Stress**: many one-run blocks on an oversubscribed local cluster; every run must be in
  the database exactly once (runs of one first-solution planner differ by seed, so a
  duplicated block shows as a repeated result, a lost one as a missing row).
"""

from __future__ import annotations

import gc
import sqlite3
import statistics
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

__all__ = [
    "measure_dispatch",
    "measure_instrumentation",
    "measure_overhead",
    "measure_scaling",
    "measure_stress",
]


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


def measure_overhead(
    world, planner: str, runs: int, time_s: float, repeats: int = 3, factor: int = 5
) -> dict[str, float]:
    """Per-run overhead of the harness and of a bare SimpleSetup.solve loop.

    The harness is run with ``runs`` and ``factor * runs`` runs in one block, ``repeats``
    times each, so its fixed cost (local cluster start, worker process start, imports,
    problem construction, log merge, database) and its marginal cost per run (OMPL's result
    extraction, our verification, progress rows and bookkeeping) are separated: marginal =
    (median overhead(kN) - median overhead(N)) / ((k - 1) N). The fixed cost varies by
    about 0.3 s from sweep to sweep (measured), hence the medians and the wide gap.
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

    big = factor * runs
    harness: dict[int, list[tuple[float, float]]] = {runs: [], big: []}
    with tempfile.TemporaryDirectory() as tmp:
        wfile = Path(tmp) / "w.json"
        save_world(world, wfile)
        for rep in range(repeats):
            for n in (runs, big):
                cfg = BenchConfig(
                    planners=(planner,),
                    runs=n,
                    runs_per_shard=n,  # one block: its fixed cost is paid once
                    time=time_s,
                    workers=1,
                    out=str(Path(tmp) / f"o{n}-{rep}"),
                    worlds=(WorldSpec("file", str(wfile)),),
                )
                t0 = time.perf_counter()
                res = run_sweep(cfg, show_progress=False)
                wall = time.perf_counter() - t0
                harness[n].append((wall, wall - sum(_solve_times(res.db))))
    wall_n = statistics.median(w for w, _ in harness[runs])
    over = {n: statistics.median(o for _, o in v) for n, v in harness.items()}
    marginal = (over[big] - over[runs]) / (big - runs)
    fixed = over[runs] - runs * marginal
    return {
        "planner": planner,
        "runs": runs,
        "bare_overhead_ms": 1e3 * (wall_b - inside) / runs,
        "harness_marginal_ms": 1e3 * marginal,
        "harness_fixed_s": fixed,
        "harness_overhead_ms": 1e3 * over[runs] / runs,
        "bare_wall_s": wall_b,
        "harness_wall_s": wall_n,
        "repeats": repeats,
        "runs_large": big,
        "time_s": time_s,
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


def _one_run_blocks(world, tmp: Path, n: int, workers: int, time_s: float = 1.0):
    """A sweep of ``n`` one-run blocks of RRTConnect (milliseconds each) on ``world``."""
    from .config import BenchConfig, WorldSpec
    from .world import save_world

    wfile = tmp / "w.json"
    save_world(world, wfile)
    return BenchConfig(
        planners=("RRTConnect",),
        runs=n,
        runs_per_shard=1,
        time=time_s,
        workers=workers,
        out=str(tmp / "out"),
        worlds=(WorldSpec("file", str(wfile)),),
    )


def measure_dispatch(world, blocks: int = 20) -> dict[str, float]:
    """Extra wall time per block through Dask, against running the same task directly.

    The task, :func:`~uavbench.benchmark.engines.run_block`, is what a plain pool of
    threads in this process would run (the harness before Dask: one subprocess per block,
    started from the parent). Each block is run both ways back to back, alternately, on a
    one-worker local cluster, and the medians of the differences are reported, so slow
    drifts of the machine's load cancel out: ``extra_ms_per_block`` (everything Dask
    adds, including its processes' share of the CPU) and ``dispatch_ms_per_block`` (the
    part outside the task: submission, scheduling, moving the spec and result).
    """
    import statistics

    from .engines import open_engine, run_block
    from .runner import plan_sweep, validate_sweep

    with tempfile.TemporaryDirectory() as tmp:
        cfg = _one_run_blocks(world, Path(tmp), blocks, workers=1)
        specs = plan_sweep(cfg, validate_sweep(cfg))
        t0 = time.perf_counter()
        engine = open_engine(cfg)
        client = engine.client  # a local cluster starts on first use: start it here
        start = time.perf_counter() - t0
        extra, dispatch, direct = [], [], []
        for i, spec in enumerate(specs):
            for way in ("direct", "dask") if i % 2 else ("dask", "direct"):
                t0 = time.perf_counter()
                if way == "direct":
                    out = run_block(spec)
                else:
                    out = client.submit(run_block, spec, 1, "perf", None, pure=False).result()
                wall = time.perf_counter() - t0
                assert out["status"] == "ok", out["stderr"]
                if way == "direct":
                    direct.append(wall)
                else:
                    dask_wall = wall
                    dispatch.append(wall - out["provenance"]["seconds"])
            extra.append(dask_wall - direct[-1])
        t0 = time.perf_counter()
        engine.close()
        close = time.perf_counter() - t0
    return {
        "blocks": blocks,
        "direct_s_per_block": statistics.median(direct),
        "extra_ms_per_block": 1e3 * statistics.median(extra),
        "dispatch_ms_per_block": 1e3 * statistics.median(dispatch),
        "cluster_start_s": start,
        "cluster_close_s": close,
    }


def measure_stress(world, shards: int = 200, workers: int = 8) -> dict[str, Any]:
    """``shards`` one-run blocks on ``workers`` local Dask workers (oversubscribed)."""
    from .runner import run_sweep

    key = ("first_solution_length", "state_checks", "segment_checks", "solution_length")
    with tempfile.TemporaryDirectory() as tmp:
        cfg = _one_run_blocks(world, Path(tmp), shards, workers=workers)
        t0 = time.perf_counter()
        res = run_sweep(cfg, show_progress=False)
        wall = time.perf_counter() - t0
        with sqlite3.connect(res.db) as conn:
            rows = conn.execute(f"SELECT {', '.join(key)} FROM runs").fetchall()
        logs = sorted((Path(cfg.out) / "logs" / "shards").glob("*.log"))
    distinct = len(set(rows))
    return {
        "shards": shards,
        "workers": workers,
        "wall_s": wall,
        "runs_in_database": len(rows),
        "block_files": len(logs),
        "failed_blocks": len(res.failed_shards),
        "retried_blocks": sum(s.attempts > 1 for s in res.shards),
        "lost": shards - distinct,
        "duplicated": len(rows) - distinct,
    }
