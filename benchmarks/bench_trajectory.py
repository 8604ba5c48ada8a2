"""Measured figures of the trajectory room (issue 5, "Measured").

1. QP solve time for 10, 30, 60 and 120 segments: the direct KKT solve, OSQP on the same
   equality-only problem (cold start, and warm-started from KKT as the pipeline does),
   and OSQP with corridor half-planes and speed/acceleration bounds. Control points are
   a seeded random walk with 6-12 m steps (what adaptive interpolation yields); for the
   corridor, one cylinder (radius 1 m) stands 2-3 m beside every segment. Median of
   ``--repeats`` solves, wall time of the numerical solve only (no problem building).
2. On the default world (dense250): the best ``BDIPRRTstar+greedy`` path of ``--runs``
   seeded runs (each planned in its own process: OMPL takes one seed per process), then
   the trajectory under each timing mode (and with the corridor): certified minimum
   clearance, maximum deviation from the path, derivative maxima (norm and largest
   per-axis magnitude; the paper's Fig. 12 has jerk and snap within +-1), thrust, tilt,
   total duration.

Usage: ``python benchmarks/bench_trajectory.py [--repeats 5] [--runs 5] [--time 5]``.
Timings depend on the machine and its load; the numbers in the room's README were taken
on a shared 2-core machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _walk(rng: np.random.Generator, m: int) -> np.ndarray:
    d = rng.normal(size=(m, 3))
    d[:, 2] *= 0.2
    d /= np.linalg.norm(d, axis=1)[:, None]
    d *= rng.uniform(6.0, 12.0, size=(m, 1))
    return np.vstack([np.zeros(3), np.cumsum(d, axis=0)]) + np.array([0.0, 0.0, 50.0])


def _corridor_env(points: np.ndarray, rng: np.random.Generator):
    from uavbench.trajectory.obstacles import CylinderSet, Environment

    rows = []
    for a, b in zip(points[:-1], points[1:], strict=True):
        mid = 0.5 * (a + b)
        t = (b - a)[:2] / np.linalg.norm((b - a)[:2])
        nrm = np.array([-t[1], t[0]]) * rng.choice([-1.0, 1.0])
        c = mid[:2] + nrm * (1.0 + rng.uniform(2.0, 3.0))
        rows.append([c[0], c[1], 1.0, 0.0, 100.0])
    return Environment(CylinderSet(rows), 0.25, 0.75)


def bench_qp(repeats: int) -> None:
    from uavbench.trajectory.corridor import CorridorParams, build_corridor
    from uavbench.trajectory.interpolation import ControlPoints, Polyline
    from uavbench.trajectory.polynomial import PiecewisePolynomial
    from uavbench.trajectory.qp import QPParams, build_qp
    from uavbench.trajectory.qp_backends import KKTBackend, OSQPBackend

    print(f"QP solve time (order 7, x/y/z, median of {repeats}; ms)")
    print(
        f"{'segments':>8} {'KKT':>8} {'OSQP cold':>10} {'max|dp| m':>10} "
        f"{'OSQP warm':>10} {'OSQP corr.':>11} {'rows':>6} {'iters':>6}"
    )
    for m in (10, 30, 60, 120):
        rng = np.random.default_rng(m)
        pts = _walk(rng, m)
        T = np.linalg.norm(np.diff(pts, axis=0), axis=1) / 2.0
        qp = build_qp(pts, T, QPParams())
        kkt = [KKTBackend().solve(qp) for _ in range(repeats)]
        cold = [OSQPBackend(warm_start_from_kkt=False).solve(qp) for _ in range(repeats)]
        warm = [OSQPBackend().solve(qp, None, kkt[0].X) for _ in range(repeats)]
        pk = PiecewisePolynomial(qp.coefficients(kkt[0].X), T)
        po = PiecewisePolynomial(qp.coefficients(cold[0].X), T)
        ts = np.linspace(0, pk.duration, 5000)
        dev = float(np.max(np.abs(pk.sample(ts, 0) - po.sample(ts, 0))))
        env = _corridor_env(pts, rng)
        path = Polyline(pts)
        cps = ControlPoints.build(list(pts), list(path.s), ["cp"] * len(pts), path)
        cor = build_corridor(qp, cps, path, env, pk, CorridorParams(), 10.0, 9.81)
        corr = [OSQPBackend().solve(qp, cor.inequalities, kkt[0].X)]  # slow: one solve
        statuses = {r.status.value for r in kkt + cold + warm + corr}
        med = lambda rs: 1e3 * statistics.median(r.solve_time_s for r in rs)  # noqa: E731
        print(
            f"{m:>8} {med(kkt):>8.2f} {med(cold):>10.1f} {dev:>10.1e} {med(warm):>10.1f} "
            f"{med(corr):>11.1f} {cor.inequalities.n_rows:>6} {corr[0].iterations:>6}"
            + ("" if statuses == {"solved"} else f"  statuses {sorted(statuses)}")
        )


def best_bdip_path(runs: int, time_s: float, folder: Path) -> dict:
    best = None
    for seed in range(1, runs + 1):
        out = folder / f"bdip_{seed}.json"
        cmd = [
            sys.executable,
            "-m",
            "uavbench",
            "plan",
            "--planner",
            "BDIPRRTstar+greedy",
            "--time",
            str(time_s),
            "--planner-seed",
            str(seed),
            "--out",
            str(out),
        ]
        subprocess.run(cmd, capture_output=True, timeout=600)
        if not out.exists():
            continue
        data = json.loads(out.read_text())
        if data.get("solved") and (best is None or data["length_m"] < best["length_m"]):
            best = data | {"seed": seed}
    if best is None:
        raise SystemExit("no BDIPRRTstar+greedy run solved dense250")
    return best


def bench_default_world(runs: int, time_s: float) -> None:
    from uavbench.benchmark.collision import ExactChecker
    from uavbench.benchmark.world import default_world
    from uavbench.trajectory.generate import TrajectoryConfig, generate_trajectory
    from uavbench.trajectory.obstacles import CylinderSet, Environment

    world = default_world("dense250")
    with tempfile.TemporaryDirectory() as tmp:
        path = best_bdip_path(runs, time_s, Path(tmp))
    print(
        f"\ndense250, best BDIPRRTstar+greedy of {runs} runs ({time_s:g} s each): seed "
        f"{path['seed']}, {path['length_m']:.2f} m ({path['length_over_straight']:.3f} x "
        f"straight), {len(path['waypoints'])} waypoints"
    )
    rows = [[c.x, c.y, c.radius, c.z_min, c.z_max] for c in world.cylinders]
    env = Environment(
        CylinderSet(rows), world.uav_radius, world.inflation, ExactChecker(world).clearance
    )
    configs = [
        ("average", TrajectoryConfig(timing_mode="average")),
        ("trapezoid", TrajectoryConfig(timing_mode="trapezoid")),
        ("toppra", TrajectoryConfig(timing_mode="toppra")),
        ("avg+corridor", TrajectoryConfig(solver="osqp", constraints="corridor")),
    ]
    head = (
        f"{'mode':>13} {'status':>19} {'dur s':>6} {'clear m':>8} {'dev m':>6} "
        f"{'|v|':>5} {'|a|':>5} {'|j|':>5} {'|s|':>6} {'ax j':>5} {'ax s':>6} "
        f"{'T N':>6} {'tilt':>5} {'segs':>4} {'rnd':>3} {'ms':>6}"
    )
    print(head)
    for name, cfg in configs:
        t0 = time.perf_counter()
        r = generate_trajectory(path["waypoints"], env, cfg)
        dt = time.perf_counter() - t0
        if r.trajectory is None:
            print(f"{name:>13} {r.status.value:>19}  {r.error}")
            continue
        s = r.report.summary()
        ax = r.report.maxima["axis"]
        extra = ""
        if r.timing is not None and "toppra_duration_s" in r.timing.details:
            extra = f"  (toppra's own spline: {r.timing.details['toppra_duration_s']:.1f} s)"
        print(
            f"{name:>13} {r.status.value:>19} {r.trajectory.duration:>6.1f} "
            f"{s['min_clearance_m']:>8.3f} {r.extra['max_deviation_m']:>6.2f} "
            f"{s['max_speed_mps']:>5.2f} {s['max_acceleration_mps2']:>5.2f} "
            f"{s['max_jerk_mps3']:>5.2f} {s['max_snap_mps4']:>6.2f} {ax[3].max():>5.2f} "
            f"{ax[4].max():>6.2f} {s['max_thrust_n']:>6.2f} {s['max_tilt_rad']:>5.3f} "
            f"{r.trajectory.position.n_segments:>4} {r.rounds:>3} {1e3 * dt:>6.0f}{extra}"
        )
    print(
        "clear = certified min distance to a cylinder surface (need >= 0.25 m); dev = max "
        "distance from the planned path; |.| = max norm, ax = max per-axis magnitude; "
        "ms = whole pipeline incl. validation."
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--runs", type=int, default=5, help="BDIP runs on dense250")
    ap.add_argument("--time", type=float, default=5.0, help="time limit per BDIP run, s")
    ap.add_argument("--skip-world", action="store_true")
    args = ap.parse_args()
    bench_qp(args.repeats)
    if not args.skip_world:
        bench_default_world(args.runs, args.time)


if __name__ == "__main__":
    main()
