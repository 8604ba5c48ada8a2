"""The corridor QP (lazy rows, Clarabel and OSQP) and the collision re-solve loop."""

from __future__ import annotations

import numpy as np
import pytest

from uavbench.trajectory.corridor import CorridorParams, build_corridor, solve_corridor
from uavbench.trajectory.generate import TrajectoryConfig, generate_trajectory, solve_trajectory
from uavbench.trajectory.interpolation import InterpolationParams, Polyline, adaptive_control_points
from uavbench.trajectory.obstacles import CylinderSet, Environment
from uavbench.trajectory.polynomial import PiecewisePolynomial
from uavbench.trajectory.qp import QPParams, QPStatus, build_qp, get_backend
from uavbench.trajectory.qp_backends import OSQPBackend
from uavbench.trajectory.timing import allocate_times
from uavbench.trajectory.validation import (
    TrajectoryStatus,
    VehicleLimits,
    derivative_maxima,
    min_clearance,
)


def _dense_exact_clearance(traj, world):
    from uavbench.benchmark.collision import ExactChecker

    chk = ExactChecker(world)
    P, _ = traj.sample(np.linspace(0, traj.duration, 20001), 0)
    return min(chk.clearance(p) for p in P[:, 0, :]) + world.inflation


def test_unconstrained_cuts_the_cylinder_corridor_does_not(corner):
    world, env, _, cps, path = corner
    T = allocate_times(cps).segment_times_s
    free, _, _ = solve_trajectory(cps, T)
    assert _dense_exact_clearance(free, world) < world.uav_radius  # the case is real

    cfg = TrajectoryConfig(solver="osqp", constraints="corridor")
    traj, res, rows = solve_trajectory(cps, T, cfg, env=env, path=path)
    assert rows > 0
    assert res.status.value == "solved"
    # every sample point satisfies its half-planes
    qp = build_qp(cps.points, T, QPParams())
    kkt = get_backend("kkt").solve(qp)
    ref = PiecewisePolynomial(qp.coefficients(kkt.X), T)
    cor = build_corridor(qp, cps, path, env, ref, cfg.corridor, 9.81, 9.81)
    assert len(cor.offsets) > 0
    t = traj.breaks[cor.sample_segments] + cor.sample_s * traj.segment_times[cor.sample_segments]
    P, _ = traj.sample(t, 0)
    lhs = np.einsum("kd,kd->k", cor.normals, P[:, 0, :])
    assert np.all(lhs >= cor.offsets - 1e-6)
    # and the whole trajectory clears the cylinder by the UAV radius (exact checker)
    assert _dense_exact_clearance(traj, world) >= world.uav_radius
    assert min_clearance(traj, env).lower_bound >= world.uav_radius


def test_corridor_speed_bounds_hold_at_samples(corner):
    world, env, _, cps, path = corner
    T = allocate_times(cps).segment_times_s
    # three segments: rest up to jerk leaves 4 free coefficients per axis, up to snap only 2,
    # too few to slow down by 10 % everywhere
    qp3 = QPParams(boundary_order=3)
    cfg = TrajectoryConfig(solver="osqp", constraints="corridor", qp=qp3)
    free, _, _ = solve_trajectory(cps, T, cfg, env=env, path=path)
    P, _ = free.sample(np.linspace(0, free.duration, 4000), 1)
    box = 0.9 * np.abs(P[:, 1, :]).max()  # binds: 10 % below the unbounded maximum
    vmax = box * np.sqrt(3)
    cfg_tight = TrajectoryConfig(
        solver="osqp",
        constraints="corridor",
        qp=qp3,
        limits=type(cfg.limits)(max_speed_mps=vmax),
    )
    traj, _, _ = solve_trajectory(cps, T, cfg_tight, env=env, path=path)
    qp = build_qp(cps.points, T, qp3)
    cor = build_corridor(qp, cps, path, env, None, CorridorParams(), vmax, 9.81)
    G, lo, hi = cor.inequalities.G, cor.inequalities.lower, cor.inequalities.upper
    kinds = np.array(cor.inequalities.kinds)
    # evaluate the rows on the solution's stacked coefficients
    a = traj.position.a.copy()
    a[:, 0, :] -= qp.offset
    x = a.reshape(-1, 3).T.ravel()
    g = G @ x
    sel = kinds == "speed"
    assert sel.any()
    assert np.all(g[sel] <= hi[sel] + 1e-6) and np.all(g[sel] >= lo[sel] - 1e-6)
    assert np.max(np.abs(g[sel])) == pytest.approx(box, rel=1e-6)  # active somewhere


