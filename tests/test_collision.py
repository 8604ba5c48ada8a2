"""The exact analytic checker against the python-fcl reference, plus property tests."""

import math
import time

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from uavbench.benchmark.collision import ExactChecker, FCLChecker, make_checker
from uavbench.benchmark.world import Cylinder, CylinderWorld, generate_world
from uavbench.core import geometry
from uavbench.core.geometry import point_distances, segment_distances

GRAZE_M = 1e-3  # cases this close to touching are left out of valid/invalid comparisons


def short_cylinder_world(seed: int) -> CylinderWorld:
    """Cylinders with random z ranges, so caps and rounded edges matter."""
    rng = np.random.default_rng(seed)
    n = 80
    z0 = rng.uniform(0, 15, n)
    cyl = tuple(
        Cylinder(float(x), float(y), float(r), float(a), float(a + h))
        for x, y, r, a, h in zip(
            rng.uniform(0, 50, n),
            rng.uniform(0, 50, n),
            rng.uniform(0.5, 2, n),
            z0,
            rng.uniform(1, 10, n),
            strict=True,
        )
    )
    return CylinderWorld((0, 0, 0), (50, 50, 20), cyl, (0.1, 0.1, 19.9), (49.9, 49.9, 19.9))


WORLDS = {
    "dense250_s0": lambda: generate_world(0),
    "dense250_s1": lambda: generate_world(1),
    "short_cylinders": lambda: short_cylinder_world(3),
    "dense2d_s2": lambda: generate_world(2, dim=2),
}


@pytest.fixture(scope="module", params=sorted(WORLDS))
def pair(request):
    w = WORLDS[request.param]()
    return w, ExactChecker(w), FCLChecker(w)


def _random_states(w, n, rng):
    lo, hi = np.array(w.low), np.array(w.high)
    # a margin outside the bounds so out-of-bounds states are exercised too
    pad = 0.02 * (hi - lo)
    return rng.uniform(lo - pad, hi + pad, size=(n, w.dim))


def test_states_agree_with_fcl(pair):
    w, ex, fc = pair
    rng = np.random.default_rng(17)
    pts = _random_states(w, 3000, rng)
    n_valid = n_invalid = 0
    for p in pts:
        c = ex.clearance(p)
        if abs(c) < GRAZE_M:
            continue
        v = ex.is_valid(p)
        assert v == fc.is_valid(p), p
        if v:
            n_valid += 1
            assert c == pytest.approx(fc.clearance(p), abs=1e-6)
        else:
            n_invalid += 1
    assert n_valid > 300 and n_invalid > 100  # both outcomes were exercised


def test_segments_agree_with_fcl(pair):
    w, ex, fc = pair
    rng = np.random.default_rng(23)
    lo, hi = np.array(w.low), np.array(w.high)
    n_valid = n_invalid = n_clear = 0
    for i in range(600):
        a = rng.uniform(lo, hi)
        length = 3.0 if i % 3 else 15.0
        b = np.clip(a + rng.normal(size=w.dim) * length, lo, hi)
        c = ex.segment_clearance(a, b)
        if abs(c) < GRAZE_M:
            continue
        v = ex.segment_valid(a, b)
        assert v == fc.segment_valid(a, b), (a, b, c)
        assert v == (c > 0)
        if v:
            n_valid += 1
            if n_clear < 60:  # the fcl reference clearance is slow: a subset
                n_clear += 1
                assert c == pytest.approx(fc.segment_clearance(a, b), abs=1e-6)
        else:
            n_invalid += 1
    assert n_valid > 50 and n_invalid > 50


def test_grazing_boundary_is_exact():
    """Tangent to the inflated surface: valid just outside, invalid just inside."""
    w = CylinderWorld(
        (0, 0, 0), (20, 20, 20), (Cylinder(10, 10, 1.0, 0, 10),), (1, 1, 1), (19, 19, 19)
    )
    ex = ExactChecker(w)
    R = w.inflation
    for eps, expect in ((1e-9, True), (-1e-9, False)):
        y = 10 + 1.0 + R + eps  # beside the side wall
        assert ex.segment_valid((2, y, 5), (18, y, 5)) is expect
        assert ex.is_valid((10, y, 5)) is expect
        z = 10 + R + eps  # over the top cap
        assert ex.segment_valid((9, 10, z), (11, 10, z)) is expect
        assert ex.is_valid((10.5, 10, z)) is expect
        # past the rounded rim, diagonally: distance R from the edge circle
        d = R / math.sqrt(2) + eps
        assert ex.is_valid((11 + d, 10, 10 + d)) is expect
        assert ex.segment_valid((11 + d, 5, 10 + d), (11 + d, 15, 10 + d)) is expect


