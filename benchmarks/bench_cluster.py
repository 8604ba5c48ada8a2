"""Figures of the Dask sweep engine, printed in one run (the machine's load alongside).

    python benchmarks/bench_cluster.py                 # all three figures
    python benchmarks/bench_cluster.py --skip-stress   # without the 200-block stress run

1. Throughput (runs/min) of one sweep with 1 and with 2 local Dask workers, and their
   ratio (goal: >= 1.8x on 2 free cores). Anytime planners use their whole time limit, so
   the sweep's work is fixed whatever the machine.
2. Dask's dispatch overhead per block against running the same task directly, as the
   plain pool did (goal: <= 50 ms more per block).
3. 200 one-run blocks on an oversubscribed local cluster of 8 workers: every run in the
   database exactly once.
"""

from __future__ import annotations

import argparse
import os
import sys


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=5, help="runs per planner and world (5)")
    p.add_argument("--time", type=float, default=0.5, help="seconds per run (0.5)")
    p.add_argument("--blocks", type=int, default=20, help="blocks of the dispatch figure (20)")
    p.add_argument("--shards", type=int, default=200, help="blocks of the stress run (200)")
    p.add_argument("--stress-workers", type=int, default=8, help="workers of the stress run")
    p.add_argument("--skip-stress", action="store_true", help="skip the stress run")
    args = p.parse_args(argv)

    from uavbench.benchmark.config import load_config
    from uavbench.benchmark.perf import measure_dispatch, measure_scaling, measure_stress
    from uavbench.benchmark.world import default_world

    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    cfg = load_config(
        seeds=[0, 1],
        planners=["RRTstar", "InformedRRTstar", "BITstar", "AORRTC"],
        runs=args.runs,
        time=args.time,
    )
    print(f"1. throughput: 2 worlds x 4 anytime planners x {args.runs} runs x {args.time} s")
    rows = measure_scaling(cfg)
    for r in rows:
        print(
            f"   {r['workers']} Dask worker(s): {r['runs_per_min']:.0f} runs/min "
            f"(wall {r['wall_s']:.1f} s, {r['runs']} runs, {r['failed_shards']} failed blocks)"
        )
    print(f"   ratio {rows[1]['runs_per_min'] / rows[0]['runs_per_min']:.2f}x (goal >= 1.8x)")

    world = default_world()
    d = measure_dispatch(world, blocks=args.blocks)
    print(
        f"2. dispatch: {d['extra_ms_per_block']:+.1f} ms per block through Dask vs running "
        f"the same task directly (goal <= +50 ms; median of {d['blocks']} one-run blocks of "
        f"{1e3 * d['direct_s_per_block']:.0f} ms), {d['dispatch_ms_per_block']:.1f} ms of it "
        f"outside the task; once per sweep: cluster start {d['cluster_start_s']:.2f} s, "
        f"close {d['cluster_close_s']:.2f} s"
    )
    if not args.skip_stress:
        s = measure_stress(world, shards=args.shards, workers=args.stress_workers)
        print(
            f"3. stress: {s['shards']} blocks on {s['workers']} workers in {s['wall_s']:.0f} s: "
            f"{s['runs_in_database']} runs in the database, {s['block_files']} block files, "
            f"{s['lost']} lost, {s['duplicated']} duplicated, {s['failed_blocks']} failed, "
            f"{s['retried_blocks']} retried"
        )
    print(f"load average {os.getloadavg()[0]:.1f} at the end")
    return 0


if __name__ == "__main__":
    sys.exit(main())
