"""Measured figures of the trajectory room (``docs/trajectory.md`` quotes them).

1. **The corridor QP** on generated instances of 10, 30, 60 and 120 segments, *feasible by
   construction*, and two *known-infeasible* ones of 60 segments. A random walk of 6-12 m
   steps (what adaptive interpolation yields) is the planned path and its vertices the
   control points (2 m/s); one cylinder (radius 1 m) stands beside every segment, pushed
   out from the path until a certificate trajectory satisfies every corridor row with
   2 cm to spare: the equality-feasible spline closest, in least squares, to the planned
   path at the sample points. The hybrid optimum cuts closer than that spline, so rows are
   active. Infeasible: (a) ``blocked``: one more cylinder 0.1 m from a control point (the
   trajectory must pass through it, and the UAV radius is 0.25 m); (b) ``slow``: a speed
   limit of 1 m/s on segment times planned at 2 m/s average. For each instance: the dense
   rows, the rows the lazy generation kept, the solver, the median wall time of the whole
   position solve (QP build, the unconstrained start, the rows, every solve, the exact
   checks and refinements), the status, the exact checks of the result (certified
   clearance, exact speed and acceleration maxima) and an independent dense solve of all
   rows by Clarabel (status, time, relative cost difference). ``--dense-osqp`` adds the
   former formulation (OSQP at 1e-9 on all rows) for comparison: slow.
2. On the default world (dense250): the best ``BDIPRRTstar+greedy`` path of ``--runs``
   seeded runs (each planned in its own process: OMPL takes one seed per process), then
   the trajectory under each timing mode (and with the corridor): certified minimum
   clearance, maximum deviation from the path, derivative maxima (norm and largest
   per-axis magnitude; the paper's Fig. 12 has jerk and snap within +-1), thrust, tilt,
   total duration.

Usage: ``python benchmarks/bench_trajectory.py [--repeats 21] [--runs 5] [--time 5]
[--skip-world] [--dense-osqp]``. Timings depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

#: Slack the certificate trajectory keeps on every corridor row of a feasible instance, m.
CERTIFICATE_MARGIN_M = 0.02
#: The planner's inflation in the generated instances (dense250's: radius + margin), m.
INFLATION_M = 0.75
UAV_RADIUS_M = 0.25


@dataclass
class Instance:
    """A corridor QP: control points on a planned path, cylinders, limits."""

    name: str
    cps: object
    path: object
    env: object
    times: np.ndarray
    max_speed_mps: float = 10.0
    max_accel_mps2: float = 9.81
    known: str = "feasible"


#: Largest turn between two steps of the generated paths, rad (100 degrees: sharper than
#: the greedy-shortened paths of dense250, whose turns stay below about 60 degrees).
MAX_TURN_RAD = np.deg2rad(100.0)


def _walk(rng: np.random.Generator, m: int) -> np.ndarray:
    """``m`` steps of 6-12 m, turning at most ``MAX_TURN_RAD``, climbing at most 1 in 5."""
    heading = rng.uniform(-np.pi, np.pi) + np.cumsum(rng.uniform(-MAX_TURN_RAD, MAX_TURN_RAD, m))
    d = np.column_stack([np.cos(heading), np.sin(heading), rng.uniform(-0.2, 0.2, m)])
    d /= np.linalg.norm(d, axis=1)[:, None]
    d *= rng.uniform(6.0, 12.0, size=(m, 1))
    return np.vstack([np.zeros(3), np.cumsum(d, axis=0)]) + np.array([0.0, 0.0, 50.0])


def _certificate(qp, seg: np.ndarray, s: np.ndarray, refs: np.ndarray) -> np.ndarray:
    """The equality-feasible spline closest to the references at the samples, ``(N, 3)``.

    ``min sum_k |p(s_k) - r_k|^2 + 1e-6 x^T H x`` subject to the QP's equalities, per axis
    (a direct KKT solve; shifted coordinates like the QP's).
    """
    refs = refs - qp.offset
    n1 = qp.n_coeffs
    V = s[:, None] ** np.arange(n1)[None, :]
    rows = np.repeat(np.arange(len(s)), n1)
    cols = (seg[:, None] * n1 + np.arange(n1)[None, :]).ravel()
    B = sp.csr_matrix((V.ravel(), (rows, cols)), shape=(len(s), qp.n_vars))
    Hf = (B.T @ B + 1e-6 * qp.H).tocsc()
    K = sp.bmat([[2 * Hf, qp.A.T], [qp.A, None]], format="csc")
    rhs = np.vstack([2 * (B.T @ refs), qp.B])
    return spla.splu(K).solve(rhs)[: qp.n_vars]


def _segment_distance_xy(c: np.ndarray, pts: np.ndarray) -> float:
    """Horizontal distance from point ``c`` (2,) to the polyline ``pts`` (k, 3)."""
    a, b = pts[:-1, :2], pts[1:, :2]
    ab = b - a
    t = np.clip(np.sum((c - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-300), 0, 1)
    return float(np.min(np.linalg.norm(a + t[:, None] * ab - c, axis=1)))


def feasible_instance(m: int, seed: int) -> Instance:
    """Cylinders beside every segment, each as close as the certificate allows (docstring)."""
    from uavbench.trajectory.corridor import (
        CorridorParams,
        build_corridor,
        flatten_samples,
        interior_samples,
        projected_references,
    )
    from uavbench.trajectory.interpolation import ControlPoints, Polyline
    from uavbench.trajectory.obstacles import CylinderSet, Environment
    from uavbench.trajectory.polynomial import PiecewisePolynomial
    from uavbench.trajectory.qp import QPParams, build_qp
    from uavbench.trajectory.qp_backends import KKTBackend

    rng = np.random.default_rng(seed)
    pts = _walk(rng, m)
    path = Polyline(pts)
    kinds = ["start", *["waypoint"] * (m - 1), "goal"]
    cps = ControlPoints.build(list(pts), list(path.s), kinds, path)
    times = cps.chord_lengths() / 2.0
    params = CorridorParams()
    qp = build_qp(pts, times, QPParams())
    x0 = KKTBackend().solve(qp).X
    seg, s = flatten_samples(interior_samples(cps, params))
    p0 = PiecewisePolynomial(qp.coefficients(x0), times)
    tk = p0.breaks[seg] + s * times[seg]
    q0 = p0.sample(tk, 0)[:, 0, :]
    refs = projected_references(cps, path, seg, q0)  # the corridor's own references
    xf = _certificate(qp, seg, s, refs)
    pf = PiecewisePolynomial(qp.coefficients(xf), times)
    qf = pf.sample(tk, 0)[:, 0, :]
    required = UAV_RADIUS_M + params.margin_m
    rows = []
    for i in range(m):
        a, b = pts[i], pts[i + 1]
        base = a + rng.uniform(0.3, 0.7) * (b - a)
        tan = (b - a)[:2] / np.linalg.norm((b - a)[:2])
        nrm = np.array([-tan[1], tan[0]]) * rng.choice([-1.0, 1.0])
        for off in np.arange(1.0 + INFLATION_M, 1.0 + 6.0, 0.05):
            c = base[:2] + nrm * off
            if _segment_distance_xy(c, pts) - 1.0 < INFLATION_M:
                continue
            cyl = CylinderSet([[c[0], c[1], 1.0, 0.0, 100.0]])
            dr = cyl.distances(refs)[:, 0]
            near = (dr < params.near_m) | (cyl.distances(q0)[:, 0] < params.near_m)
            if not np.any(near):
                rows.append([c[0], c[1], 1.0, 0.0, 100.0])
                break
            q = cyl.nearest_points(refs[near], np.zeros(int(near.sum()), dtype=int))
            n = refs[near] - q
            n /= np.linalg.norm(n, axis=1)[:, None]
            slack = np.einsum("kd,kd->k", n, qf[near] - q) - required
            if dr[near].min() >= required and slack.min() >= CERTIFICATE_MARGIN_M:
                rows.append([c[0], c[1], 1.0, 0.0, 100.0])
                break
    env = Environment(CylinderSet(rows), UAV_RADIUS_M, INFLATION_M)
    inst = Instance(f"feasible-{m}", cps, path, env, times)
    # the certificate, checked on the dense rows exactly as the solver will see them
    cor = build_corridor(qp, cps, path, env, p0, params, inst.max_speed_mps, inst.max_accel_mps2)
    slack = cor.inequalities.slack(xf.T.ravel())
    if slack.min() < 0:
        bad = np.flatnonzero(slack < 0)
        kinds = sorted({cor.inequalities.kinds[i] for i in bad})
        raise RuntimeError(
            f"instance {inst.name}: certificate violates {bad.size} rows ({', '.join(kinds)}) "
            f"by up to {-slack.min():.3g}"
        )
    return inst


def blocked_instance(base: Instance) -> Instance:
    """``base`` with one more cylinder 0.1 m from its middle control point (infeasible)."""
    from uavbench.trajectory.obstacles import CylinderSet, Environment

    j = len(base.cps) // 2
    p, a, b = base.cps.points[j], base.cps.points[j - 1], base.cps.points[j + 1]
    out = (p - a)[:2] / np.linalg.norm((p - a)[:2]) + (p - b)[:2] / np.linalg.norm((p - b)[:2])
    out = out / np.linalg.norm(out) if np.linalg.norm(out) > 1e-9 else np.array([1.0, 0.0])
    c = p[:2] + out * (1.0 + 0.1)  # surface 0.1 m from the control point, outside the bend
    rows = np.vstack([base.env.cylinders.data, [c[0], c[1], 1.0, 0.0, 100.0]])
    env = Environment(CylinderSet(rows), UAV_RADIUS_M, INFLATION_M)
    return Instance(
        f"blocked-{len(base.times)}",
        base.cps,
        base.path,
        env,
        base.times,
        known=f"infeasible: control point {j} is 0.1 m from a cylinder (needs 0.25 m)",
    )


def slow_instance(base: Instance) -> Instance:
    """``base`` with a 1 m/s speed limit on times planned at 2 m/s average (infeasible)."""
    return Instance(
        f"slow-{len(base.times)}",
        base.cps,
        base.path,
        base.env,
        base.times,
        max_speed_mps=1.0,
        known="infeasible: 1 m/s limit, segments timed for 2 m/s",
    )


def position_solve(inst: Instance, backend_name: str):
    """The whole corridor position solve: (CorridorSolve, qp, wall time s)."""
    from uavbench.trajectory.corridor import CorridorParams, solve_corridor
    from uavbench.trajectory.qp import QPParams, build_qp, get_backend

    backend = get_backend(backend_name)
    t0 = time.perf_counter()
    qp = build_qp(inst.cps.points, inst.times, QPParams())
    space = qp.spline_space()  # as the pipeline does (generate.solve_trajectory)
    x0 = space.M @ space.unconstrained((0, 1, 2))
    sol = solve_corridor(
        qp,
        inst.cps,
        inst.path,
        inst.env,
        backend,
        x0,
        CorridorParams(),
        inst.max_speed_mps,
        inst.max_accel_mps2,
    )
    return sol, qp, time.perf_counter() - t0


def _exact_checks(inst: Instance, qp, sol) -> str:
    """Certified clearance and exact speed/acceleration maxima of the result."""
    from uavbench.trajectory.polynomial import PiecewisePolynomial
    from uavbench.trajectory.validation import derivative_maxima, min_clearance

    if sol.result.X is None:
        return "-"
    pp = PiecewisePolynomial(qp.coefficients(sol.result.X), inst.times)
    clear = min_clearance(pp, inst.env)
    mx = derivative_maxima(pp, 2)
    ok = (
        clear.lower_bound >= inst.env.uav_radius_m
        and mx["norm"][1].value <= inst.max_speed_mps * (1 + 1e-9)
        and mx["norm"][2].value <= inst.max_accel_mps2 * (1 + 1e-9)
    )
    return (
        f"{'ok' if ok else 'FAIL'} (clear >= {clear.lower_bound:.3f} m, "
        f"|v| {mx['norm'][1].value:.2f}, |a| {mx['norm'][2].value:.2f})"
    )


def bench_qp(repeats: int, dense_osqp: bool) -> None:
    from uavbench.trajectory.qp_backends import ClarabelBackend, OSQPBackend

    print(
        f"Corridor QP (order 7, x/y/z; median of {repeats} whole position solves, wall and "
        "CPU time; dense reference: Clarabel on every row)"
    )
    head = (
        f"{'instance':>13} {'rows':>6} {'kept':>5} {'solver':>8} {'solves':>6} "
        f"{'wall ms':>8} {'cpu ms':>7} {'status':>10}  {'exact checks':<42} "
        f"{'dense':>10} {'ms':>6} {'cost rel':>9}"
    )
    print(head)
    instances = {m: feasible_instance(m, seed=m) for m in (10, 30, 60, 120)}
    runs = list(instances.values())
    runs += [blocked_instance(instances[60]), slow_instance(instances[60])]
    for inst in runs:
        for backend in ("clarabel", "osqp"):
            wall, cpu = [], []
            for _ in range(repeats):
                c0 = time.process_time()
                sol, qp, dt = position_solve(inst, backend)
                cpu.append(time.process_time() - c0)
                wall.append(dt)
            d = sol.result.details
            dense = ClarabelBackend().solve(qp, sol.corridor.inequalities)
            rel = "-"
            if dense.X is not None and sol.result.X is not None:
                c_lazy = qp.true_cost(qp.coefficients(sol.result.X))
                c_dense = qp.true_cost(qp.coefficients(dense.X))
                rel = f"{(c_lazy - c_dense) / c_dense:+.1e}"
            print(
                f"{inst.name:>13} {d.get('candidate_rows', 0):>6} {d.get('kept_rows', 0):>5} "
                f"{backend:>8} {d.get('rounds', 0):>6} {1e3 * statistics.median(wall):>8.1f} "
                f"{1e3 * statistics.median(cpu):>7.1f} {sol.result.status.value:>10}  "
                f"{_exact_checks(inst, qp, sol):<42} {dense.status.value:>10} "
                f"{1e3 * dense.solve_time_s:>6.0f} {rel:>9}"
            )
        if inst.known != "feasible":
            print(f"{'':>13} ({inst.known})")
        if dense_osqp:
            old = OSQPBackend().solve(qp, sol.corridor.inequalities)
            print(
                f"{'':>13} former formulation, OSQP 1e-9 on all {sol.corridor.n_rows} rows: "
                f"{old.status.value} in {1e3 * old.solve_time_s:.0f} ms ({old.iterations} it.)"
            )
    print(
        "rows = dense rows, kept = rows in the last solve, solves = backend solves, wall/cpu "
        "= the whole position solve (QP build, unconstrained start, rows, every solve), "
        "exact checks = certified clearance >= UAV radius and exact |v|, |a| within the "
        "limits, cost rel = (lazy - dense) / dense hybrid cost."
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
        ("avg+corridor", TrajectoryConfig(solver="clarabel", constraints="corridor")),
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
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--runs", type=int, default=5, help="BDIP runs on dense250")
    ap.add_argument("--time", type=float, default=5.0, help="time limit per BDIP run, s")
    ap.add_argument("--skip-world", action="store_true")
    ap.add_argument("--dense-osqp", action="store_true", help="also the former dense OSQP solve")
    args = ap.parse_args()
    bench_qp(args.repeats, args.dense_osqp)
    if not args.skip_world:
        bench_default_world(args.runs, args.time)


if __name__ == "__main__":
    main()