def test_clearance_values():
    w = CylinderWorld(
        (0, 0, 0), (20, 20, 10), (Cylinder(10, 10, 1.0, 0, 5),), (1, 1, 1), (19, 19, 9)
    )
    ex = ExactChecker(w)
    assert ex.clearance((13, 10, 2)) == pytest.approx(2.0 - 0.75)
    assert ex.clearance((10, 10, 8)) == pytest.approx(3.0 - 0.75)
    assert ex.clearance((14, 10, 9)) == pytest.approx(5.0 - 0.75)  # 3-4-5 off the rim
    assert ex.segment_clearance((13, 5, 2), (13, 15, 2)) == pytest.approx(2.0 - 0.75)
    empty = CylinderWorld((0, 0), (5, 5), (), (1, 1), (4, 4))
    assert ExactChecker(empty).clearance((2, 2)) == math.inf


def test_every_call_is_counted():
    w = generate_world(0)
    for kind in ("exact", "fcl"):
        ch = make_checker(w, kind)
        for _ in range(7):
            ch.is_valid(w.start)
        for _ in range(3):
            ch.segment_valid(w.start, w.goal)
        assert ch.counters() == {"state_checks": 7, "segment_checks": 3}
        ch.reset_counters()
        assert ch.counters() == {"state_checks": 0, "segment_checks": 0}
    with pytest.raises(ValueError, match="unknown collision checker"):
        make_checker(w, "octree")


_SMALL = short_cylinder_world(8)
_SMALL_EX = ExactChecker(_SMALL)
coord = st.floats(0.0, 1.0, allow_nan=False)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(st.tuples(coord, coord, coord), st.tuples(coord, coord, coord), st.floats(0.5, 8.0))
def test_segment_valid_iff_fine_sampling_valid(u, v, length):
    w, ex = _SMALL, _SMALL_EX
    lo, hi = np.array(w.low), np.array(w.high)
    a = lo + np.array(u) * (hi - lo)
    direction = np.array(v) - 0.5
    assume(np.linalg.norm(direction) > 1e-3)
    b = np.clip(a + direction / np.linalg.norm(direction) * length, lo, hi)
    assume(abs(ex.segment_clearance(a, b)) > GRAZE_M)
    n = math.ceil(np.linalg.norm(b - a) / GRAZE_M) + 1
    samples = a + np.linspace(0, 1, n)[:, None] * (b - a)
    fine = all(ex.is_valid(p) for p in samples)
    assert ex.segment_valid(a, b) == fine


@settings(max_examples=200, deadline=None, derandomize=True)
@given(st.tuples(coord, coord, coord))
def test_state_clearance_is_nonnegative_iff_valid(u):
    w, ex = _SMALL, _SMALL_EX
    p = np.array(w.low) + np.array(u) * (np.array(w.high) - np.array(w.low))
    c = ex.clearance(p)
    assume(abs(c) > 1e-9)
    assert ex.is_valid(p) == (c > 0)


# --------------------------------------------------------------------------- scale and index


def _brute_clearance(w, pts):
    """Clearance of each point against every cylinder (core geometry, no index)."""
    if not w.cylinders:
        return np.full(len(pts), math.inf)
    p3 = np.zeros((len(pts), 3))
    p3[:, : w.dim] = pts
    out = np.empty(len(pts))
    for s in range(0, len(pts), 256):  # bounded memory: 256 x n distances at a time
        out[s : s + 256] = point_distances(p3[s : s + 256], w.cylinder_rows).min(axis=1)
    return out - w.inflation


def _brute_segment_clearance(w, a, b):
    a3, b3 = np.zeros(3), np.zeros(3)
    a3[: w.dim], b3[: w.dim] = a, b
    return float(segment_distances(a3, b3, w.cylinder_rows).min()) - w.inflation


def _min_build_s(world, repeats):
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        ExactChecker(world)
        best = min(best, time.perf_counter() - t0)
    return best


