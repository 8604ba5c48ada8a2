"""Bi-TRRT's transition test on hand-built cases (OMPL BiTRRT::transitionTest), and its setup."""

from __future__ import annotations

import math

import pytest

from uavbench.benchmark.world import default_world
from uavbench.planners import BiTRRT, TransitionTest, allocate


def test_cost_not_below_threshold_is_refused():
    tt = TransitionTest(100.0, 0.1, cost_threshold=5.0)
    assert not tt(5.0)
    assert not tt(7.0)
    assert tt.temp == 100.0  # refusals by threshold leave the temperature alone
    assert tt(4.0)


def test_near_zero_cost_always_accepted():
    tt = TransitionTest(1e-9, 0.1, math.inf)  # frozen: any real climb would fail
    assert tt(5e-5)
    assert tt.temp == 1e-9


def test_accept_cools_by_cost_range():
    tt = TransitionTest(100.0, 0.1, math.inf)
    tt.best, tt.worst = 1.0, 11.0  # cost range 10
    assert tt(2.0)  # exp(-2/100) > 0.5
    assert tt.temp == pytest.approx(100.0 / math.exp(2.0 / (0.1 * 10.0)))


def test_accept_without_cost_range_keeps_temperature():
    tt = TransitionTest(100.0, 0.1, math.inf)  # best == worst: path-length objective
    assert tt(5.06)
    assert tt.temp == 100.0


def test_reject_heats_by_exp_factor():
    tt = TransitionTest(1.0, 0.1, math.inf)
    assert not tt(5.0)  # exp(-5) < 0.5
    assert tt.temp == pytest.approx(math.exp(0.1))
    assert tt.failures == 1
    # enough failures heat it until the climb passes (exp(-5/T) > 0.5 <=> T > 5/ln 2)
    while not tt(5.0):
        pass
    assert tt.failures == math.ceil(math.log(5.0 / math.log(2.0)) / 0.1)


def test_boundary_probability_half_is_a_failure():
    T = 10.0
    cost = T * math.log(2.0) * (1 + 1e-9)  # exp(-cost/T) just below 0.5
    assert not TransitionTest(T, 0.1, math.inf)(cost)
    cost = T * math.log(2.0) * (1 - 1e-9)
    assert TransitionTest(T, 0.1, math.inf)(cost)


def test_candidate_cost_bounds_cooling():
    # OMPL's range alone: a candidate far above the worst cools by exp(990) -> 0
    tt = TransitionTest(1e6, 0.1, math.inf)
    tt.best, tt.worst = 1.0, 1.1
    assert tt(9.9)
    assert tt.temp == 0.0
    # with the candidate in the range the factor is at most exp(10)
    tt = TransitionTest(1e6, 0.1, math.inf)
    tt.best, tt.worst = 1.0, 1.1
    assert tt(9.9, candidate_cost=10.9)
    assert tt.temp == pytest.approx(1e6 / math.exp(9.9 / (0.1 * 9.9)))


def test_ompl_default_parameters_and_range(helpers):
    p = BiTRRT.declared_params()
    names = {x.name: x.default for x in p}
    assert names["range"] == 0.0
    assert names["temp_change_factor"] == 0.1
    assert names["init_temperature"] == 100.0
    assert names["frontier_threshold"] == 0.0
    assert names["frontier_node_ratio"] == 0.1
    assert names["cost_threshold"] == math.inf
    problem = helpers.make_problem(default_world("dense250"))
    planner = allocate("BiTRRT", problem.si, {"seed": 1})
    helpers.solve_once(problem, planner, 2.0)
    extent = problem.si.getMaximumExtent()
    assert planner._range == pytest.approx(extent * 0.2 * 0.175)
    assert planner._frontier_threshold == pytest.approx(0.01 * extent)
    st = planner.stats()
    assert st["temperature"] == 100.0  # path length: inert temperature
    assert st["transition_failures"] == 0
    problem.close()


def test_clearance_variant_is_recorded(helpers):
    problem = helpers.make_problem(default_world("dense2d"))
    planner = allocate("BiTRRTclearance", problem.si, {"seed": 2})
    assert planner.getName() == "BiTRRTclearance"
    assert planner.params_record()["cost"] == "clearance"
    res = helpers.solve_once(problem, planner, 2.0)
    assert res["exact"]
    problem.close()
