"""Bi-TRRT: bidirectional transition-based RRT (Devaurs, Siméon & Cortés 2013).

The ompl 2.0.1 wheel compiles OMPL's ``BiTRRT`` but does not bind it, so this is a Python
planner following OMPL's implementation (``BiTRRT.cpp``) and its parameter names and
defaults:

- ``range`` 0 means automatic: ``0.2 * max extent * 0.175`` (OMPL's ``SelfConfig``
  range times ``COST_MAX_MOTION_LENGTH_AS_SPACE_EXTENT_FRACTION``); 5.06 m on dense250.
- ``temp_change_factor`` 0.1 (the temperature is multiplied by ``exp(0.1)`` after a
  failed transition), ``init_temperature`` 100, ``frontier_threshold`` 0 meaning
  ``0.01 * max extent``, ``frontier_node_ratio`` 0.1, ``cost_threshold`` infinity.
- Each iteration extends the current tree toward a uniform sample (one ``range`` step;
  the motion must be valid, pass the transition test on its cost and the minimum
  expansion control), then tries to connect the other tree to the new node by repeated
  ``range`` steps when the two are within the connection range
  (``10 * longest valid segment length``, OMPL's rule); the trees swap every iteration.
  The goal tree validates motions in reverse, as OMPL does.

Cost spaces (``cost``), recorded in the parameters:

- ``path_length`` (default): OMPL's behaviour under a path-length objective. The motion
  cost is the segment length and every state costs the same, so the cost range is zero,
  the temperature never drops and every motion shorter than ``init_temperature * ln 2``
  passes: the temperature logic is inert, and the planner is a bidirectional RRT with
  frontier filtering.
- ``clearance``: the meaningful cost space — state cost ``1 / clearance`` (the validity
  checker's ``clearance``; floored at ``CLEARANCE_FLOOR_M``) and OMPL's default
  mechanical-work motion cost ``max(0, c(q2) - c(q1)) + 1e-5 * length``, so climbs toward
  obstacles are filtered by the temperature.

One decision differs from OMPL's code, and only matters for a non-constant state cost:
after a successful uphill transition OMPL cools the temperature by
``exp(dCost / (0.1 * costRange))`` with the cost range of the states already in the trees,
so a candidate costlier than any of them (``1 / clearance`` is unbounded near obstacles)
gives a factor like ``exp(990)``: the temperature collapses to 0 and the planner crawls
(measured: 15 % of dense250 runs unsolved after 2 s). Here the range includes the
candidate's cost, so ``dCost <= costRange`` and one success cools by at most ``exp(10)``.
With ``path_length`` every state costs the same and both rules are inert.

Nothing here reads a clock: the temperature changes only with transition successes and
failures, so a run is a function of the seed and of the number of iterations the
termination condition allows (``docs/planners.md``, "Determinism").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from ompl import base as ob

from .base import Param, PythonPlanner
from .registry import register
from .sampling import BoxSource
from .star import polyline_length
from .tree import Tree

__all__ = ["BiTRRT", "TransitionTest"]

#: OMPL magic constants (ompl/tools/config/MagicConstants.h).
MAX_MOTION_LENGTH_AS_SPACE_EXTENT_FRACTION = 0.2
COST_MAX_MOTION_LENGTH_AS_SPACE_EXTENT_FRACTION = 0.175
#: MechanicalWorkOptimizationObjective's default path-length weight.
PATH_LENGTH_WEIGHT = 1e-5
#: Clearances below this (m) count as this when taking 1 / clearance.
CLEARANCE_FLOOR_M = 1e-3
#: OMPL's tolerances in transitionTest.
_NEAR_ZERO_COST = 1e-4
#: The error of a transition-test use outside a solve (the test is built by each solve).
_NOT_SOLVING = "BiTRRT: the transition test exists only during a solve"


class TransitionTest:
    """OMPL BiTRRT's transition test and temperature (``transitionTest``).

    Parameters
    ----------
    init_temperature : float
    temp_change_factor : float
        The temperature is multiplied by ``exp(temp_change_factor)`` after a failure.
    cost_threshold : float
        Motions whose cost is not below this are refused.
    """

    def __init__(
        self, init_temperature: float, temp_change_factor: float, cost_threshold: float
    ) -> None:
        self.temp = float(init_temperature)
        self.factor = math.exp(temp_change_factor)
        self.threshold = float(cost_threshold)
        self.best = 0.0
        self.worst = 0.0
        self.failures = 0

    def observe(self, state_cost: float) -> None:
        """Update the best and worst state costs seen (OMPL's ``addMotion``)."""
        if state_cost < self.best:
            self.best = state_cost
        if state_cost > self.worst:
            self.worst = state_cost

    def __call__(self, motion_cost: float, candidate_cost: float | None = None) -> bool:
        """OMPL's test, with C++'s IEEE arithmetic (exp overflow is inf, 1/0 is inf).

        ``candidate_cost``: the state cost of the motion's end. When given, the cost range
        used to cool the temperature includes it (see the module docstring).
        """
        if not motion_cost < self.threshold:
            return False
        if motion_cost < _NEAR_ZERO_COST:
            return True
        if _exp(-motion_cost / self.temp if self.temp > 0.0 else -math.inf) > 0.5:
            cost_range = self.worst - self.best
            if candidate_cost is not None:
                cost_range = max(self.worst, candidate_cost) - min(self.best, candidate_cost)
            if abs(cost_range) > _NEAR_ZERO_COST:
                self.temp /= _exp(motion_cost / (0.1 * cost_range))
            return True
        self.temp *= self.factor
        self.failures += 1
        return False


def _exp(x: float) -> float:
    """``exp`` that overflows to ``inf`` as C++'s does (the new state's cost can exceed the
    worst seen so far, so ``dCost / (0.1 * costRange)`` is unbounded)."""
    try:
        return math.exp(x)
    except OverflowError:
        return math.inf


class BiTRRT(PythonPlanner):
    """Bi-TRRT (Devaurs, Siméon & Cortés, "Enhancing the transition-based RRT to deal with
    complex cost spaces", ICRA 2013) after OMPL's ``BiTRRT``. See the module docstring.
    """

    NAME = "BiTRRT"
    PARAMS = (
        Param(
            "range",
            float,
            0.0,
            low=0.0,
            high=10000.0,
            unit="m",
            description="maximum motion length; 0 = automatic (OMPL: 0.2 * 0.175 * max extent)",
        ),
        Param(
            "temp_change_factor",
            float,
            0.1,
            low=0.0,
            high=1.0,
            description="temperature multiplied by exp(factor) after a failed transition (OMPL)",
        ),
        Param(
            "init_temperature",
            float,
            100.0,
            low=0.0,
            low_open=True,
            description="initial temperature (OMPL)",
        ),
        Param(
            "frontier_threshold",
            float,
            0.0,
            low=0.0,
            unit="m",
            description="motions longer than this add frontier nodes; 0 = 0.01 * max extent (OMPL)",
        ),
        Param(
            "frontier_node_ratio",
            float,
            0.1,
            low=0.0,
            allow_inf=True,
            description=(
                "allowed ratio of non-frontier to frontier nodes (OMPL); inf: no filtering"
            ),
        ),
        Param(
            "cost_threshold",
            float,
            math.inf,
            low=0.0,
            low_open=True,
            allow_inf=True,
            description=(
                "motions whose cost is not below this are refused (OMPL: inf; costs are >= 0,"
                " so a threshold <= 0 would refuse every motion)"
            ),
        ),
        Param(
            "cost",
            str,
            "path_length",
            choices=("path_length", "clearance"),
            description="cost space: path length (OMPL's behaviour here) or 1 / clearance",
        ),
    )

    def __init__(self, si: ob.SpaceInformation, name: str | None = None, **params: Any) -> None:
        super().__init__(si, name, **params)
        self._trees: tuple[Tree, Tree] | None = None
        self._tt: TransitionTest | None = None

    def _clear(self) -> None:
        self._trees = None
        self._tt = None

    # ------------------------------------------------------------------ costs

    def _state_cost(self, p: Sequence[float]) -> float:
        if self._clearance_cost:
            return 1.0 / max(self.clearance(p), CLEARANCE_FLOOR_M)
        return 0.0

    def _motion_cost(self, c_from: float, c_to: float, length: float) -> float:
        if self._clearance_cost:
            return max(0.0, c_to - c_from) + PATH_LENGTH_WEIGHT * length
        return length

    # ------------------------------------------------------------------ OMPL's pieces

    def _add(self, tree: Tree, x: Sequence[float], parent: int) -> int:
        tt = self._tt
        if tt is None:
            raise RuntimeError(_NOT_SOLVING)
        c = self._state_cost(x)
        tt.observe(c)
        return tree.add(x, parent, c)

    def _min_expansion_control(self, d: float) -> bool:
        if d > self._frontier_threshold:
            self._frontier += 1
            return True
        if self._nonfrontier / self._frontier > self._frontier_ratio:
            return False
        self._nonfrontier += 1
        return True

    def _extend(self, tree: Tree, i_near: int, target: Sequence[float]) -> tuple[str, int]:
        """OMPL's ``extendTree(nearest, tree, toMotion)``: (SUCCESS|ADVANCED|FAILED, new)."""
        p = tree.X[i_near].tolist()
        d = math.dist(p, target)
        reach = True
        if d > self._range:
            s = self._range / d
            target = [a + s * (b - a) for a, b in zip(p, target, strict=True)]
            d = self._range
            reach = False
        else:
            target = list(target)
        if tree is self._ta:
            ok = self.motion(p, target)
        else:
            ok = self.valid(target) and self.motion(target, p)
        if not ok:
            return "FAILED", -1
        c_near = float(tree.cost[i_near])
        c_new = self._state_cost(target)
        if tree is self._ta:
            mc = self._motion_cost(c_near, c_new, d)
        else:
            mc = self._motion_cost(c_new, c_near, d)
        tt = self._tt
        if tt is None:
            raise RuntimeError(_NOT_SOLVING)
        if not (tt(mc, c_new) and self._min_expansion_control(d)):
            return "FAILED", -1
        tt.observe(c_new)
        new = tree.add(target, i_near, c_new)
        return ("SUCCESS" if reach else "ADVANCED"), new

    def _connect(self, tree: Tree, x: Sequence[float]) -> int:
        """OMPL's ``connectTrees``: the node of ``tree`` reaching ``x``, or -1."""
        i, d = tree.nearest(x)
        if d > self._connection_range:
            return -1
        result, new = "ADVANCED", i
        while result == "ADVANCED":
            result, nxt = self._extend(tree, new, x)
            if result != "FAILED":
                new = nxt
        return new if result == "SUCCESS" else -1

    # ------------------------------------------------------------------ solve

    def _solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        si = self.getSpaceInformation()
        dim, low, high = self._space_info()
        self.valid, self.motion, self.clearance = self._bind()
        self._clearance_cost = self.param("cost") == "clearance"
        extent = si.getMaximumExtent()
        r = self.param("range")
        if r <= 0.0:
            r = (
                extent
                * MAX_MOTION_LENGTH_AS_SPACE_EXTENT_FRACTION
                * COST_MAX_MOTION_LENGTH_AS_SPACE_EXTENT_FRACTION
            )
        self._range = r
        ft = self.param("frontier_threshold")
        self._frontier_threshold = ft if ft > 0.0 else 0.01 * extent
        self._frontier_ratio = self.param("frontier_node_ratio")
        self._frontier = 1
        self._nonfrontier = 1
        self._connection_range = 10.0 * si.getStateSpace().getLongestValidSegmentLength()
        self._tt = TransitionTest(
            self.param("init_temperature"),
            self.param("temp_change_factor"),
            self.param("cost_threshold"),
        )
        pis = self.getPlannerInputStates()
        s = pis.nextStart()
        if s is None:
            return ob.PlannerStatus.INVALID_START
        start = [float(s[i]) for i in range(dim)]
        g = pis.nextGoal(ptc)
        if g is None:
            return ob.PlannerStatus.INVALID_GOAL
        goal = [float(g[i]) for i in range(dim)]
        c0 = self._state_cost(start)
        self._tt.best = self._tt.worst = c0
        ta = Tree(start)
        ta.cost[0] = c0
        tb = Tree(goal)
        tb.cost[0] = self._state_cost(goal)
        self._tt.observe(tb.cost[0])
        self._ta, self._tb = ta, tb
        self._trees = (ta, tb)
        box = BoxSource(self.rng, low, high)
        eff = self._effort
        tree, other = ta, tb
        solution = None
        while not ptc():
            eff.iterations += 1
            if pis.getSampledGoalsCount() < tb.n // 2:
                g = pis.nextGoal()
                if g is not None:
                    self._add(tb, [float(g[i]) for i in range(dim)], -1)
            eff.samples += 1
            x = box.next()
            i_near, _ = tree.nearest(x)
            result, new = self._extend(tree, i_near, x)
            if result != "FAILED":
                x_new = tree.X[new].tolist()
                reached = self._connect(other, x_new)
                if reached >= 0:
                    # `reached` (in `other`) and `new` (in `tree`) share a state: keep one
                    ia, ib = (new, reached) if tree is ta else (reached, new)
                    pa = ta.path_to_root(ia)[::-1]
                    pb = tb.path_to_root(ib)
                    solution = np.vstack([ta.X[pa], tb.X[pb[1:]]])
                    break
            tree, other = other, tree
        if solution is None:
            return ob.PlannerStatus.TIMEOUT
        self._improve(polyline_length(solution), lambda: solution)
        return ob.PlannerStatus.EXACT_SOLUTION

    # ------------------------------------------------------------------ results

    def _stats(self) -> dict[str, int | float]:
        if self._trees is None:
            na = nb = 0
        else:
            na, nb = self._trees[0].n, self._trees[1].n
        out: dict[str, int | float] = {
            "nodes_a": na,
            "nodes_b": nb,
            "graph_states": na + nb,
            "graph_motions": max(na - 1, 0) + max(nb - 1, 0) + (self._solution is not None),
        }
        if self._tt is not None:
            out["temperature"] = self._tt.temp
            out["transition_failures"] = self._tt.failures
            out["frontier_nodes"] = self._frontier
            out["nonfrontier_nodes"] = self._nonfrontier
        return out

    def trees(self) -> list[tuple[np.ndarray, np.ndarray]]:
        return [] if self._trees is None else [t.arrays() for t in self._trees]


register("BiTRRT", BiTRRT, description="Bi-TRRT after OMPL's (Python), path-length cost")
register(
    "BiTRRTclearance",
    lambda si: BiTRRT(si, "BiTRRTclearance", cost="clearance"),
    description="Bi-TRRT (Python) in the clearance cost space 1/clearance",
)
