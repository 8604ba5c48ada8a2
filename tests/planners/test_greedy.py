"""The greedy shortcut: a subsequence of its input, collision-free, never longer; X+greedy."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uavbench.benchmark.collision import ExactChecker, FCLChecker
from uavbench.benchmark.world import Cylinder, CylinderWorld, default_world
from uavbench.planners import greedy_shortcut
from uavbench.planners.greedy import _probe_fractions


def _length(pts):
    return sum(math.dist(a, b) for a, b in zip(pts[:-1], pts[1:], strict=True))


def _random_valid_path(checker, rng, n):
    """A random collision-free polyline (random walk accepted segment by segment)."""
    w = checker.world
    pts = [list(w.start)]
    while len(pts) < n:
        q = (np.array(pts[-1]) + rng.normal(0, 4, w.dim)).tolist()
        if checker.is_valid(q) and checker.segment_valid(pts[-1], q):
            pts.append(q)
    return pts


@pytest.mark.parametrize("world_name", ["dense250", "dense2d"])
@pytest.mark.parametrize("probe", [0.0, 1.5])
def test_subsequence_free_and_never_longer(world_name, probe):
    w = default_world(world_name)
    ex = ExactChecker(w)
    fcl = FCLChecker(w)
    rng = np.random.default_rng(12)
    for _ in range(15):
        pts = _random_valid_path(ex, rng, 30)
        keep = greedy_shortcut(pts, ex.segment_valid, ex.is_valid, probe)
        assert keep[0] == 0 and keep[-1] == len(pts) - 1
        assert keep == sorted(set(keep))  # a subsequence, in order
        out = [pts[i] for i in keep]
        assert fcl.path_valid(out)
        assert _length(out) <= _length(pts) + 1e-9


def test_farthest_visible_point_is_chosen():
    # a wall between point 0 and points 3.., but 0 sees 2; 2 sees the end
    wall = (Cylinder(5.0, 5.0, 1.0, 0.0, 10.0),)
    w = CylinderWorld((0, 0, 0), (10, 10, 10), wall, (1, 5, 5), (9, 5, 5))
    ex = ExactChecker(w)
    pts = [[1, 5, 5], [2, 8, 5], [5, 8.5, 5], [8, 8, 5], [9, 5, 5]]
    keep = greedy_shortcut(pts, ex.segment_valid)
    assert keep == [0, 3, 4] or keep == [0, 2, 4]
    # 0 -> 4 is blocked by the cylinder; 0 -> 3 is free (y >= 5 + ... check exactly)
    assert not ex.segment_valid(pts[0], pts[4])
    far = max(j for j in range(2, 5) if ex.segment_valid(pts[0], pts[j]))
    assert keep[1] == far


def test_probes_change_effort_not_result():
    w = default_world("dense250")
    ex = ExactChecker(w)
    rng = np.random.default_rng(3)
    for _ in range(10):
        pts = _random_valid_path(ex, rng, 40)
        a = greedy_shortcut(pts, ex.segment_valid)
        b = greedy_shortcut(pts, ex.segment_valid, ex.is_valid, 1.5)
        assert a == b


def test_probe_fractions_bisection_order():
    assert _probe_fractions(1.0, 1.5) == ()
    assert _probe_fractions(4.0, 1.5) == (0.5, 0.25, 0.75)
    assert len(_probe_fractions(1000.0, 1.5)) == 15


def test_short_paths_unchanged():
    assert greedy_shortcut([[0, 0]], lambda a, b: True) == [0]
    assert greedy_shortcut([[0, 0], [1, 1]], lambda a, b: True) == [0, 1]
    assert greedy_shortcut([[0, 0], [1, 1], [2, 0]], lambda a, b: True) == [0, 2]
    assert greedy_shortcut([[0, 0], [1, 1], [2, 0]], lambda a, b: False) == [0, 1, 2]


@pytest.mark.parametrize("inner", ["RRTConnect", "BDIPRRTstar", "PRRTstar"])
def test_greedy_wrapper_shortens_inner_path(inner, helpers):
    w = default_world("dense250")
    problem = helpers.make_problem(w)
    from uavbench.planners import allocate

    planner = allocate(f"{inner}+greedy", problem.si, {"seed": 4})
    res = helpers.solve_once(problem, planner, 2.0)
    st = planner.stats()
    raw = planner.raw_points()
    prog = planner.progress()
    trees = planner.trees()
    problem.close()
    assert res["exact"]
    assert planner.getName() == f"{inner}+greedy"
    assert st["path_points_greedy"] == len(res["points"]) <= st["path_points_raw"] == len(raw)
    assert _length(res["points"]) <= _length(raw.tolist()) + 1e-9
    assert st["first_solution_length"] == pytest.approx(_length(res["points"]))
    assert st["greedy_time"] >= 0 and st["first_solution_time"] >= st["greedy_time"]
    if inner == "RRTConnect":
        assert math.isnan(st["samples"])  # a C++ planner cannot tell
        assert st["graph_states"] > 0 and st["nodes_a"] > 0 and st["nodes_b"] > 0
        assert len(trees) == 2
    else:
        assert st["samples"] > 0
        assert len(trees) == (2 if inner == "BDIPRRTstar" else 1)
    # progress: the inner's rows, then the shortened path
    assert prog[-1][1] == pytest.approx(st["first_solution_length"])
    assert all(b[1] <= a[1] for a, b in zip(prog[:-1], prog[1:], strict=True))
