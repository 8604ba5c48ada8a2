"""``uavbench bench-perf``: speed figures of the harness (scaling, overhead, wrapper cost)."""

from __future__ import annotations

import argparse
import json

from ..errors import input_phase
from ._common import positive_float, positive_int

HELP = (
    "measure the harness: 1 vs 2 Dask worker scaling, Dask's dispatch cost per block, "
    "per-run overhead, instrumentation cost"
)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--runs", type=positive_int, default=5, help="runs per shard (5)")
    p.add_argument("--time", type=positive_float, default=0.5, help="seconds per run (0.5)")
    p.add_argument(
        "--planners",
        default="RRTstar,InformedRRTstar,BITstar,AORRTC",
        help="planners of the scaling sweep (anytime ones use their full budget)",
    )
    p.add_argument("--seeds", default="0,1", help="world seeds of the scaling sweep")
    p.add_argument("--json", metavar="FILE", help="also write the figures as JSON")


def run(args: argparse.Namespace) -> int:
    from ..benchmark.config import load_config
    from ..benchmark.perf import (
        measure_dispatch,
        measure_instrumentation,
        measure_overhead,
        measure_scaling,
    )
    from ..benchmark.world import default_world

    with input_phase():
        seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
        cfg = load_config(
            seeds=seeds,
            planners=[p.strip() for p in args.planners.split(",")],
            runs=args.runs,
            time=args.time,
        )
        from ..benchmark.runner import validate_sweep

        validate_sweep(cfg)
    world = default_world()
    print(
        f"scaling: {len(seeds)} worlds x {len(cfg.planners)} planners x {args.runs} runs "
        f"x {args.time} s"
    )
    scaling = measure_scaling(cfg)
    for r in scaling:
        print(
            f"  Dask workers={r['workers']}: wall {r['wall_s']:.1f} s, "
            f"{r['runs_per_min']:.0f} runs/min, speed-up {r['speedup']:.2f}x"
        )
    d = measure_dispatch(world)
    print(
        f"dispatch: {d['extra_ms_per_block']:+.1f} ms per block through Dask vs running it "
        f"directly (median of {d['blocks']} one-run blocks of "
        f"{1e3 * d['direct_s_per_block']:.0f} ms; {d['dispatch_ms_per_block']:.1f} ms of it "
        f"outside the task); local cluster start {d['cluster_start_s']:.2f} s and close "
        f"{d['cluster_close_s']:.2f} s once per sweep"
    )
    overhead = []
    # RRTConnect ends at its first solution (milliseconds); RRT* uses its whole limit, so
    # its runs are kept short: what is measured is the cost around a run, not inside it
    for planner, runs, time_s in (("RRTConnect", 40, args.time), ("RRTstar", 10, 0.1)):
        o = measure_overhead(world, planner, runs=runs, time_s=time_s)
        overhead.append(o)
        print(
            f"overhead ({planner}, {time_s:g} s limit; medians of {o['repeats']} sweeps of "
            f"{o['runs']} and {o['runs_large']} runs): harness "
            f"{o['harness_marginal_ms']:.1f} ms per run + "
            f"{o['harness_fixed_s']:.2f} s per sweep of one block (cluster and process start,"
            " setup, logs, database);"
            f" bare SimpleSetup.solve loop {o['bare_overhead_ms']:.2f} ms per run"
        )
    inst = measure_instrumentation(world, time_s=args.time)
    print(
        f"timing wrapper: {inst['extra_us_per_iteration']:.2f} us extra per planner "
        f"iteration ({inst['wrapped_check_us']:.2f} vs {inst['bare_check_us']:.2f} us per "
        f"termination check); RRT* runs {inst['rrtstar_iterations_per_s']:.0f} iterations/s, "
        f"so the wrapper slows it by about {100 * inst['rrtstar_slowdown']:.1f} %"
    )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(
                {
                    "scaling": scaling,
                    "dispatch": d,
                    "overhead": overhead,
                    "instrumentation": inst,
                },
                fh,
                indent=1,
            )
    return 0
