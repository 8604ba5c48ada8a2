"""Time allocation modes, including toppra's limits and its failure return."""

from __future__ import annotations

import numpy as np
import pytest

from uavbench.trajectory.constants import TOPPRA_LIMIT_RTOL
from uavbench.trajectory.generate import TrajectoryConfig, generate_trajectory
from uavbench.trajectory.interpolation import adaptive_control_points
from uavbench.trajectory.obstacles import CylinderSet, Environment
from uavbench.trajectory.timing import TimingError, TimingParams, allocate_times, get_timing
from uavbench.trajectory.validation import TrajectoryStatus

PATH = np.array([[0, 0, 2], [30, 5, 4], [45, 30, 8], [70, 35, 8], [80, 60, 12]], dtype=float)


@pytest.fixture
def cps():
    return adaptive_control_points(PATH)


def test_average_speed(cps):
    r = allocate_times(cps, "average", TimingParams(speed_mps=2.0))
    np.testing.assert_allclose(r.segment_times_s, cps.chord_lengths() / 2.0)


def test_trapezoid_total_and_profile(cps):
    v, a = 2.0, 0.5
    r = allocate_times(cps, "trapezoid", TimingParams(speed_mps=v, accel_mps2=a))
    L = cps.chord_lengths().sum()
    assert r.segment_times_s.sum() == pytest.approx(L / v + v / a)
    # the first segment (~29 m) contains the whole 4 m acceleration phase
    d0 = cps.chord_lengths()[0]
    assert r.segment_times_s[0] == pytest.approx(v / a + (d0 - v * v / (2 * a)) / v)


def test_trapezoid_triangular_when_short():
    cps = adaptive_control_points(np.array([[0, 0, 0], [2, 0, 0]], dtype=float))
    r = allocate_times(cps, "trapezoid", TimingParams(speed_mps=5.0, accel_mps2=1.0))
    assert r.segment_times_s.sum() == pytest.approx(2 * np.sqrt(2 * 1.0 / 1.0))


def test_toppra_respects_its_limits(cps):
    p = TimingParams(speed_mps=2.0, accel_mps2=0.8)
    r = allocate_times(cps, "toppra", p)
    assert r.details["return_code"] == "Ok"
    ref = r.reference
    ts = np.linspace(0, ref.duration, 20000)
    v = ref(ts, 1)
    acc = ref(ts, 2)
    assert np.abs(v).max() <= p.speed_mps * (1 + TOPPRA_LIMIT_RTOL)
    assert np.abs(acc).max() <= p.accel_mps2 * (1 + TOPPRA_LIMIT_RTOL)
    # time-optimal: some axis is at its limit somewhere
    assert np.abs(v).max() > 0.98 * p.speed_mps
    # segment times add up to toppra's duration and pass through the knots
    assert r.segment_times_s.sum() == pytest.approx(ref.duration, rel=1e-9)
    knots_t = np.concatenate([[0], np.cumsum(r.segment_times_s)])
    np.testing.assert_allclose(ref(knots_t, 0), cps.points, atol=1e-6)
    # faster than the average-speed allocation at the same per-axis speed
    assert ref.duration < allocate_times(cps, "average", p).segment_times_s.sum()


def test_toppra_failure_return_is_an_error(cps, monkeypatch):
    import toppra.algorithm as algo

    def fail(self, sd_start, sd_end, return_data=False):
        self._problem_data.return_code = algo.ParameterizationReturnCode.FailUncontrollable
        return None, None, None

    monkeypatch.setattr(algo.TOPPRA, "compute_parameterization", fail)
    with pytest.raises(TimingError, match="FailUncontrollable"):
        allocate_times(cps, "toppra")
    env = Environment(CylinderSet(np.zeros((0, 5))), 0.25, 0.75)
    out = generate_trajectory(PATH, env, TrajectoryConfig(timing_mode="toppra"))
    assert out.status is TrajectoryStatus.SOLVER_FAILURE
    assert out.trajectory is None
    assert "FailUncontrollable" in out.error


def test_unknown_mode():
    with pytest.raises(ValueError, match="unknown mode"):
        get_timing("bang-bang")
    with pytest.raises(ValueError, match="speed_mps"):
        TimingParams(speed_mps=0)
