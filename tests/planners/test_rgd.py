"""Randomized Gradient Descent: never moves a sample into collision; stops by its rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uavbench.benchmark.collision import ExactChecker
from uavbench.benchmark.world import Cylinder, CylinderWorld, generate_world
from uavbench.planners.rgd import _rgd_steps, rgd, rgd_line


@pytest.fixture(scope="module")
def checker():
    return ExactChecker(generate_world(3))


def _one_cylinder():
    w = CylinderWorld(
        (0, 0, 0), (40, 40, 10), (Cylinder(20.0, 20.0, 2.0, 0.0, 10.0),), (1, 1, 1), (39, 39, 1)
    )
    return ExactChecker(w)


def test_never_moves_a_valid_sample_into_collision(checker):
    rng = np.random.default_rng(0)
    w = checker.world
    moved = 0
    for _ in range(3000):
        z = rng.uniform(w.low, w.high).tolist()
        if not checker.is_valid(z):
            continue
        a = rng.uniform(w.low, w.high).tolist()
        for k_rep in (0.0, 2.0):
            out, steps, reason = rgd(
                z,
                a,
                checker.clearance,
                step=0.3,
                max_steps=20,
                d_obs=0.5,
                stop_radius=0.5,
                k_rep=k_rep,
                d0=2.0,
                low=w.low,
                high=w.high,
            )
            assert checker.is_valid(out), (z, a, out, reason)
            moved += steps > 0
    assert moved > 1000


def test_unsafe_rule_when_d_obs_below_step():
    # d_obs < lambda: the walk stops before a step that could enter the obstacle
    c = _one_cylinder()
    out, steps, reason = rgd(
        [10.0, 20.0, 5.0],
        [30.0, 20.0, 5.0],
        c.clearance,
        step=1.0,
        max_steps=100,
        d_obs=0.0,
        stop_radius=0.1,
    )
    assert reason == "unsafe"
    assert c.is_valid(out)
    assert c.clearance(out) <= 1.0  # it did walk up to the obstacle
    assert steps == pytest.approx(math.floor((20 - 2 - 0.75 - 10) / 1.0), abs=1)


def test_stops_at_obstacle():
    c = _one_cylinder()
    out, steps, reason = rgd(
        [10.0, 20.0, 5.0],
        [30.0, 20.0, 5.0],
        c.clearance,
        step=0.3,
        max_steps=100,
        d_obs=0.5,
        stop_radius=0.1,
    )
    assert reason == "obstacle"
    assert 0.0 < c.clearance(out) <= 0.5
    # the step before had clearance above 0.5: the walk did not stop early
    assert c.clearance([out[0] - 0.3, out[1], out[2]]) > 0.5


def test_stops_in_goal_region():
    c = _one_cylinder()
    out, steps, reason = rgd(
        [2.0, 2.0, 5.0],
        [5.0, 2.0, 5.0],
        c.clearance,
        step=0.3,
        max_steps=100,
        d_obs=0.5,
        stop_radius=0.5,
    )
    assert reason == "goal"
    assert math.dist(out, [5.0, 2.0, 5.0]) <= 0.5
    assert steps == 9  # 3 m -> within 0.5 m after ceil(2.5 / 0.3) steps


def test_stops_after_k_steps():
    c = _one_cylinder()
    out, steps, reason = rgd(
        [2.0, 2.0, 5.0],
        [2.0, 38.0, 5.0],
        c.clearance,
        step=0.3,
        max_steps=7,
        d_obs=0.5,
        stop_radius=0.5,
    )
    assert (steps, reason) == (7, "max_steps")
    assert out == pytest.approx([2.0, 2.0 + 7 * 0.3, 5.0])


def test_sample_in_collision_does_not_move():
    c = _one_cylinder()
    z = [20.0, 17.5, 5.0]
    out, steps, reason = rgd(
        z, [39.0, 39.0, 1.0], c.clearance, step=0.3, max_steps=20, d_obs=0.5, stop_radius=0.5
    )
    assert (out, steps, reason) == (z, 0, "obstacle")


def test_jump_walk_equals_step_by_step(checker):
    """The clearance-saving straight-line walk gives the step-by-step result."""
    rng = np.random.default_rng(4)
    w = checker.world
    for _ in range(3000):
        z = rng.uniform(w.low, w.high).tolist()
        a = rng.uniform(w.low, w.high).tolist()
        step = float(rng.choice([0.1, 0.3, 1.0]))
        d_obs = float(rng.choice([0.0, 0.5, 2.0]))
        sr = float(rng.choice([0.0, 0.5, 3.0]))
        k = int(rng.integers(0, 60))
        calls = [0]

        def counted(p, calls=calls):
            calls[0] += 1
            return checker.clearance(p)

        p1, s1, r1 = rgd_line(list(z), a, counted, step, k, d_obs, sr)
        n_jump = calls[0]
        calls[0] = 0
        p2, s2, r2 = _rgd_steps(list(z), a, counted, step, k, d_obs, sr, 0.0, 0.0, None, None)
        assert (s1, r1) == (s2, r2)
        assert p1 == pytest.approx(p2, abs=1e-9)
        assert n_jump <= calls[0]
