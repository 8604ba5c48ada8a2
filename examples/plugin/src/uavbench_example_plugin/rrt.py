"""A planner plug-in: goal-biased RRT (LaValle 1998) that stops at its first solution.

It subclasses :class:`uavbench.planners.base.PythonPlanner`, which keeps uavbench's planner
contract for it (planners/README.md): parameters declared once in ``PARAMS`` (validated,
recorded in the benchmark log, listed by ``uavbench planners``), a seeded
``numpy.random.Generator`` in ``self.rng``, a ``solve`` that turns every exception into a
``CRASH`` status, collision checks counted through ``self._bind()``, and ``stats()``,
``progress()`` and ``trees()`` for the benchmark database and the plots.

It talks to the problem only through OMPL (``si.checkMotion`` via the counted closures, the
state space's bounds, the problem definition's start and goal), so it runs on any
real-vector OMPL problem, 2-D or 3-D.
"""

from __future__ import annotations

import math

import numpy as np
from ompl import base as ob

from uavbench.planners.base import Param, PythonPlanner

__all__ = ["ExampleRRT"]

#: Initial capacity of the node arrays (doubled when full).
_INITIAL_NODES = 1024


class ExampleRRT(PythonPlanner):
    """Goal-biased RRT with a fixed steering step; returns its first solution.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
    name : str, optional
    **params
        ``range``, ``goal_bias``, ``seed`` (see ``PARAMS``).
    """

    NAME = "ExampleRRT"
    PARAMS = (
        Param(
            "range",
            float,
            3.0,
            low=0.0,
            low_open=True,
            unit="m",
            description="steering step: the longest motion added to the tree",
        ),
        Param(
            "goal_bias",
            float,
            0.05,
            low=0.0,
            high=1.0,
            description="probability of steering toward the goal instead of a uniform sample",
        ),
    )

    def __init__(self, si: ob.SpaceInformation, name: str | None = None, **params) -> None:
        super().__init__(si, name, **params)
        self._nodes: np.ndarray | None = None
        self._parent: np.ndarray | None = None
        self._n = 0

    def _clear(self) -> None:
        self._nodes = None
        self._parent = None
        self._n = 0

    def _solve(self, ptc: ob.PlannerTerminationCondition):
        dim, low, high = self._space_info()
        start, goal = self._start_goal(dim)
        if start is None:
            return ob.PlannerStatus.INVALID_START
        if goal is None:
            return ob.PlannerStatus.INVALID_GOAL
        _valid, motion, _clearance = self._bind()
        region = self.getProblemDefinition().getGoal()
        probe = self.getSpaceInformation().allocState()
        self._probe = probe  # Python owns the state: keep it alive, never free it

        def reaches_goal(p) -> bool:
            for i in range(dim):
                probe[i] = float(p[i])
            return bool(region.isSatisfied(probe))

        step = self.param("range")
        goal_bias = self.param("goal_bias")
        nodes = np.empty((_INITIAL_NODES, dim))
        parent = np.empty(_INITIAL_NODES, dtype=np.int64)
        nodes[0], parent[0] = start, -1
        n = 1
        self._nodes, self._parent, self._n = nodes, parent, n
        eff = self._effort
        goal_arr = np.asarray(goal, dtype=float)
        if reaches_goal(start):
            self._record_cost(0.0)
            self._add_solution(nodes[:1].copy())
            return ob.PlannerStatus.EXACT_SOLUTION
        while not ptc():
            eff.iterations += 1
            eff.samples += 1
            q = goal_arr if self.rng.random() < goal_bias else self.rng.uniform(low, high)
            k = int(np.argmin(((nodes[:n] - q) ** 2).sum(axis=1)))
            d = q - nodes[k]
            dist = float(math.sqrt(d @ d))
            if dist == 0.0:
                continue
            new = q if dist <= step else nodes[k] + d * (step / dist)
            if not motion(nodes[k].tolist(), new.tolist()):
                continue
            if n == len(nodes):
                nodes = np.concatenate([nodes, np.empty_like(nodes)])
                parent = np.concatenate([parent, np.empty_like(parent)])
            nodes[n], parent[n] = new, k
            n += 1
            self._nodes, self._parent, self._n = nodes, parent, n
            if reaches_goal(new):
                points = self._path_to(n - 1)
                seg = np.diff(points, axis=0)
                self._record_cost(float(np.sqrt((seg**2).sum(axis=1)).sum()))
                self._add_solution(points)
                return ob.PlannerStatus.EXACT_SOLUTION
        return ob.PlannerStatus.TIMEOUT

    def _path_to(self, j: int) -> np.ndarray:
        chain = []
        while j >= 0:
            chain.append(j)
            j = int(self._parent[j])
        return self._nodes[chain[::-1]].copy()

    def _stats(self) -> dict[str, int | float]:
        return {
            "nodes_a": self._n,
            "nodes_b": 0,
            "graph_states": self._n,
            "graph_motions": max(self._n - 1, 0),
        }

    def trees(self) -> list[tuple[np.ndarray, np.ndarray]]:
        if self._nodes is None:
            return []
        return [(self._nodes[: self._n].copy(), self._parent[: self._n].copy())]