def test_too_tight_dynamic_bounds_are_a_clear_solver_failure(corner):
    world, env, path_pts, _, _ = corner
    from uavbench.trajectory.validation import VehicleLimits

    cfg = TrajectoryConfig(
        solver="osqp", constraints="corridor", limits=VehicleLimits(max_speed_mps=1.0)
    )
    out = generate_trajectory(path_pts, env, cfg)
    assert out.status is TrajectoryStatus.SOLVER_FAILURE
    assert "infeasible" in out.error and "segment times are too short" in out.error


def test_resolve_loop_fixes_the_corner_cut(corner):
    world, env, path_pts, _, _ = corner
    # seg_min small: tp_b and tp_f stay on the path (no corner midpoint), so the first
    # trajectory rounds the corner through the cylinder
    cfg = TrajectoryConfig(interpolation=InterpolationParams(seg_min_m=1.0))
    first = generate_trajectory(
        path_pts, env, TrajectoryConfig(interpolation=cfg.interpolation, max_resolve_rounds=0)
    )
    assert first.status is TrajectoryStatus.COLLISION
    assert "re-solve" in first.error
    out = generate_trajectory(path_pts, env, cfg)
    assert out.status is TrajectoryStatus.FEASIBLE
    assert out.rounds >= 1 and out.inserted >= 1
    assert "inserted" in out.control_points.kinds
    assert _dense_exact_clearance(out.trajectory, world) >= world.uav_radius


def test_repair_moves_an_off_path_merged_point_out_of_the_cylinder(corner):
    world, env, path_pts, _, _ = corner
    # with the paper's seg_min the corner pair merges into (18, 2): inside the cylinder
    out = generate_trajectory(path_pts, env, TrajectoryConfig())
    assert out.status is TrajectoryStatus.FEASIBLE
    assert out.inserted >= 1
    assert _dense_exact_clearance(out.trajectory, world) >= world.uav_radius


def test_corridor_requires_a_solver_with_inequalities():
    with pytest.raises(ValueError, match="takes inequalities"):
        TrajectoryConfig(solver="kkt", constraints="corridor")


def _zigzag(corners: int, leg_m: float = 20.0, gap_m: float = 0.8):
    """A path turning 75 degrees left and right, a cylinder (radius 1 m) inside each bend.

    Each cylinder is ``gap_m`` from both legs: the planned path keeps the planner's 0.75 m,
    but the trajectory through the interpolated control points cuts the corners.
    """
    pts, heading = [np.array([0.0, 0.0, 5.0])], 0.0
    for i in range(corners + 1):
        pts.append(pts[-1] + leg_m * np.array([np.cos(heading), np.sin(heading), 0.0]))
        heading += (1 if i % 2 == 0 else -1) * np.deg2rad(75.0)
    pts = np.array(pts)
    rows = []
    for i in range(1, len(pts) - 1):
        u_in = (pts[i] - pts[i - 1]) / np.linalg.norm(pts[i] - pts[i - 1])
        u_out = (pts[i + 1] - pts[i]) / np.linalg.norm(pts[i + 1] - pts[i])
        w = (u_out - u_in) / np.linalg.norm(u_out - u_in)
        c = pts[i] + w * (1.0 + gap_m) / np.linalg.norm(np.cross(w, u_in))
        rows.append([c[0], c[1], 1.0, 0.0, 10.0])
    return pts, Environment(CylinderSet(rows), 0.25, 0.75)


def _zigzag_qp(corners: int):
    pts, env = _zigzag(corners)
    path = Polyline(pts)
    cps = adaptive_control_points(path)
    T = allocate_times(cps).segment_times_s
    qp = build_qp(cps.points, T, QPParams())
    x0 = get_backend("kkt").solve(qp).X
    return path, env, cps, T, qp, x0


