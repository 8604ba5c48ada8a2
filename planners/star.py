"""Shared RRT* machinery of P-RRT* and BDIP-RRT*: parameters, RGD, steer and the star extend.

The extend step is RRT*'s (Karaman & Frazzoli 2011) as P-RRT* and Algorithm 1 use it:
Nearest, Steer (step ``range``), Near (shrinking ball), ListSort (near nodes by
cost-to-come plus edge length), ChooseBestParent (the first of the sorted list with a
collision-free edge), Insert, Rewire (a near node is re-parented to the new node when
that lowers its cost-to-come and the edge is collision-free).

Near radius (``docs/planners.md``): ``min(gamma (log n / n)^(1/d), 2 range)`` with ``n``
the tree size plus one and OMPL RRTstar's ``gamma = rewire_factor (2 (1 + 1/d))^(1/d)
(mu(X) / zeta_d)^(1/d)`` (``mu`` the space measure, ``zeta_d`` the unit-ball volume).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import ClassVar

import numpy as np

from .base import Param, PythonPlanner
from .rgd import rgd, rgd_line
from .tree import Tree

__all__ = ["STAR_PARAMS", "StarPlanner", "polyline_length", "steer"]

#: Relative slack (m) below which a rewire is not considered an improvement.
_REWIRE_EPS_M = 1e-9

#: Largest steering step (m), OMPL's upper end for the ``range`` of its RRT planners.
MAX_RANGE_M = 10000.0

STAR_PARAMS = (
    Param(
        "range",
        float,
        3.0,
        low=0.0,
        low_open=True,
        high=MAX_RANGE_M,
        unit="m",
        description="steering step eta (paper §4: 3 m; OMPL's upper end 10000 m)",
    ),
    Param(
        "rgd_step",
        float,
        0.3,
        low=0.0,
        low_open=True,
        unit="m",
        description="RGD step lambda (our default)",
    ),
    Param(
        "rgd_max_steps",
        int,
        20,
        low=0,
        description="RGD iterations k (our default); 0 disables RGD",
    ),
    Param(
        "rgd_d_obs",
        float,
        0.5,
        low=0.0,
        unit="m",
        description="RGD stops when the clearance is at most d_obs* (our default)",
    ),
    Param(
        "rgd_k_rep",
        float,
        0.0,
        low=0.0,
        unit="m^3",
        description="RGD repulsion gain k_rep; 0 = no repulsion (our default)",
    ),
    Param(
        "rgd_d0",
        float,
        2.0,
        low=0.0,
        unit="m",
        description="RGD repulsion influence distance d0 (used when rgd_k_rep > 0)",
    ),
    Param(
        "rewire_factor",
        float,
        1.1,
        low=0.0,
        low_open=True,
        description="multiplier of the RRT* ball constant gamma (OMPL RRTstar's default 1.1)",
    ),
)


def steer(p: Sequence[float], q: Sequence[float], eta: float) -> tuple[list[float], float]:
    """``q`` if within ``eta`` of ``p``, else the point ``eta`` from ``p`` toward ``q``.

    Returns the point and its distance from ``p``.
    """
    if len(p) == 3:  # the hot case, in scalars
        d0 = q[0] - p[0]
        d1 = q[1] - p[1]
        d2 = q[2] - p[2]
        d = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        if d <= eta:
            return list(q), d
        s = eta / d
        return [p[0] + s * d0, p[1] + s * d1, p[2] + s * d2], eta
    diff = [b - a for a, b in zip(p, q, strict=True)]
    d = math.sqrt(sum(v * v for v in diff))
    if d <= eta:
        return list(q), d
    s = eta / d
    return [a + s * v for a, v in zip(p, diff, strict=True)], eta


class StarPlanner(PythonPlanner):
    """Base of the RRT*-style planners: parameters, RGD and the extend step."""

    PARAMS: ClassVar[tuple[Param, ...]] = STAR_PARAMS

    def _begin(self) -> bool:
        """Per-solve preparation; False if start or goal is missing (status set)."""
        si = self.getSpaceInformation()
        self.dim, self.low, self.high = self._space_info()
        self._low_l = self.low.tolist()
        self._high_l = self.high.tolist()
        self.valid, self.motion, self.clearance = self._bind()
        d = self.dim
        zeta = math.pi ** (d / 2.0) / math.gamma(d / 2.0 + 1.0)
        mu = si.getSpaceMeasure()
        self._gamma = (
            self.param("rewire_factor")
            * (2.0 * (1.0 + 1.0 / d)) ** (1.0 / d)
            * (mu / zeta) ** (1.0 / d)
        )
        self._eta = self.param("range")
        self._rgd = (
            self.param("rgd_max_steps"),
            self.param("rgd_step"),
            self.param("rgd_d_obs"),
            self.param("rgd_k_rep"),
            self.param("rgd_d0"),
        )
        goal = self.getProblemDefinition().getGoal()
        self._goal = goal
        self._goal_tol = float(goal.getThreshold()) if hasattr(goal, "getThreshold") else 0.0
        self._goal_state = si.allocState()
        return True

    def near_radius(self, n: int) -> float:
        """RRT* ball radius for a tree of ``n`` nodes (module docstring)."""
        card = n + 1
        r = self._gamma * (math.log(card) / card) ** (1.0 / self.dim)
        return min(r, 2.0 * self._eta)

    def goal_satisfied(self, p: Sequence[float]) -> bool:
        """The problem's goal test (``Goal.isSatisfied``) at ``p``."""
        s = self._goal_state
        for i in range(self.dim):
            s[i] = p[i]
        return bool(self._goal.isSatisfied(s))

    def goal_distance(self, p: Sequence[float]) -> float:
        """The goal's distance measure at ``p`` (``isSatisfiedWithDistance``)."""
        s = self._goal_state
        for i in range(self.dim):
            s[i] = p[i]
        return float(self._goal.isSatisfiedWithDistance(s)[1])

    def descend(self, z: list[float], attractor: Sequence[float]) -> list[float]:
        """RGD of ``z`` toward ``attractor`` with this planner's parameters (counted)."""
        k, step, d_obs, k_rep, d0 = self._rgd
        if k == 0:
            return list(z)
        if k_rep > 0.0:
            z, steps, _ = rgd(
                z,
                attractor,
                self.clearance,
                step=step,
                max_steps=k,
                d_obs=d_obs,
                stop_radius=self._goal_tol,
                k_rep=k_rep,
                d0=d0,
                low=self._low_l,
                high=self._high_l,
            )
        else:  # the straight-line walk (no bounds check needed: the box is convex)
            z, steps, _ = rgd_line(z, attractor, self.clearance, step, k, d_obs, self._goal_tol)
        self._effort.rgd_steps += steps
        return z

    def in_bounds(self, p: Sequence[float]) -> bool:
        lo = self._low_l
        hi = self._high_l
        if self.dim == 3:
            return lo[0] <= p[0] <= hi[0] and lo[1] <= p[1] <= hi[1] and lo[2] <= p[2] <= hi[2]
        return all(a <= v <= b for v, a, b in zip(p, lo, hi, strict=True))

    def extend(
        self,
        tree: Tree,
        target: Sequence[float],
        nearest: tuple[int, float] | None = None,
        valid_target: bool = False,
    ) -> int:
        """One RRT* extension of ``tree`` toward ``target``; the new index or -1.

        As OMPL's RRTstar: the steered state is accepted only if the motion from the
        node it was steered from is valid (one segment check decides a failure); the
        near set is then tried in order of cost-to-come plus edge length until a valid
        edge is found (the steering edge is known valid), and the validity results are
        reused by the rewire (edges are symmetric).

        Parameters
        ----------
        nearest : (index, distance), optional
            Node to steer from (default: the node nearest to ``target``).
        valid_target : bool
            Unused by the check order (kept for callers that validated ``target``).
        """
        if nearest is None:
            nearest = tree.nearest(target)
        i_near = nearest[0]
        X = tree.X
        motion = self.motion
        p_near = X[i_near].tolist()
        x_new, d_near = steer(p_near, target, self._eta)
        if d_near <= 0.0 or not motion(p_near, x_new):
            return -1
        idx, dist = tree.near(x_new, self.near_radius(tree.n))
        via = tree.cost[idx] + dist
        c_new = float(tree.cost[i_near]) + d_near
        parent = i_near
        checked: dict[int, bool] = {i_near: True}
        for k in np.argsort(via, kind="stable").tolist():
            if via[k] >= c_new:
                break
            j = int(idx[k])
            if j == i_near:
                continue
            ok = motion(X[j].tolist(), x_new)
            checked[j] = ok
            if ok:
                parent = j
                c_new = float(via[k])
                break
        new = tree.add(x_new, parent, c_new)
        # rewire: near nodes that get cheaper through the new node
        for k in np.flatnonzero(c_new + dist < tree.cost[idx] - _REWIRE_EPS_M).tolist():
            j = int(idx[k])
            if j == parent:
                continue
            c_j = c_new + float(dist[k])
            if c_j >= tree.cost[j] - _REWIRE_EPS_M:
                continue
            ok = checked.get(j)
            if ok is None:
                ok = motion(x_new, X[j].tolist())
            if ok:
                tree.rewire(j, new, c_j)
        return new

    def path_points(self, tree: Tree, i: int) -> np.ndarray:
        """Coordinates from the root of ``tree`` to node ``i``, ``(n, dim)``."""
        return tree.X[tree.path_to_root(i)[::-1]].copy()


def polyline_length(points: np.ndarray) -> float:
    """Length of a polyline ``(n, dim)``, metres.

    Summed with ``math.fsum`` over ``math.dist`` (correctly rounded, in software): the
    same on any CPU, unlike numpy's reductions (``docs/planners.md``, "Determinism").
    """
    pts = np.asarray(points, dtype=float).tolist()
    return math.fsum(math.dist(a, b) for a, b in zip(pts[:-1], pts[1:], strict=True))