def _agrees_with_brute_force(w, ex, rng, n_states, n_segments, seg_len):
    """States, clearances and segments of ``ex`` against the index-free computation."""
    lo, hi = np.array(w.low), np.array(w.high)
    pts = _random_states(w, n_states, rng)
    ref = _brute_clearance(w, pts)
    inside = np.all((pts >= lo) & (pts <= hi), axis=1)
    counts = {"valid": 0, "invalid": 0, "seg_valid": 0, "seg_invalid": 0}
    for p, c_ref, inb in zip(pts, ref, inside, strict=True):
        p = tuple(p.tolist())
        assert ex.clearance(p) == pytest.approx(c_ref, abs=1e-9)
        if abs(c_ref) > GRAZE_M:
            expect = bool(inb and c_ref > 0)
            assert ex.is_valid(p) is expect, p
            counts["valid" if expect else "invalid"] += 1
    for i in range(n_segments):
        a = rng.uniform(lo, hi)
        if i % 5:
            b = np.clip(a + rng.normal(size=w.dim) * seg_len, lo, hi)
        else:  # across the box: long cell walks and the numpy screen
            b = rng.uniform(lo, hi)
        c_ref = _brute_segment_clearance(w, a, b)
        assert ex.segment_clearance(a, b) == pytest.approx(c_ref, abs=1e-9)
        if abs(c_ref) > GRAZE_M:
            assert ex.segment_valid(a, b) is bool(c_ref > 0), (a, b)
            counts["seg_valid" if c_ref > 0 else "seg_invalid"] += 1
    return counts


def test_index_over_10000_cylinders_in_1km_is_cheap_and_exact():
    """Build cost follows the cylinder count, not the box area; results stay exact.

    10,000 cylinders in 1 km x 1 km (40x dense250's count, 100x its area) must build in at
    most 40x dense250's time, measured in this test (the grid it replaced needed an
    x-y cell array over the whole box times the cylinders: out of memory here).
    """
    dense = generate_world(6)
    city = generate_world(0, 10_000, size=(1000.0, 1000.0, 50.0))
    ratio = _min_build_s(city, 2) / _min_build_s(dense, 3)
    assert ratio <= 40.0, ratio
    ex = ExactChecker(city)
    rng = np.random.default_rng(41)
    counts = _agrees_with_brute_force(city, ex, rng, 600, 200, 8.0)
    assert min(counts.values()) > 20, counts
    # and against python-fcl, the independent reference, on states and segments
    fc = FCLChecker(city)
    lo, hi = np.array(city.low), np.array(city.high)
    for _ in range(200):
        a = rng.uniform(lo, hi)
        b = np.clip(a + rng.normal(size=3) * 8.0, lo, hi)
        if abs(ex.segment_clearance(a, b)) > GRAZE_M:
            assert ex.segment_valid(a, b) == fc.segment_valid(a, b)
            assert ex.is_valid(a) == fc.is_valid(a)


def _mixed_world(seed: int) -> CylinderWorld:
    """Radii from 0.3 m to a 120 m giant, random z ranges: several index levels."""
    rng = np.random.default_rng(seed)
    n = 1200
    z0 = rng.uniform(-5, 40, n)
    cyl = [
        Cylinder(float(x), float(y), float(r), float(a), float(a + h))
        for x, y, r, a, h in zip(
            rng.uniform(-20, 520, n),
            rng.uniform(-20, 520, n),
            rng.choice([0.3, 1.0, 5.0, 20.0], n),
            z0,
            rng.uniform(1, 30, n),
            strict=True,
        )
    ]
    cyl.append(Cylinder(250.0, 250.0, 120.0, 0.0, 10.0))
    return CylinderWorld((0, 0, 0), (500, 500, 50), tuple(cyl), (1, 1, 49), (499, 499, 49))


def test_mixed_sizes_use_levels_and_stay_exact():
    w = _mixed_world(5)
    ex = ExactChecker(w)
    assert len(ex._levels) >= 3  # the giant and the 20 m cylinders got coarser levels
    counts = _agrees_with_brute_force(w, ex, np.random.default_rng(9), 1000, 150, 25.0)
    assert min(counts.values()) > 20, counts


def test_lazy_clearance_cells_survive_eviction(monkeypatch):
    """A tiny cache, emptied again and again, gives the same exact clearances."""
    import uavbench.benchmark.collision as collision

    monkeypatch.setattr(collision, "_MAX_NEAR_CELLS", 100)
    w = generate_world(2, 3000, size=(600.0, 600.0, 40.0))
    ex = ExactChecker(w)
    assert ex.near_lazy
    pts = _random_states(w, 800, np.random.default_rng(4))
    got = np.array([ex.clearance(tuple(p)) for p in pts.tolist()])
    assert len(ex._near) <= 100 + collision._NEAR_BLOCK**2
    np.testing.assert_allclose(got, _brute_clearance(w, pts), atol=1e-9)


