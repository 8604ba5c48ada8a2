"""Corridor constraints (OSQP) and the collision re-solve loop on a corner-cutting case."""

from __future__ import annotations

import numpy as np
import pytest

from uavbench.trajectory.corridor import CorridorParams, build_corridor
from uavbench.trajectory.generate import TrajectoryConfig, generate_trajectory, solve_trajectory
from uavbench.trajectory.interpolation import InterpolationParams
from uavbench.trajectory.polynomial import PiecewisePolynomial
from uavbench.trajectory.qp import QPParams, build_qp, get_backend
from uavbench.trajectory.timing import allocate_times
from uavbench.trajectory.validation import TrajectoryStatus, min_clearance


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


def test_corridor_requires_osqp():
    with pytest.raises(ValueError, match="osqp"):
        TrajectoryConfig(solver="kkt", constraints="corridor")
