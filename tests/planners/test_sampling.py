"""Ellipsoid and shell sampling: containment, the inner hole, the volume distribution."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from uavbench.planners.sampling import BallShellSource, BoxSource, Ellipsoid, rotation_to

FOCI = [
    ((10.0, 10.0, 5.0), (75.0, 75.0, 25.0)),
    ((0.0, 0.0, 0.0), (0.0, 0.0, 4.0)),  # along z
    ((3.0, 3.0), (20.0, 20.0)),  # 2-D
]


def _quad(ell: Ellipsoid, pts: np.ndarray) -> np.ndarray:
    """|x_ball| of points: the ellipsoid's own norm (1 on its surface)."""
    return np.linalg.norm(ell.to_ball(pts), axis=1)


def _focal_sum_bound(f1, f2, pts, k_e, c):
    # a point is inside the prolate spheroid iff |x - f1| + |x - f2| <= k_e * c
    return np.linalg.norm(pts - f1, axis=1) + np.linalg.norm(pts - f2, axis=1) <= k_e * c + 1e-9


@pytest.mark.parametrize("f1, f2", FOCI)
@pytest.mark.parametrize("p", [0.0, 0.5, 0.75, 0.95])
def test_samples_inside_ellipsoid_and_outside_inner_one(f1, f2, p):
    k_e = 1.3
    ell = Ellipsoid(f1, f2, k_e)
    src = BallShellSource(np.random.default_rng(1), len(f1), p)
    pts = np.array([ell.map(src.next()) for _ in range(4000)])
    r = _quad(ell, pts)
    assert r.max() <= 1.0 + 1e-12
    assert r.min() >= p - 1e-12
    c = math.dist(f1, f2)
    assert _focal_sum_bound(np.array(f1), np.array(f2), pts, k_e, c).all()


def test_focal_distance_floor():
    ell = Ellipsoid((1.0, 1.0, 1.0), (1.0, 1.0, 1.0), 1.3, c_min=3.0)
    assert ell.axes[0] == pytest.approx(1.3 * 3.0 / 2)
    assert ell.axes[1] == pytest.approx(math.sqrt(1.3**2 - 1) * 3.0 / 2)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("p", [0.0, 0.75])
def test_shell_volume_distribution(dim, p):
    """|x|^d is uniform on [p^d, 1] for samples uniform by volume (KS test, fixed seed)."""
    src = BallShellSource(np.random.default_rng(2024), dim, p)
    r = np.linalg.norm(np.array([src.next() for _ in range(5000)]), axis=1)
    u = (r**dim - p**dim) / (1 - p**dim)
    assert stats.kstest(u, "uniform").pvalue > 0.01
    # and the direction is uniform: the mean of unit vectors is near zero
    unit = np.array([src.next() for _ in range(5000)])
    unit /= np.linalg.norm(unit, axis=1, keepdims=True)
    assert np.abs(unit.mean(axis=0)).max() < 0.05


def test_shell_distribution_rejects_a_wrong_law():
    """The test above can fail: radii uniform in [p, 1] (not by volume) are rejected."""
    rng = np.random.default_rng(2024)
    r = rng.uniform(0.75, 1.0, 5000)
    u = (r**3 - 0.75**3) / (1 - 0.75**3)
    assert stats.kstest(u, "uniform").pvalue < 1e-6


def test_ellipsoid_volume_fraction_of_shell():
    """Uniform-by-volume in the ellipsoid: the fraction outside the scaled inner one is 1 - p^d."""
    ell = Ellipsoid((0.0, 0.0, 0.0), (10.0, 0.0, 0.0), 1.5)
    src = BallShellSource(np.random.default_rng(5), 3, 0.0)
    r = _quad(ell, np.array([ell.map(src.next()) for _ in range(20000)]))
    frac = float((r >= 0.75).mean())
    assert frac == pytest.approx(1 - 0.75**3, abs=0.015)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(-1, 1), min_size=3, max_size=3))
def test_rotation_maps_e1_to_axis(v):
    u = np.array(v, dtype=float)
    if np.linalg.norm(u) < 1e-3:
        return
    u /= np.linalg.norm(u)
    C = rotation_to(u)
    assert np.allclose(C[:, 0], u)
    assert np.allclose(C @ C.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(C) == pytest.approx(1.0)


def test_reproducible_for_a_seed():
    a = BallShellSource(np.random.default_rng(9), 3, 0.75)
    b = BallShellSource(np.random.default_rng(9), 3, 0.75)
    assert [a.next() for _ in range(600)] == [b.next() for _ in range(600)]


def test_box_source_in_bounds():
    src = BoxSource(np.random.default_rng(0), [0, 0, 0], [100, 100, 30])
    pts = np.array([src.next() for _ in range(1000)])
    assert (pts >= 0).all() and (pts[:, :2] <= 100).all() and (pts[:, 2] <= 30).all()
    u = [src.uniform01() for _ in range(1000)]
    assert 0 <= min(u) and max(u) < 1


def test_invalid_shell_parameter():
    with pytest.raises(ValueError, match="p_inner"):
        BallShellSource(np.random.default_rng(0), 3, 1.0)
