"""Validation: clearance against the foundation's exact checker, exact maxima, flatness."""

from __future__ import annotations

import numpy as np
import pytest

from uavbench.trajectory.generate import TrajectoryConfig, generate_trajectory, solve_trajectory
from uavbench.trajectory.interpolation import adaptive_control_points
from uavbench.trajectory.obstacles import CylinderSet, Environment
from uavbench.trajectory.timing import allocate_times
from uavbench.trajectory.validation import (
    TrajectoryStatus,
    VehicleLimits,
    derivative_maxima,
    min_clearance,
    thrust_tilt_extrema,
    validate,
)

G = 9.81


def test_cylinder_distance_matches_exact_checker(dense250, env_from_world):
    from uavbench.benchmark.collision import ExactChecker

    chk = ExactChecker(dense250)
    env = env_from_world(dense250, exact=False)
    rng = np.random.default_rng(7)
    pts = rng.uniform([0, 0, -3], [100, 100, 33], size=(3000, 3))
    ours = env.cylinders.distance(pts)
    ref = np.array([chk.clearance(p) for p in pts]) + dense250.inflation
    np.testing.assert_allclose(ours, ref, atol=1e-9)
    # and the environment built on the checker returns the same
    np.testing.assert_allclose(env_from_world(dense250).distance(pts[:200]), ours[:200], atol=1e-9)


@pytest.fixture
def corner_traj(corner):
    world, env, path, cps, polyline = corner
    times = allocate_times(cps).segment_times_s
    traj, _, _ = solve_trajectory(cps, times)
    return traj, env, world


def test_min_clearance_is_certified_against_dense_exact_sampling(corner_traj):
    from uavbench.benchmark.collision import ExactChecker

    traj, env, world = corner_traj
    res = min_clearance(traj, env)
    chk = ExactChecker(world)
    ts = np.linspace(0, traj.duration, 40001)  # ~1 mm apart at these speeds
    P, _ = traj.sample(ts, 0)
    dense = np.array([chk.clearance(p) for p in P[:, 0, :]]) + world.inflation
    assert res.lower_bound <= dense.min() + 1e-12
    assert res.value >= dense.min() - 2e-3  # dense samples are within ~1 mm of the truth
    assert res.value - res.lower_bound <= 1e-3 + 1e-12
    assert abs(res.value - dense.min()) < 0.01  # "exact to 1 cm"
    # the corner case is a real collision: the trajectory cuts the cylinder
    assert res.value < env.uav_radius_m
    assert 1 in np.flatnonzero(res.segment_lower < env.uav_radius_m)


def test_derivative_maxima_exact_vs_dense_sampling(corner_traj):
    traj, _, _ = corner_traj
    mx = derivative_maxima(traj.position)
    # the joints too: snap is only C^0 there, and its maximum may sit on the corner
    ts = np.union1d(np.linspace(0, traj.duration, 200001), traj.breaks)
    P, _ = traj.sample(ts, 4)
    for k in range(1, 5):
        sampled = np.linalg.norm(P[:, k, :], axis=1).max()
        exact = mx["norm"][k].value
        assert exact >= sampled - 1e-9
        assert exact == pytest.approx(sampled, rel=1e-6)
        np.testing.assert_allclose(mx["axis"][k], np.abs(P[:, k, :]).max(axis=0), rtol=1e-6)


def test_thrust_and_tilt_from_flatness(corner_traj):
    traj, _, _ = corner_traj
    lim = VehicleLimits()
    ext = thrust_tilt_extrema(traj.position, lim)
    ts = np.linspace(0, traj.duration, 200001)
    P, _ = traj.sample(ts, 2)
    f = lim.mass_kg * (P[:, 2, :] + np.array([0, 0, G]))
    thrust = np.linalg.norm(f, axis=1)
    tilt = np.arctan2(np.hypot(f[:, 0], f[:, 1]), f[:, 2])
    assert ext["max_thrust"].value == pytest.approx(thrust.max(), rel=1e-7)
    assert ext["min_thrust"].value == pytest.approx(thrust.min(), rel=1e-7)
    assert ext["max_tilt"].value == pytest.approx(tilt.max(), rel=1e-6)
    # hover is m g: a trajectory at rest at its ends starts there
    assert thrust[0] == pytest.approx(lim.mass_kg * G)


def test_status_infeasible_dynamics_and_feasible(dense250):
    path = np.array([[10, 10, 5], [10, 10, 25]], dtype=float)  # straight up, no obstacle near
    env = Environment(CylinderSet(np.zeros((0, 5))), 0.25, 0.75)
    cps = adaptive_control_points(path)
    traj, _, _ = solve_trajectory(cps, allocate_times(cps).segment_times_s)
    assert validate(traj, env).status is TrajectoryStatus.FEASIBLE
    slow = VehicleLimits(max_speed_mps=1.0)
    rep = validate(traj, env, slow)
    assert rep.status is TrajectoryStatus.INFEASIBLE_DYNAMICS
    assert any("speed" in v for v in rep.violations)
    weak = VehicleLimits(max_thrust_n=1.12 * G * 1.01)
    assert validate(traj, env, weak).status is TrajectoryStatus.INFEASIBLE_DYNAMICS


def test_generate_on_a_planned_dense250_path(dense250, env_from_world, planned_dense250):
    from uavbench.benchmark.collision import ExactChecker

    _, data = planned_dense250
    env = env_from_world(dense250)
    out = generate_trajectory(data["waypoints"], env, TrajectoryConfig(timing_mode="trapezoid"))
    assert out.status in (TrajectoryStatus.FEASIBLE, TrajectoryStatus.INFEASIBLE_DYNAMICS)
    # whatever the status, a trajectory with clearance reported is collision-free when the
    # certified bound says so, checked on dense samples with the exact checker
    traj = out.trajectory
    chk = ExactChecker(dense250)
    ts = np.linspace(0, traj.duration, 20001)
    P, _ = traj.sample(ts, 0)
    dense = min(chk.clearance(p) for p in P[:, 0, :]) + dense250.inflation
    assert dense >= out.report.clearance.lower_bound - 1e-12
    assert out.report.clearance.lower_bound >= dense250.uav_radius
