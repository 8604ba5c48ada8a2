"""A crash inside our planners always carries its text to ``last_error`` (never None).

Every path that returns CRASH is exercised: an exception inside ``_solve``, one with an
empty message, a subclass returning CRASH by itself, X+greedy around an inner planner
that crashes (ours, a user's planner that raises out of ``solve``, one that returns
CRASH without a word), and the benchmark's timing wrapper, which copies the text into
its record.
"""

from __future__ import annotations

import pytest
from ompl import base as ob

from uavbench.benchmark.instrument import InstrumentedPlanner
from uavbench.benchmark.world import default_world
from uavbench.planners import GreedyPlanner, HasLastError, PythonPlanner, allocate

OURS = ("PRRTstar", "BDIPRRTstar", "BiTRRT", "BiTRRTclearance")


@pytest.fixture(scope="module")
def problem(helpers):
    p = helpers.make_problem(default_world("dense2d"))
    yield p
    p.close()


def _solve(problem, planner, seconds=0.5):
    ss = problem.ss
    ss.clear()
    ss.setPlanner(planner)
    ss.setup()
    return planner.solve(ob.timedPlannerTerminationCondition(seconds)).getStatus()


def _boom(*_args, **_kw):
    raise OverflowError("cannot convert float infinity to integer")


@pytest.mark.parametrize("name", [*OURS, *(n + "+greedy" for n in OURS)])
def test_exception_text_reaches_last_error(name, problem):
    planner = allocate(name, problem.si, {"seed": 1})
    target = planner.inner if isinstance(planner, GreedyPlanner) else planner
    target._bind = _boom  # every planner binds its counted checks first
    assert _solve(problem, planner) == ob.PlannerStatus.CRASH
    text = planner.last_error
    assert text and "OverflowError: cannot convert float infinity to integer" in text
    if isinstance(planner, GreedyPlanner):
        assert text.startswith(f"{target.getName()}: ")
    # the next solve starts clean
    del target._bind
    assert _solve(problem, planner, 2.0) == ob.PlannerStatus.EXACT_SOLUTION
    assert planner.last_error is None


def test_exception_without_message_still_named(problem):
    planner = allocate("BDIPRRTstar", problem.si, {"seed": 1})

    def quiet(*_a):
        raise ValueError

    planner._bind = quiet
    assert _solve(problem, planner) == ob.PlannerStatus.CRASH
    assert planner.last_error == "ValueError"


class _ReturnsCrash(PythonPlanner):
    NAME = "ReturnsCrash"

    def _solve(self, ptc):
        return ob.PlannerStatus.CRASH


class _RaisingUserPlanner(ob.Planner):
    """A user's planner that is not crash-proof: its exception leaves ``solve``."""

    def __init__(self, si):
        super().__init__(si, "RaisingUserPlanner")

    def solve(self, ptc):
        raise RuntimeError("user planner failed")


class _SilentUserPlanner(ob.Planner):
    """A user's planner that returns CRASH and says nothing (no ``last_error``)."""

    def __init__(self, si):
        super().__init__(si, "SilentUserPlanner")

    def solve(self, ptc):
        return ob.PlannerStatus(ob.PlannerStatus.CRASH)


def test_crash_status_without_text_gets_one(problem):
    planner = _ReturnsCrash(problem.si)
    assert _solve(problem, planner) == ob.PlannerStatus.CRASH
    assert planner.last_error == "ReturnsCrash returned CRASH without an error text"


@pytest.mark.parametrize(
    ("inner_cls", "expect"),
    [
        (_RaisingUserPlanner, "RuntimeError: user planner failed"),
        (_SilentUserPlanner, "SilentUserPlanner returned CRASH without an error text"),
        (_ReturnsCrash, "ReturnsCrash: ReturnsCrash returned CRASH without an error text"),
    ],
)
def test_greedy_around_a_crashing_inner(inner_cls, expect, problem):
    inner = inner_cls(problem.si)
    assert isinstance(inner, HasLastError) == (inner_cls is _ReturnsCrash)
    planner = GreedyPlanner(problem.si, inner, f"{inner.getName()}+greedy")
    assert _solve(problem, planner) == ob.PlannerStatus.CRASH
    assert planner.last_error == expect


def test_timing_wrapper_records_the_text(problem):
    planner = allocate("BDIPRRTstar+greedy", problem.si, {"seed": 1})
    planner.inner._bind = _boom
    wrapped = InstrumentedPlanner(problem.si, planner, problem.checker, problem.world.dim)
    assert _solve(problem, wrapped) == ob.PlannerStatus.CRASH
    assert "OverflowError: cannot convert float infinity to integer" in wrapped.record.error