@pytest.mark.parametrize("corners", [2, 3])
def test_lazy_corridor_is_the_dense_optimum_feasible_and_clear(corners):
    path, env, cps, T, qp, x0 = _zigzag_qp(corners)
    free = PiecewisePolynomial(qp.coefficients(x0), T)
    assert min_clearance(free, env).value < env.uav_radius_m  # the case is real
    lazy = solve_corridor(
        qp, cps, path, env, get_backend("clarabel"), x0, CorridorParams(), 10, 9.81
    )
    assert lazy.result.status is QPStatus.SOLVED, lazy.result.message
    dense_rows = lazy.corridor.inequalities
    assert 0 < lazy.kept.sum() < 0.1 * dense_rows.n_rows  # most rows are never needed
    x = lazy.result.X.T.ravel()
    assert dense_rows.violation(x) <= 1e-6  # feasible for every dense row
    # an independent solver on the dense formulation: OSQP (ADMM on the raw coefficients,
    # cold start, every row), eps 1e-9 with polishing, bounded by its iteration cap
    dense = OSQPBackend(warm_start_from_kkt=False).solve(qp, dense_rows)
    assert dense.status is QPStatus.SOLVED, dense.message
    c_lazy = qp.true_cost(qp.coefficients(lazy.result.X))
    c_dense = qp.true_cost(qp.coefficients(dense.X))
    assert c_lazy == pytest.approx(c_dense, rel=1e-6)
    pl = PiecewisePolynomial(qp.coefficients(lazy.result.X), T)
    pd = PiecewisePolynomial(qp.coefficients(dense.X), T)
    ts = np.linspace(0.0, pl.duration, 4001)
    np.testing.assert_allclose(pl.sample(ts, 0), pd.sample(ts, 0), rtol=0, atol=1e-5)
    # the exact checks: certified clearance and exact speed/acceleration maxima
    assert min_clearance(pl, env).lower_bound >= env.uav_radius_m
    mx = derivative_maxima(pl, 2)
    assert mx["norm"][1].value <= 10.0 and mx["norm"][2].value <= 9.81


def test_a_control_point_inside_an_obstacle_is_infeasible():
    path, env, cps, T, qp, x0 = _zigzag_qp(2)
    p = cps.points[len(cps) // 2]
    blocked = np.vstack([env.cylinders.data, [p[0] + 1.1, p[1], 1.0, 0.0, 10.0]])
    env2 = Environment(CylinderSet(blocked), 0.25, 0.75)  # surface 0.1 m from the point
    res = solve_corridor(
        qp, cps, path, env2, get_backend("clarabel"), x0, CorridorParams(), 10, 9.81
    )
    assert res.result.status is QPStatus.INFEASIBLE, res.result.message
    assert res.result.X is None
    assert res.rounds == 0  # the control point's row is constant: no solve needed
    assert f"control point {len(cps) // 2} has clearance 0.100 m" in res.result.message
    # the ground truth from an independent solver on every dense row
    dense = OSQPBackend(warm_start_from_kkt=False).solve(qp, res.corridor.inequalities)
    assert dense.status is QPStatus.INFEASIBLE, dense.message


def test_a_speed_limit_below_the_timing_is_infeasible_and_diagnosed():
    pts, env = _zigzag(2)
    cfg = TrajectoryConfig(
        solver="clarabel", constraints="corridor", limits=VehicleLimits(max_speed_mps=1.0)
    )
    out = generate_trajectory(pts, env, cfg)
    assert out.status is TrajectoryStatus.SOLVER_FAILURE
    assert out.qp.status is QPStatus.INFEASIBLE
    assert "segment times are too short" in out.error


def test_dips_between_samples_are_fixed_by_denser_samples():
    pts, env = _zigzag(2)
    # sparse samples and no margin: the rows hold at the samples, the trajectory dips
    # between them, validation finds it, and the pipeline doubles the samples there
    sparse = CorridorParams(sample_spacing_m=6.0, min_samples=1, margin_m=0.0)
    cfg = TrajectoryConfig(solver="clarabel", constraints="corridor", corridor=sparse)
    out = generate_trajectory(pts, env, cfg)
    assert out.status is TrajectoryStatus.FEASIBLE
    assert out.extra["corridor_refinements"] >= 1
    assert out.inserted == 0  # fixed by samples, not by moving the control points
    assert out.report.clearance.lower_bound >= env.uav_radius_m
