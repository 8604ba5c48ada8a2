"""The exact analytic checker against the python-fcl reference, plus property tests."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from uavbench.benchmark.collision import ExactChecker, FCLChecker, make_checker
from uavbench.benchmark.world import Cylinder, CylinderWorld, generate_world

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
