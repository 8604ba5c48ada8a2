"""The greedy shortcut (paper §3.1.2) and the ``X+greedy`` planner wrapper.

:func:`greedy_shortcut`: from the current anchor ``i`` (starting at the first point),
connect to the farthest later point ``j`` whose straight segment is collision-free, drop
the points between, continue from ``j`` until the last point. The result is a
subsequence of the input that keeps both ends; each kept segment is either checked
collision-free or an edge of the input path, so the output is collision-free when the
input is, and it is never longer (triangle inequality).

Candidates are scanned from the far end. A candidate segment is first *probed* at a few
interior points (bisection order, ``probe_spacing`` apart at the finest): a probe state
in collision proves the segment in collision, exactly, for the price of a state check;
a segment passing every probe is then checked exactly with ``si.checkMotion``. Probing
changes the effort, never the result.

:class:`GreedyPlanner` is itself an ``ompl.base.Planner`` (``X+greedy`` in the registry):
it runs the inner planner ``X`` (a C++ built-in or one of ours) on the same problem
definition, shortcuts the path it found with exact ``si.checkMotion``, and makes the
shortened path the problem definition's best solution. The greedy time is inside the
solve time, as the paper measures it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
from ompl import base as ob

from .base import (
    IMPROVEMENT_EPS_M,
    SEED_PARAM,
    HasLastError,
    HasParams,
    HasParamsRecord,
    HasStats,
    HasTrees,
    Param,
    PythonPlanner,
)
from .registry import PlannerEntry, register_suffix
from .star import polyline_length

__all__ = ["GreedyPlanner", "greedy_shortcut", "planner_data_trees"]

#: Finest probe spacing (m) used by default: about the inflated radius of the thinnest
#: obstacles of dense250 (1 m + 0.75 m), so probes catch most blocked segments.
DEFAULT_PROBE_SPACING_M = 1.5
#: Most probes per candidate segment.
_MAX_PROBES = 15


def _probe_fractions(length: float, spacing: float) -> tuple[float, ...]:
    """Interior fractions in bisection order (1/2, 1/4, 3/4, 1/8, ...) down to ``spacing``."""
    if spacing <= 0.0 or length <= spacing:
        return ()
    return _FRACTIONS[min(math.ceil(math.log2(length / spacing)), len(_FRACTIONS) - 1)]


def _bisection(levels: int) -> tuple[float, ...]:
    out: list[float] = []
    parts = 2
    for _ in range(levels):
        out.extend(k / parts for k in range(1, parts, 2))
        parts *= 2
    return tuple(out[:_MAX_PROBES])


#: Probe fractions by number of bisection levels (index 0 unused: no probes).
_FRACTIONS = tuple(_bisection(k) for k in range(0, 6))


def greedy_shortcut(
    points: Iterable[Iterable[float]],
    motion_valid: Callable[[Sequence[float], Sequence[float]], bool],
    state_valid: Callable[[Sequence[float]], bool] | None = None,
    probe_spacing: float = 0.0,
) -> list[int]:
    """Indices of the points the greedy shortcut keeps (first and last always).

    Parameters
    ----------
    points : sequence or array of points, (n, dim)
    motion_valid : callable
        ``motion_valid(p, q)``: exact validity of the straight segment.
    state_valid : callable, optional
        ``state_valid(p)``: exact validity of a state, used for the probes.
    probe_spacing : float
        Finest probe spacing, metres; 0 disables probing.
    """
    pts = [list(map(float, p)) for p in points]
    n = len(pts)
    if n <= 2:
        return list(range(n))
    keep = [0]
    i = 0
    while i < n - 1:
        j = n - 1
        while j > i + 1:
            if _segment_ok(pts[i], pts[j], motion_valid, state_valid, probe_spacing):
                break
            j -= 1
        keep.append(j)
        i = j
    return keep


def _segment_ok(
    p: list[float],
    q: list[float],
    motion_valid: Callable[[Sequence[float], Sequence[float]], bool],
    state_valid: Callable[[Sequence[float]], bool] | None,
    spacing: float,
) -> bool:
    if state_valid is not None and spacing > 0.0:
        fr = _probe_fractions(math.dist(p, q), spacing)
        if fr:
            d = [b - a for a, b in zip(p, q, strict=True)]
            for f in fr:
                if not state_valid([a + f * e for a, e in zip(p, d, strict=True)]):
                    return False
    return bool(motion_valid(p, q))


def planner_data_trees(planner: ob.Planner) -> list[tuple[np.ndarray, np.ndarray]]:
    """Trees of a C++ planner from its ``PlannerData`` (for plotting).

    Vertices are grouped by tag (RRTConnect and friends tag the start tree 1 and the goal
    tree 2) and each group is rooted by a breadth-first walk from its start/goal vertices
    over the (undirected) edges. Only for C++ planners: Python planners give ``trees()``.
    """
    si = planner.getSpaceInformation()
    pd = ob.PlannerData(si)
    planner.getPlannerData(pd)
    n = pd.numVertices()
    if n == 0:
        return []
    dim = si.getStateDimension()
    X = np.empty((n, dim))
    tags = np.empty(n, dtype=np.int64)
    adj: list[list[int]] = [[] for _ in range(n)]
    for v in range(n):
        vert = pd.getVertex(v)
        s = vert.getState()
        X[v] = [s[i] for i in range(dim)]
        tags[v] = vert.getTag()
        for w in pd.getEdges(v):
            adj[v].append(int(w))
            adj[int(w)].append(v)
    roots = [pd.getStartIndex(k) for k in range(pd.numStartVertices())]
    roots += [pd.getGoalIndex(k) for k in range(pd.numGoalVertices())]
    parent = np.full(n, -2, dtype=np.int64)
    out = []
    for tag in sorted(set(tags.tolist())):
        members = np.flatnonzero(tags == tag)
        local = {int(v): k for k, v in enumerate(members)}
        par = np.full(len(members), -1, dtype=np.int64)
        seeds = [r for r in roots if r in local] or [int(members[0])]
        seen = set(seeds)
        queue = list(seeds)
        for r in seeds:
            parent[r] = -1
        while queue:
            v = queue.pop(0)
            for w in adj[v]:
                if w in local and w not in seen:
                    seen.add(w)
                    par[local[w]] = local[v]
                    queue.append(w)
        out.append((X[members], par))
    return out


class GreedyPlanner(PythonPlanner):
    """``X+greedy``: planner ``X`` followed by the greedy shortcut (paper §3.1.2).

    Parameters
    ----------
    si : ompl.base.SpaceInformation
    inner : ompl.base.Planner
        The planner ``X`` (allocated on ``si``).
    name : str
        The wrapper's name, e.g. ``"RRTConnect+greedy"``.

    Parameters it does not declare itself (``greedy_probe_spacing``) are forwarded to the
    inner planner (``seed`` to both; the wrapper draws no seed of its own).

    Progress and first solution: the inner planner runs under a termination condition
    that also watches the problem definition once per inner iteration, like the timing
    wrapper of a benchmark does. Every exact solution the inner planner makes visible
    there while it runs (an anytime planner of ours adds each improvement at once)
    becomes a progress row at the moment it appears; then the shortened path is one more
    row when it is shorter. ``first_solution_time`` / ``first_solution_length`` are the
    first row: for an anytime inner its first solution, for an inner that returns at its
    first solution the shortened path (the inner's path is shortcut before anyone could
    see it, so the shortcut's time is part of the time to the first solution, as the
    paper measures it).
    """

    NAME = "greedy"
    SEED = dataclasses.replace(
        SEED_PARAM,
        description="passed to X (a C++ X draws from OMPL's RNG); the shortcut draws nothing",
    )
    PARAMS = (
        Param(
            "greedy_probe_spacing",
            float,
            DEFAULT_PROBE_SPACING_M,
            low=0.0,
            unit="m",
            description="finest spacing of the probe states tried before an exact segment check"
            " (0: no probes; changes effort, never the result)",
        ),
    )

    def __init__(self, si: ob.SpaceInformation, inner: ob.Planner, name: str) -> None:
        self.inner = inner
        self._inner_pdef = None
        self._inner_params: dict[str, str] = {}
        super().__init__(si, name)
        self._raw: np.ndarray | None = None
        self._inner_stats: dict[str, Any] = {}
        self._greedy: dict[str, float] = {}

    # ------------------------------------------------------------------ parameters

    def _reseed(self, seed: int | None) -> None:
        # the wrapper draws no random numbers: drawing a seed here would consume an OMPL
        # RNG (shifting every later planner's seed) and record a seed nothing used
        self._seed_used = seed

    def set_param(self, name: str, value: Any) -> None:
        if name == "greedy_probe_spacing":
            super().set_param(name, value)
            return
        if name == "seed":
            super().set_param(name, value)
            if isinstance(self.inner, HasParams):
                self.inner.set_param(name, value)
            else:  # a C++ planner draws from OMPL's RNG, seeded per process
                self._inner_params["seed"] = str(value)
            return
        from .registry import apply_params  # late: the registry imports this module

        apply_params(self.inner, {name: value})
        self._inner_params[name] = str(value)

    def params_record(self) -> dict[str, str]:
        """The inner planner's parameters (its seed in effect) and the wrapper's own."""
        if isinstance(self.inner, HasParamsRecord):
            out = dict(self.inner.params_record())
        else:
            out = dict(self._inner_params)
        for n, v in self._values.items():
            if n != "seed":
                out[n] = self._decl[n].format(v)
        return out

    # ------------------------------------------------------------------ OMPL interface

    def _sync_inner(self) -> None:
        """Give the inner planner our problem definition; set it up once per problem."""
        pdef = self.getProblemDefinition()
        if self._inner_pdef is not pdef:
            self.inner.setProblemDefinition(pdef)
            self.inner.setup()
            self._inner_pdef = pdef

    def setup(self) -> None:
        super().setup()
        self._sync_inner()

    def _clear(self) -> None:
        self.inner.clear()
        self._raw = None
        self._inner_stats = {}
        self._greedy = {}

    def _watching(
        self, ptc: ob.PlannerTerminationCondition, pdef: ob.ProblemDefinition
    ) -> ob.PlannerTerminationCondition:
        """``ptc``, also recording each exact solution that appears in ``pdef`` (a row)."""
        seen = [pdef.getSolutionCount()]

        def watch() -> bool:
            n = pdef.getSolutionCount()
            if n != seen[0]:
                seen[0] = n
                if pdef.hasExactSolution():
                    self._record_cost(float(pdef.getSolutionPath().length()))
            return bool(ptc())

        return ob.PlannerTerminationCondition(watch)

    def _solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        self._sync_inner()
        pdef = self.getProblemDefinition()
        pdef.clearSolutionPaths()
        st = self.inner.solve(self._watching(ptc, pdef))
        t_inner = self._elapsed()
        kind = st.getStatus()
        inner_error = self.inner.last_error if isinstance(self.inner, HasLastError) else None
        if inner_error:
            self.last_error = f"{self.inner.getName()}: {inner_error}"
        elif kind == ob.PlannerStatus.CRASH:
            self.last_error = f"{self.inner.getName()} returned CRASH without an error text"
        if isinstance(self.inner, HasStats):
            self._inner_stats = dict(self.inner.stats())
        if not pdef.hasSolution():
            return kind
        approximate = bool(pdef.hasApproximateSolution())
        diff = float(pdef.getSolutionDifference())
        path = pdef.getSolutionPath()
        dim = self.getSpaceInformation().getStateDimension()
        raw = np.array([[s[i] for i in range(dim)] for s in path.getStates()], dtype=float)
        self._raw = raw
        valid, motion, _ = self._bind()
        s0 = self._effort.state_checks
        g0 = self._effort.segment_checks
        keep = greedy_shortcut(raw, motion, valid, self.param("greedy_probe_spacing"))
        short = raw[keep]
        length = polyline_length(short)
        # the shortened path must be the problem definition's best: it orders exact
        # solutions by length, so it is simply added when shorter than every other;
        # otherwise (no shortcut, rounding, or an approximate solution, ordered by its
        # distance to the goal) it replaces them
        if approximate or not length < float(path.length()) - IMPROVEMENT_EPS_M:
            pdef.clearSolutionPaths()
        self._add_solution(short, approximate=approximate, diff=diff)
        t_done = self._elapsed()
        if not approximate:
            self._record_cost(length)
        self._greedy = {
            "greedy_time": t_done - t_inner,
            "greedy_state_checks": self._effort.state_checks - s0,
            "greedy_segment_checks": self._effort.segment_checks - g0,
            "raw_length": polyline_length(raw),
            "inner_time": t_inner,
        }
        return kind

    # ------------------------------------------------------------------ results

    def stats(self) -> dict[str, int | float]:
        """The inner planner's stats (NaN where a C++ planner cannot tell) plus the greedy's.

        ``state_checks`` / ``segment_checks`` include the greedy's; ``first_solution_time``
        and ``first_solution_length`` are the first progress row (see the class
        docstring); ``raw_first_solution_time`` / ``raw_first_solution_length`` the
        inner planner's own first solution.
        """
        own = super().stats()
        g = dict(self._greedy)
        if self._inner_stats:
            out: dict[str, int | float] = dict(self._inner_stats)
        else:
            out = {k: math.nan for k in own}
            out.update(self._cpp_graph())
            out["iterations"] = math.nan
        for k in ("state_checks", "segment_checks"):
            out[k] = out.get(k, math.nan) + g.get(f"greedy_{k}", 0)
        out["raw_first_solution_time"] = out.get("first_solution_time", math.nan)
        out["raw_first_solution_length"] = out.get("first_solution_length", math.nan)
        if not self._inner_stats and self._raw is not None:
            out["raw_first_solution_time"] = g.get("inner_time", math.nan)
            out["raw_first_solution_length"] = g.get("raw_length", math.nan)
        out["first_solution_time"] = own["first_solution_time"]
        out["first_solution_length"] = own["first_solution_length"]
        out["path_points_raw"] = 0 if self._raw is None else len(self._raw)
        out["path_points_greedy"] = own["path_points_raw"]
        out.update(g)
        return out

    def _cpp_graph(self) -> dict[str, int | float]:
        try:
            trees = planner_data_trees(self.inner)
        except Exception:  # pragma: no cover - statistics must not fail a run
            return {}
        sizes = [len(t[0]) for t in trees]
        motions = sum(int((t[1] >= 0).sum()) for t in trees)
        return {
            "nodes_a": sizes[0] if sizes else 0,
            "nodes_b": sizes[1] if len(sizes) > 1 else 0,
            "graph_states": sum(sizes),
            "graph_motions": motions,
        }

    def trees(self) -> list[tuple[np.ndarray, np.ndarray]]:
        if isinstance(self.inner, HasTrees):
            return self.inner.trees()
        return planner_data_trees(self.inner)

    def raw_points(self) -> np.ndarray | None:
        """The inner planner's path before the shortcut, ``(n, dim)``, or None."""
        return None if self._raw is None else self._raw.copy()


def _with_greedy(entry: PlannerEntry) -> PlannerEntry:
    name = f"{entry.name}+greedy"

    def allocate(si: ob.SpaceInformation) -> ob.Planner:
        return GreedyPlanner(si, entry.allocate(si), name)

    # the wrapper's solve is Python whatever X is; the registry records X's language as inner
    return PlannerEntry(name, allocate, "Python", f"{entry.name} followed by the greedy shortcut")


register_suffix(
    "greedy",
    _with_greedy,
    params=GreedyPlanner.declared_params(),
    description="X followed by the greedy shortcut (paper §3.1.2)",
)
