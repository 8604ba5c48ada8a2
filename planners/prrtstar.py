"""P-RRT*: RRT* with Randomized Gradient Descent sampling (Qureshi & Ayaz 2016).

Each iteration draws a uniform sample in the bounds (the goal itself with probability
``goal_bias``), moves it toward the goal by RGD (:mod:`.rgd`), rejects it if it is in
collision (paper §4: samples closer than the inflation are excluded), then extends the
single start-rooted tree by the RRT* step (:mod:`.star`).

Decisions where the sources are silent (recorded in ``docs/planners.md``):

- Stops at the first node inside the goal region, as the paper measures it; with
  ``anytime`` it keeps optimising until the termination condition and returns the best
  goal node. Every improvement is a progress row and is added to the problem
  definition in the iteration that finds it (a watching wrapper sees it at once).
- No goal bias by default: P-RRT*'s RGD already pulls every sample toward the goal;
  ``goal_bias`` (OMPL RRTstar's is 0.05) is an option.
- On timeout without an exact solution, the node nearest to the goal gives an
  approximate solution (as OMPL's RRTstar does); the status is then
  ``APPROXIMATE_SOLUTION``.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np
from ompl import base as ob

from .base import Param
from .registry import register
from .sampling import BoxSource
from .star import STAR_PARAMS, StarPlanner, polyline_length
from .tree import Tree

__all__ = ["PRRTstar"]


class PRRTstar(StarPlanner):
    """P-RRT* (Qureshi & Ayaz, "Potential functions based sampling heuristic for optimal
    path planning", Autonomous Robots 2016), as an OMPL planner. See the module docstring.
    """

    NAME = "PRRTstar"
    PARAMS = (
        *STAR_PARAMS,
        Param(
            "goal_bias",
            float,
            0.0,
            low=0.0,
            high=1.0,
            description="probability of sampling the goal (ours: none; OMPL RRTstar: 0.05)",
        ),
        Param(
            "anytime",
            bool,
            False,
            description=(
                "keep optimising after the first solution until the termination condition"
                " (each improvement is published at once)"
            ),
        ),
    )

    def __init__(self, si: ob.SpaceInformation, name: str | None = None, **params: Any) -> None:
        super().__init__(si, name, **params)
        self._tree: Tree | None = None

    def _clear(self) -> None:
        self._tree = None

    def _solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        self._begin()
        start, goal = self._start_goal(self.dim)
        if start is None:
            return ob.PlannerStatus.INVALID_START
        if goal is None:
            return ob.PlannerStatus.INVALID_GOAL
        tree = Tree(start)
        self._tree = tree
        eff = self._effort
        if self.goal_satisfied(start):
            self._improve(0.0, lambda: np.array([start]))
            return ob.PlannerStatus.EXACT_SOLUTION
        box = BoxSource(self.rng, self.low, self.high)
        goal_bias = self.param("goal_bias")
        anytime = self.param("anytime")
        goal_nodes: list[int] = []
        best = -1
        while not ptc():
            eff.iterations += 1
            eff.samples += 1
            x = list(goal) if goal_bias > 0.0 and box.uniform01() < goal_bias else box.next()
            if not self.valid(x):  # rejected before RGD: same result, less work (see .bdiprrtstar)
                eff.samples_rejected_collision += 1
                continue
            x = self.descend(x, goal)
            new = self.extend(tree, x, valid_target=True)
            if new < 0:
                continue
            if self.goal_satisfied(tree.X[new]):
                goal_nodes.append(new)
                if not anytime:
                    best = new
                    self._improve(float(tree.cost[new]), partial(self.path_points, tree, new))
                    break
            if goal_nodes:  # rewiring may have lowered a goal node's cost
                best = self._publish_best(tree, goal_nodes)
        if best >= 0:
            if anytime:  # the last iteration's rewiring may have lowered it once more
                self._publish_best(tree, goal_nodes)
            return ob.PlannerStatus.EXACT_SOLUTION
        # approximate solution: the node closest to the goal (as OMPL's RRTstar)
        i = int(np.argmin(tree.sq_dists(goal)))
        if i > 0:
            pts = self.path_points(tree, i)
            self._add_solution(pts, approximate=True, diff=self.goal_distance(pts[-1]))
            return ob.PlannerStatus.APPROXIMATE_SOLUTION
        return ob.PlannerStatus.TIMEOUT

    def _publish_best(self, tree: Tree, goal_nodes: list[int]) -> int:
        """The cheapest goal node (first on ties); its path is added at once if it improves."""
        costs = tree.cost[goal_nodes]
        best = goal_nodes[int(np.argmin(costs))]
        self._improve(float(tree.cost[best]), lambda: self.path_points(tree, best))
        return best

    def _stats(self) -> dict[str, int | float]:
        tree = self._tree
        n = 0 if tree is None else tree.n
        out: dict[str, int | float] = {
            "nodes_a": n,
            "nodes_b": 0,
            "graph_states": n,
            "graph_motions": max(n - 1, 0),
        }
        if self._solution is not None:
            out["solution_length"] = polyline_length(self._solution)
        return out

    def trees(self) -> list[tuple[np.ndarray, np.ndarray]]:
        return [] if self._tree is None else [self._tree.arrays()]


register("PRRTstar", PRRTstar, description="P-RRT*: RRT* with RGD sampling (Python)")
