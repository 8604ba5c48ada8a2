"""A minimal user planner: plain RRT as an ``ompl.base.Planner`` subclass in Python.

Plug it into any uavbench command by its import path. The module must be importable: run
from the repository root (the working directory is on the path), or put the folder that
contains it on ``PYTHONPATH`` (``examples/``, never the repository root)::

    uavbench plan  --planner examples.simple_rrt:SimpleRRT --time 2 --out path.json
    uavbench bench --planners RRTConnect,examples.simple_rrt:SimpleRRT --runs 10
    PYTHONPATH=examples uavbench plan --planner simple_rrt:SimpleRRT --time 2 --out path.json

To ship a planner as a package that every command finds by name, see ``examples/plugin/``
and docs/plugins.md.

Only OMPL's interfaces are used (``si.isValid``, ``si.checkMotion``, the state space's
bounds, the problem definition), so it runs on any OMPL problem. The optional methods
``stats()`` and ``progress()`` and the attribute ``last_error`` (the protocols
``HasStats``, ``HasProgress`` and ``HasLastError`` of ``uavbench.planners``) let the
benchmark record its own effort counters, its anytime curve and why a run crashed;
without them it is still benchmarked (with the harness's own counts). It reads no clock
to decide anything (only to time-stamp its result), so under a collision-check budget a
seed gives the same run on any machine.
"""

from __future__ import annotations

import math
import time

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou


class SimpleRRT(ob.Planner):
    """Goal-biased RRT with a fixed step; stops at the first solution."""

    def __init__(self, si: ob.SpaceInformation, step: float = 3.0, goal_bias: float = 0.05):
        super().__init__(si, "SimpleRRT")
        self.step = step
        self.goal_bias = goal_bias
        # seeded from OMPL's RNG, so ompl.util.RNG.setSeed makes runs reproducible
        self.rng = np.random.default_rng(int(ou.RNG().uniformInt(0, 2**31 - 1)))
        self._stats: dict[str, float] = {}
        self._progress: list[tuple[float, float]] = []
        self.last_error: str | None = None

    def clear(self) -> None:
        super().clear()
        self._stats = {}
        self._progress = []

    def stats(self) -> dict[str, float]:
        return dict(self._stats)

    def progress(self) -> list[tuple[float, float]]:
        return list(self._progress)

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        self.last_error = None
        try:
            return self._solve(ptc)
        except Exception as exc:  # never let an exception escape into OMPL's benchmark
            self.last_error = f"{type(exc).__name__}: {exc}"
            return ob.PlannerStatus(ob.PlannerStatus.CRASH)

    def _solve(self, ptc) -> ob.PlannerStatus:
        t0 = time.perf_counter()
        si = self.getSpaceInformation()
        pdef = self.getProblemDefinition()
        goal = pdef.getGoal()
        start = self.getPlannerInputStates().nextStart()
        if start is None:
            return ob.PlannerStatus(ob.PlannerStatus.INVALID_START)
        dim = si.getStateDimension()
        bounds = si.getStateSpace().getBounds()
        lo = np.array([bounds.low[i] for i in range(dim)])
        hi = np.array([bounds.high[i] for i in range(dim)])
        goal_xyz = np.array([goal.getState()[i] for i in range(dim)])
        nodes = np.empty((1024, dim))
        parent = np.empty(1024, dtype=int)
        nodes[0] = [start[i] for i in range(dim)]
        parent[0] = -1
        n = 1
        a, b = si.allocState(), si.allocState()
        samples = 0
        while not ptc():
            samples += 1
            q = goal_xyz if self.rng.random() < self.goal_bias else self.rng.uniform(lo, hi)
            k = int(np.argmin(((nodes[:n] - q) ** 2).sum(axis=1)))
            d = q - nodes[k]
            dist = float(np.linalg.norm(d))
            new = q if dist <= self.step else nodes[k] + d * (self.step / dist)
            for i in range(dim):
                a[i] = float(nodes[k, i])
                b[i] = float(new[i])
            if not si.checkMotion(a, b):
                continue
            if n == nodes.shape[0]:
                nodes = np.vstack([nodes, np.empty_like(nodes)])
                parent = np.concatenate([parent, np.empty_like(parent)])
            nodes[n], parent[n] = new, k
            n += 1
            if goal.isSatisfied(b):
                path = og.PathGeometric(si)
                chain, j = [], n - 1
                while j >= 0:
                    chain.append(j)
                    j = parent[j]
                for j in reversed(chain):
                    s = si.allocState()
                    for i in range(dim):
                        s[i] = float(nodes[j, i])
                    path.append(s)
                length = path.length()
                pdef.addSolutionPath(path, False, 0.0, self.getName())
                t = time.perf_counter() - t0
                self._progress = [(t, length)]
                self._stats = {
                    "samples": samples,
                    "nodes_a": n,
                    "graph_states": n,
                    "graph_motions": n - 1,
                    "first_solution_time": t,
                    "first_solution_length": length,
                }
                return ob.PlannerStatus(ob.PlannerStatus.EXACT_SOLUTION)
        self._stats = {
            "samples": samples,
            "nodes_a": n,
            "graph_states": n,
            "graph_motions": n - 1,
            "first_solution_time": math.nan,
            "first_solution_length": math.nan,
        }
        return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)
