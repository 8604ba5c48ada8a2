"""Yaw per waypoint and adaptive distance interpolation on hand-built paths."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavbench.trajectory.interpolation import (
    InterpolationParams,
    Polyline,
    adaptive_control_points,
    clean_waypoints,
    waypoint_yaw,
)


def test_yaw_per_waypoint_and_last_takes_previous():
    p = np.array([[0, 0, 0], [1, 1, 0], [1, 3, 1], [0, 3, 1]], dtype=float)
    yaw = waypoint_yaw(p)
    np.testing.assert_allclose(yaw, [math.pi / 4, math.pi / 2, math.pi, math.pi], atol=1e-12)


def test_vertical_segment_keeps_previous_yaw():
    p = np.array([[0, 0, 0], [0, 2, 0], [0, 2, 5], [3, 2, 5]], dtype=float)
    np.testing.assert_allclose(waypoint_yaw(p), [math.pi / 2, math.pi / 2, 0.0, 0.0], atol=1e-12)


def test_clean_rejects_degenerate_paths():
    with pytest.raises(ValueError, match="two distinct"):
        clean_waypoints([[1, 2, 3], [1, 2, 3]])
    with pytest.raises(ValueError, match="finite"):
        clean_waypoints([[0, 0, 0], [np.nan, 0, 0]])
    assert clean_waypoints([[0, 0, 0], [0, 0, 0], [1, 0, 0]]).shape == (2, 3)


def test_long_spans_split_and_start_end_untouched():
    # one corner at (50, 0); legs of 50 m
    path = np.array([[0, 0, 5], [50, 0, 5], [50, 50, 5]], dtype=float)
    cps = adaptive_control_points(path)
    np.testing.assert_array_equal(cps.points[0], path[0])
    np.testing.assert_array_equal(cps.points[-1], path[-1])
    assert cps.kinds[0] == "start" and cps.kinds[-1] == "goal"
    # tp_b at 46 m and tp_f 4 m up the second leg: their span (5.66 m) < 6 is merged
    assert "merged" in cps.kinds
    k = cps.kinds.index("merged")
    np.testing.assert_allclose(cps.points[k], [48.0, 2.0, 5.0])
    # spans next to start and goal are not split (46 m and 46 m)
    d = cps.chord_lengths()
    assert d[0] == pytest.approx(math.hypot(48, 2))
    assert d[-1] == pytest.approx(math.hypot(2, 48))
    assert len(cps) == 3


def test_interior_long_span_is_split_into_ceil_parts():
    path = np.array([[0, 0, 0], [10, 0, 0], [40, 0, 0], [70, 1, 0]], dtype=float)
    p = InterpolationParams(d_fix_m=4.0, seg_min_m=6.0, seg_max_m=12.0)
    cps = adaptive_control_points(path, p)
    # tp_f(1) = (14,0) .. tp_b(2) = (36,0): 22 m > 12 -> ceil(22/12) = 2 parts
    assert cps.kinds.count("split") == 1
    k = cps.kinds.index("split")
    np.testing.assert_allclose(cps.points[k], [25.0, 0.0, 0.0])
    # the split point is on the path and takes yaw of the segment's first waypoint (0 rad)
    assert cps.yaw[k] == pytest.approx(0.0)
    assert cps.s[k] == pytest.approx(25.0)


def test_short_span_merged_to_midpoint_and_yaw_rule():
    # two corners 8 m apart: tp_f(1) and tp_b(2) coincide at the middle (capped offsets)
    path = np.array([[0, 0, 0], [20, 0, 0], [20, 8, 0], [40, 8, 0]], dtype=float)
    cps = adaptive_control_points(path)
    for a, b in zip(cps.points[1:-2], cps.points[2:-1], strict=True):
        assert np.linalg.norm(b - a) >= 6.0 - 1e-12
    np.testing.assert_array_equal(cps.points[0], path[0])
    np.testing.assert_array_equal(cps.points[-1], path[-1])
    # yaw is unwrapped and each value is a waypoint yaw
    allowed = np.unwrap(waypoint_yaw(path))
    for y in cps.yaw:
        assert (
            np.min(np.abs(allowed - y)) < 1e-12 or np.min(np.abs(allowed + 2 * np.pi - y)) < 1e-12
        )


def test_short_spans_touching_start_are_kept():
    path = np.array([[0, 0, 0], [3, 0, 0], [3, 30, 0]], dtype=float)
    cps = adaptive_control_points(path)
    # tp_b is capped at half the 3 m leg, (1.5, 0, 0); with tp_f = (3, 4, 0) it is merged
    # into (2.25, 2, 0); the 3 m span from the start is short but never merged, and the
    # 28 m span to the goal is not split
    assert cps.kinds == ("start", "merged", "goal")
    np.testing.assert_allclose(cps.points[1], [2.25, 2.0, 0.0])
    assert cps.chord_lengths()[0] < 6.0


def test_yaw_unwrapped_across_pi():
    path = np.array([[0, 0, 0], [-20, 1, 0], [-40, -1, 0], [-60, 0.5, 0]], dtype=float)
    cps = adaptive_control_points(path)
    assert np.max(np.abs(np.diff(cps.yaw))) < 0.5


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(-40, 40), st.floats(-40, 40), st.floats(0, 20)),
        min_size=3,
        max_size=8,
    )
)
def test_property_interior_spans_within_limits(raw):
    pts = np.array(raw, dtype=float)
    try:
        path = Polyline(pts)
    except ValueError:
        return
    cps = adaptive_control_points(path)
    np.testing.assert_array_equal(cps.points[0], path.points[0])
    np.testing.assert_array_equal(cps.points[-1], path.points[-1])
    d = cps.chord_lengths()
    if len(d) > 2:
        inner = d[1:-1]
        assert np.all(inner >= 6.0 - 1e-9)
        assert np.all(inner <= 12.0 + 1e-9)
    # arc-length coordinates are non-decreasing
    assert np.all(np.diff(cps.s) >= -1e-9)


def test_params_validated():
    with pytest.raises(ValueError, match="d_fix_m"):
        InterpolationParams(d_fix_m=-1)
    with pytest.raises(ValueError, match="seg_min_m"):
        InterpolationParams(seg_min_m=20, seg_max_m=12)
