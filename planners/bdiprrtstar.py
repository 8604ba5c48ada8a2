"""BDIP-RRT*: bidirectional dynamic informed P-RRT* (Zhu et al., Actuators 2025, §3.1, Alg. 1).

Two trees, ``T_a`` rooted at the start and ``T_b`` rooted at the goal (a state sampled
from the goal region), never swapped. One iteration (our reading of Algorithm 1, recorded
with its measurements in ``docs/planners.md``):

1. **Sample** ``x_rand`` from an ellipsoid (:class:`.sampling.Ellipsoid`): foci
   ``(start, goal)`` until both trees have an inserted node, afterwards the parents of the
   most recently inserted nodes of ``T_a`` and ``T_b`` (the *dynamic* ellipse); the focal
   distance is floored at ``range``. ``x_ball`` is uniform by volume in the shell
   ``shell_p <= |x| <= 1`` (the paper's probability adjustment). Samples outside the
   bounds are redrawn (counted).
2. **RGD** toward the attractor (:mod:`.rgd`): by default the other tree's newest node
   (its root before it has one) — the trees are pulled toward each other's fronts, the
   "sample bias through a potential field" of the text. ``attractor="goal"`` is the
   literal reading (``T_a`` toward the goal, ``T_b`` toward the start). Samples in
   collision are rejected (paper §4) before RGD: RGD would not move them (their
   clearance is below ``d_obs``), and it never moves a valid sample into collision, so
   the order saves work without changing any result.
3. **T_a step**: the RRT* extend of :mod:`.star` (Nearest, Steer, Near, ListSort,
   ChooseBestParent, Insert, Rewire).
4. **Connection** (``connect="nearest"``, default): the new node is joined to its nearest
   node of the other tree when that is within ``connect_distance`` and the segment is
   collision-free; the text's "until the distance between them is less than a certain
   threshold". ``connect="newest"`` is Algorithm 1 line 29 as written: only the two
   newest nodes are tested (after the ``T_b`` step, within ``connect_distance``).
5. **T_b step** (only if ``T_a`` inserted): a sample from the *static* ellipse
   ``(start, goal)`` (line 20; ``tree_b_ellipse="dynamic"`` uses the dynamic one), RGD,
   and the RRT* extend from ``T_b``'s node nearest to that sample, then the connection
   test of ``x_new_b`` against ``T_a``. Algorithm 1 line 19 as written steers from
   ``T_b``'s node nearest to ``x_new`` instead (``tree_b_nearest="x_new"``);
   measured on the tuning worlds (seeds 100-111, 20 planner seeds each, 2 s) it solved
   97 % of runs against 100 %, at 3x the effort (median 2862 against 1169 checks): when
   the trees' fronts face each other across a wall of cylinders, every ``T_b`` step starts
   at the wall and ``T_a`` piles up nodes on the other side (on dense250 only 60-65 % of
   runs connected within 2 s). It gives 1.6 % shorter greedy paths when it does connect.
   So the default is the node nearest to ``T_b``'s own sample (plain RRT*), a decision
   of ours recorded here and in ``docs/planners.md``.

The path is ``root_a ... x_a`` followed by ``x_b ... root_b``. The planner returns at the
first connection (a fast first-solution planner). With ``anytime`` it keeps growing both
trees until the termination condition, collecting connections, and returns the
cheapest (cost-to-come through both trees, re-evaluated every iteration as rewiring
lowers them). Each cheaper path is added to the problem definition in the iteration
that finds it, so a wrapper watching the problem definition sees it at once.

The greedy shortcut of Algorithm 1 line 30 is the separate post-processor
(:mod:`.greedy`): ``BDIPRRTstar+greedy``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from ompl import base as ob

from .base import Param
from .registry import register
from .sampling import BallShellSource, Ellipsoid, squared_norms
from .star import MAX_RANGE_M, STAR_PARAMS, StarPlanner, polyline_length
from .tree import Tree

__all__ = ["BDIPRRTstar"]

#: Redraws of an out-of-bounds ellipsoid sample before the iteration gives up (the
#: termination condition is checked between iterations).
_MAX_REDRAWS = 100


class BDIPRRTstar(StarPlanner):
    """BDIP-RRT* (Zhu, Gao, Li & Li, "Fast Dynamic P-RRT*-Based UAV Path Planning and
    Trajectory Tracking Control Under Dense Obstacles", Actuators 14(5) 211, 2025).

    See the module docstring for the algorithm and every decision taken where the paper
    is silent.
    """

    NAME = "BDIPRRTstar"
    PARAMS = (
        *STAR_PARAMS,
        Param(
            "k_e",
            float,
            1.3,
            low=1.0,
            low_open=True,
            description=(
                "ellipsoid transverse diameter / focal distance (paper: set by the map;"
                " our default 1.3)"
            ),
        ),
        Param(
            "shell_p",
            float,
            0.75,
            low=0.0,
            high=0.999,
            description=(
                "inner radius p of the sampling shell p <= norm(x_ball) <= 1 (paper: 0.5 < p < 1;"
                " our default 0.75; 0 samples the whole ellipsoid, for ablations)"
            ),
        ),
        Param(
            "focal_floor",
            float,
            0.0,
            low=0.0,
            unit="m",
            high=MAX_RANGE_M,
            description="floor of the ellipse's focal distance c; 0 means the range",
        ),
        Param(
            "dynamic",
            bool,
            True,
            description="ellipse foci follow the parents of the newest nodes (false: static)",
        ),
        Param(
            "attractor",
            str,
            "other_tree",
            choices=("other_tree", "goal"),
            description=(
                "RGD attractor: the other tree's newest node (our default) or the literal"
                " reading (T_a toward the goal, T_b toward the start)"
            ),
        ),
        Param(
            "connect",
            str,
            "nearest",
            choices=("nearest", "newest"),
            description=(
                "connection test: new node vs its nearest node of the other tree (default)"
                " or newest-to-newest (Algorithm 1 line 29)"
            ),
        ),
        Param(
            "connect_distance",
            float,
            0.0,
            low=0.0,
            unit="m",
            allow_inf=True,
            description=(
                "connection threshold d_conn; 0 means the steering range, inf any distance"
            ),
        ),
        Param(
            "tree_b_ellipse",
            str,
            "static",
            choices=("static", "dynamic"),
            description="T_b samples the static (start, goal) ellipse (line 20) or the dynamic one",
        ),
        Param(
            "tree_b_nearest",
            str,
            "sample",
            choices=("x_new", "sample"),
            description="T_b extends from its node nearest to its sample or to x_new (line 19)",
        ),
        Param(
            "anytime",
            bool,
            False,
            description=(
                "keep growing after the first connection and return the cheapest"
                " (each improvement is published at once)"
            ),
        ),
    )

    def __init__(self, si: ob.SpaceInformation, name: str | None = None, **params: Any) -> None:
        super().__init__(si, name, **params)
        self._ta: Tree | None = None
        self._tb: Tree | None = None
        self._connections: list[tuple[int, int]] = []

    def _clear(self) -> None:
        self._ta = None
        self._tb = None
        self._connections = []

    # ------------------------------------------------------------------ pieces

    def _sample(self, ell: Ellipsoid, shell: BallShellSource) -> list[float] | None:
        """An in-bounds ellipsoid sample, or None after too many redraws (counted)."""
        eff = self._effort
        for _ in range(_MAX_REDRAWS):
            eff.samples += 1
            x = ell.map(shell.next())
            if self.in_bounds(x):
                return x
            eff.samples_rejected_bounds += 1
        return None

    def _try_connect(self, p_tree: Tree, i: int, q_tree: Tree, j: int, d: float) -> bool:
        """Record a connection of ``p_tree[i]`` with ``q_tree[j]`` if valid and close enough."""
        if d > self._d_conn:
            return False
        if not self.motion(p_tree.X[i].tolist(), q_tree.X[j].tolist()):
            return False
        pair = (i, j) if p_tree is self._ta else (j, i)
        self._connections.append(pair)
        return True

    def _trees(self) -> tuple[Tree, Tree]:
        """``(T_a, T_b)`` of the running solve."""
        if self._ta is None or self._tb is None:
            raise RuntimeError("BDIP-RRT*: the trees exist only during a solve")
        return self._ta, self._tb

    def _best_connection(self) -> tuple[int, int, float]:
        """The cheapest connection ``(i in T_a, j in T_b, cost)`` (first one on ties)."""
        ta, tb = self._trees()
        pairs = np.array(self._connections, dtype=np.int64)
        ia, ib = pairs[:, 0], pairs[:, 1]
        gap = np.sqrt(squared_norms(ta.X[ia] - tb.X[ib]))
        cost = ta.cost[ia] + gap + tb.cost[ib]
        k = int(np.argmin(cost))
        return int(ia[k]), int(ib[k]), float(cost[k])

    def _connection_path(self, ia: int, ib: int) -> np.ndarray:
        """``root_a ... T_a[ia]`` followed by ``T_b[ib] ... root_b``, ``(n, dim)``."""
        ta, tb = self._trees()
        return np.vstack([self.path_points(ta, ia), self.path_points(tb, ib)[::-1]])

    def _publish_best(self) -> bool:
        """Record the cheapest connection and add its path at once if it improves."""
        ia, ib, cost = self._best_connection()
        return self._improve(cost, lambda: self._connection_path(ia, ib))

    # ------------------------------------------------------------------ solve

    # One loop body is one iteration of Algorithm 1, its steps in the paper's order, so the
    # code reads against the paper; its branches are the paper's variants (the parameters
    # read into locals above the loop). Split into methods, each iteration would pass the
    # trees, the ellipsoid and the counters through calls on the solve's hottest path.
    def _solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:  # noqa: C901
        self._begin()
        start, goal = self._start_goal(self.dim)
        if start is None:
            return ob.PlannerStatus.INVALID_START
        if goal is None:
            return ob.PlannerStatus.INVALID_GOAL
        ta = Tree(start)
        tb = Tree(goal)
        self._ta, self._tb = ta, tb
        self._connections = []
        if self.goal_satisfied(start):
            self._improve(0.0, lambda: np.array([start]))
            return ob.PlannerStatus.EXACT_SOLUTION
        eta = self._eta
        self._d_conn = self.param("connect_distance") or eta
        k_e = self.param("k_e")
        c_floor = self.param("focal_floor") or eta
        shell = BallShellSource(self.rng, self.dim, self.param("shell_p"))
        static = Ellipsoid(start, goal, k_e, c_floor)
        dynamic = self.param("dynamic")
        to_other = self.param("attractor") == "other_tree"
        nearest_conn = self.param("connect") == "nearest"
        b_dynamic = self.param("tree_b_ellipse") == "dynamic"
        b_from_x_new = self.param("tree_b_nearest") == "x_new"
        anytime = self.param("anytime")
        eff = self._effort
        ell_key = None
        ell = static
        while not ptc():
            eff.iterations += 1
            if anytime and self._connections:  # rewiring may have lowered a connection's cost
                self._publish_best()
            # 1. the sampling ellipsoid: dynamic once both trees have an inserted node
            if dynamic and ta.newest >= 0 and tb.newest >= 0:
                key = (int(ta.parent[ta.newest]), int(tb.parent[tb.newest]))
                if key != ell_key:
                    ell = Ellipsoid(ta.X[key[0]].tolist(), tb.X[key[1]].tolist(), k_e, c_floor)
                    ell_key = key
            else:
                ell = static
            x = self._sample(ell, shell)
            if x is None:
                continue
            if not self.valid(x):  # paper §4: samples closer than the inflation are excluded
                eff.samples_rejected_collision += 1
                continue
            # 2. RGD toward the attractor
            if to_other:
                att = tb.X[tb.newest if tb.newest >= 0 else 0].tolist()
            else:
                att = goal
            x = self.descend(x, att)  # stays valid (RGD never enters an obstacle)
            # 3. T_a step
            a_new = self.extend(ta, x, valid_target=True)
            if a_new < 0:
                continue
            x_new = ta.X[a_new].tolist()
            near_b = tb.nearest(x_new)
            if nearest_conn and self._try_connect(ta, a_new, tb, near_b[0], near_b[1]):
                if self._connected(anytime):
                    break
            # 5. T_b step
            xb = self._sample(ell if b_dynamic else static, shell)
            if xb is None:
                continue
            att_b = x_new if to_other else start
            if not self.valid(xb):
                eff.samples_rejected_collision += 1
                continue
            xb = self.descend(xb, att_b)
            b_new = self.extend(tb, xb, nearest=near_b if b_from_x_new else None, valid_target=True)
            if b_new < 0:
                continue
            xb_new = tb.X[b_new].tolist()
            if nearest_conn:
                i, d = ta.nearest(xb_new)
                hit = self._try_connect(tb, b_new, ta, i, d)
            else:
                hit = self._try_connect(ta, a_new, tb, b_new, math.dist(x_new, xb_new))
            if hit and self._connected(anytime):
                break
        if not self._connections:
            return ob.PlannerStatus.TIMEOUT
        # the last iteration's rewiring may have lowered the best cost once more
        self._publish_best()
        return ob.PlannerStatus.EXACT_SOLUTION

    def _connected(self, anytime: bool) -> bool:
        """Publish the best path after a new connection; True if the solve should stop."""
        self._publish_best()
        return not anytime

    # ------------------------------------------------------------------ results

    def _stats(self) -> dict[str, int | float]:
        na = 0 if self._ta is None else self._ta.n
        nb = 0 if self._tb is None else self._tb.n
        out: dict[str, int | float] = {
            "nodes_a": na,
            "nodes_b": nb,
            "graph_states": na + nb,
            "graph_motions": max(na - 1, 0) + max(nb - 1, 0) + len(self._connections),
            "connections": len(self._connections),
        }
        if self._solution is not None:
            out["solution_length"] = polyline_length(self._solution)
        return out

    def trees(self) -> list[tuple[np.ndarray, np.ndarray]]:
        return [t.arrays() for t in (self._ta, self._tb) if t is not None]


register(
    "BDIPRRTstar",
    BDIPRRTstar,
    description="BDIP-RRT*: bidirectional dynamic informed P-RRT* (Python, paper §3.1)",
)