@pytest.mark.parametrize("dim", [2, 3])
def test_obstacle_free_world_answers_every_call(dim):
    """No cylinders: bounds decide validity, clearance is +inf everywhere."""
    lo, hi = (0.0,) * dim, (50.0,) * dim
    w = CylinderWorld(lo, hi, (), (1.0,) * dim, (40.0,) * dim)
    inside, outside = (25.0,) * dim, (60.0,) + (25.0,) * (dim - 1)
    for ch in (ExactChecker(w), FCLChecker(w)):
        assert ch.is_valid(inside) is True and ch.is_valid(outside) is False
        assert ch.segment_valid(w.start, w.goal) is True
        assert ch.segment_valid(w.start, outside) is False
        assert ch.clearance(inside) == math.inf
        assert ch.path_valid([w.start, inside, w.goal]) is True
        assert ch.path_clearance([w.start, inside, w.goal]) == math.inf
        assert ch.counters() == {"state_checks": 5, "segment_checks": 4}
    ex = ExactChecker(w)
    assert ex.segment_clearance(w.start, w.goal) == math.inf
    assert ex.clearance(outside) == math.inf


def test_clearance_outside_the_bounds_is_exact():
    w = short_cylinder_world(3)
    ex = ExactChecker(w)
    rng = np.random.default_rng(12)
    lo, hi = np.array(w.low), np.array(w.high)
    pts = rng.uniform(lo - 10.0, hi + 10.0, size=(600, 3))
    pts = pts[~np.all((pts >= lo) & (pts <= hi), axis=1)]
    got = np.array([ex.clearance(tuple(p)) for p in pts.tolist()])
    np.testing.assert_allclose(got, _brute_clearance(w, pts), atol=1e-12)


def test_each_check_counts_exactly_once():
    """One per call, on every path: one cell, a few cells, a long walk, several levels."""
    for w in (generate_world(0), _mixed_world(1)):
        ex = ExactChecker(w)
        lo, hi = np.array(w.low), np.array(w.high)
        rng = np.random.default_rng(3)
        for k, length in enumerate((0.0, 0.5, 3.0, 400.0)):
            a = rng.uniform(lo, hi)
            b = np.clip(a + rng.normal(size=3) * length, lo, hi)
            ex.segment_valid(a, b)
            ex.is_valid(a)
            assert ex.counters() == {"state_checks": k + 1, "segment_checks": k + 1}


# --------------------------------------------------------------------------- shared geometry


def test_geometry_scalar_and_vectorised_agree():
    rng = np.random.default_rng(2)
    rows = short_cylinder_world(5).cylinder_rows
    pts = rng.uniform([-5, -5, -5], [55, 55, 25], size=(200, 3))
    vec = point_distances(pts, rows)
    for i in range(0, 200, 7):
        for k in range(0, len(rows), 5):
            assert geometry.point_distance(*pts[i], *rows[k]) == pytest.approx(vec[i, k], abs=1e-12)
    for _ in range(40):
        a, b = rng.uniform([-5, -5, -5], [55, 55, 25], size=(2, 3))
        vec = segment_distances(a, b, rows)
        d = b - a
        for k in range(0, len(rows), 9):
            s = geometry.segment_distance(*a, *d, *rows[k])
            assert s == pytest.approx(vec[k], abs=1e-9)
            # independent: the minimum over a fine sampling is never below the exact one
            t = np.linspace(0.0, 1.0, 2001)[:, None]
            sampled = point_distances(a + t * d, rows[k : k + 1]).min()
            assert s <= sampled + 1e-12 and sampled - s < np.linalg.norm(d) / 2000


def test_one_clearance_convention():
    assert geometry.clearance_from_distance(2.0, 0.75) == 1.25
    assert geometry.distance_from_clearance(1.25, 0.75) == 2.0
    d = np.array([0.0, 1.0, math.inf])
    np.testing.assert_array_equal(geometry.distance_from_clearance(d - 0.75, 0.75), d)


def test_obstacle_free_world_through_ompl():
    """OMPL's view of a world without cylinders: valid, clearance +inf, solvable."""
    from ompl import geometric as og

    from uavbench.benchmark.ompl_setup import build_problem, path_points

    w = CylinderWorld((0, 0, 0), (60, 60, 20), (), (5, 5, 5), (50, 50, 15))
    pb = build_problem(w)
    try:
        si = pb.si
        a, b = pb.state(w.start), pb.state(w.goal)
        assert si.isValid(a) and si.checkMotion(a, b)
        assert si.getStateValidityChecker().clearance(a) == math.inf
        pb.ss.setPlanner(og.RRTConnect(si))
        pb.ss.setup()
        pb.ss.solve(1.0)
        assert pb.ss.haveExactSolutionPath()
        pts = path_points(og.PathGeometric(pb.ss.getSolutionPath()), 3)
        assert pb.checker.path_valid(pts) and pb.checker.path_clearance(pts) == math.inf
    finally:
        pb.close()
