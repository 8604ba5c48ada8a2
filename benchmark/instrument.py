"""A time-stamped wrapper that measures any planner inside ``ompl.tools.Benchmark``.

Why a wrapper: the ompl 2.0.1 wheel cannot register Python progress properties
(``addPlannerProgressProperty`` is not bound) and its
``ProblemDefinition.setIntermediateSolutionCallback`` rejects Python callables (the
binding lacks nanobind's ``std::function`` caster: verified), and OMPL's progress
thread polls every 50 ms. So every benchmarked planner — C++ built-in or Python — runs
inside :class:`InstrumentedPlanner`, an ``ob.Planner`` with the inner planner's name that
calls ``inner.solve`` with its own termination condition. That condition is evaluated
by the inner planner once per iteration; besides forwarding the benchmark's condition it
watches ``pdef.getSolutionCount()``, so the moment an exact solution (or a better one)
appears is stamped to within one planner iteration. It also captures the collision
counters and the path right at the end of ``solve`` (before OMPL's own post-run checks
and simplification touch the checker), and turns any exception escaping the inner
planner into a CRASH status, so one bad run never aborts a benchmark.

The cost is one Python call per inner iteration (measured by ``uavbench bench-perf``).
"""

from __future__ import annotations

import math
import time
import traceback
from dataclasses import dataclass, field
from typing import Any

from ompl import base as ob

from ..planners import HasLastError, HasParamsRecord, HasProgress, HasStats, registry

__all__ = ["STOP_REASONS", "FailedPlanner", "InstrumentedPlanner", "RunRecord", "parse_settings"]

#: What ended a run (the ``stopped_by`` column): the collision-check budget, OMPL's time
#: (or memory) limit, the planner itself returning with an exact solution (first-solution
#: planners), the planner returning without one before any limit (e.g. an invalid start),
#: or an exception (the run is a CRASH).
STOP_REASONS = ("budget", "time", "first_solution", "returned", "crash")


@dataclass
class RunRecord:
    """What one run measured (filled by :class:`InstrumentedPlanner` and the harness)."""

    solve_time: float = math.nan
    status: str = ""
    state_checks: int = 0
    segment_checks: int = 0
    #: (time since solve start s, best cost) at each exact-solution improvement
    events: list[tuple[float, float]] = field(default_factory=list)
    #: cumulative collision checks (state + segment) at each entry of ``events``
    event_checks: list[int] = field(default_factory=list)
    #: (time since solve start s, cumulative checks) sampled about every ``sample_s``
    effort: list[tuple[float, int]] = field(default_factory=list)
    #: one of :data:`STOP_REASONS`
    stopped_by: str = ""
    #: the collision-check budget the run had (None: time-limited only)
    budget_checks: int | None = None
    first_solution_time: float = math.nan
    first_solution_length: float = math.nan
    points: list[tuple[float, ...]] = field(default_factory=list)
    exact: bool = False
    error: str | None = None
    planner_stats: dict[str, Any] = field(default_factory=dict)
    planner_progress: list[tuple[float, float]] = field(default_factory=list)

    @property
    def checks(self) -> int:
        """State + segment checks of the run (the effort a budget counts)."""
        return self.state_checks + self.segment_checks

    def improve(self, now: float, cost: float, length: float, checks: int = 0) -> None:
        """Record an exact solution at ``now`` (after ``checks`` checks) if it is better."""
        if self.events and not cost < self.events[-1][1]:
            return
        self.events.append((now, cost))
        self.event_checks.append(int(checks))
        if math.isnan(self.first_solution_time):
            self.first_solution_time = now
            self.first_solution_length = length


def _points(path: ob.Path, dim: int) -> list[tuple[float, ...]]:
    # a ProblemDefinition's solution is a base Path; geometric ones expose getStates
    states = path.getStates()
    if dim == 3:
        return [(s[0], s[1], s[2]) for s in states]
    return [tuple(s[i] for i in range(dim)) for s in states]


def _last_line(text: str) -> str:
    """The last line of a traceback: ``ExceptionType: message``."""
    lines = text.strip().splitlines()
    return lines[-1] if lines else "unknown error"


def parse_settings(text: str) -> dict[str, str]:
    """Parse ``Planner.printSettings()`` ("Declared parameters ...:\\nname = value")."""
    out: dict[str, str] = {}
    for line in text.splitlines():
        name, sep, value = line.partition(" = ")
        if sep and name.strip() and " " not in name.strip():
            out[name.strip()] = value.strip()
    return out


class _Watch:
    """One run's termination condition: the limits, and every improvement time-stamped.

    The condition is a closure over locals (evaluated once per planner iteration, so it
    avoids attribute lookups: measured by ``uavbench bench-perf``). It stops the run at the
    collision-check budget (checked first) or at OMPL's own condition (time), samples the
    cumulative checks about every ``sample_s``, and records each better exact solution:
    from ``best_cost()`` for planners that show it at once (RRT* family, BIT*), else from
    the problem definition's solution count.
    """

    def __init__(self, ptc, rec: RunRecord, pdef, checker, best_cost, budget: int | None):
        self.ptc, self.rec, self.pdef, self.checker = ptc, rec, pdef, checker
        self.best_cost = best_cost
        # a budget of None never binds: compare against a count no run reaches
        self.budget = budget if budget is not None else 1 << 62
        opt = pdef.getOptimizationObjective()
        self.opt = opt
        self.is_length = opt is None or "PathLength" in type(opt).__name__
        self.seen = pdef.getSolutionCount()
        self.stopped = ""
        self.t0 = 0.0

    def checks(self) -> int:
        return self.checker.state_checks + self.checker.segment_checks

    def note_solution(self, now: float) -> None:
        """Record the problem definition's best solution if it is exact and better."""
        pdef = self.pdef
        if not pdef.hasExactSolution():
            return
        path = pdef.getSolutionPath()
        opt = self.opt
        cost = float(path.cost(opt).value()) if opt is not None else float(path.length())
        self.rec.improve(now, cost, float(path.length()), self.checks())

    def note_cost(self, now: float) -> None:
        c = self.best_cost().value()
        if c < math.inf:
            self.rec.improve(now, c, c if self.is_length else math.nan, self.checks())

    def condition(self, sample_s: float):
        """The inner planner's termination condition (a Python callable)."""
        ptc, rec, pdef, checker = self.ptc, self.rec, self.pdef, self.checker
        budget, clock = self.budget, time.perf_counter
        next_sample = [sample_s]

        def limits(now: float) -> bool:
            n = checker.state_checks + checker.segment_checks
            if n >= budget:
                self.stopped = self.stopped or "budget"
                return True
            if ptc():
                self.stopped = self.stopped or "time"
                return True
            if now >= next_sample[0]:
                rec.effort.append((now, n))
                next_sample[0] = now + sample_s
            return False

        def terminate() -> bool:
            now = clock() - self.t0
            if limits(now):
                return True
            n = pdef.getSolutionCount()
            if n != self.seen:
                self.seen = n
                self.note_solution(now)
            return False

        def terminate_cost() -> bool:
            # RRT*-family planners add their solution to pdef only when solve ends;
            # their bestCost() shows the first (and each better) solution at once
            now = clock() - self.t0
            if limits(now):
                return True
            self.note_cost(now)
            return False

        return terminate_cost if self.best_cost is not None else terminate

    def start(self) -> None:
        self.t0 = time.perf_counter()

    def finish(self) -> None:
        """After ``solve``: the run's time and effort, and a solution added as it returned."""
        rec = self.rec
        rec.solve_time = time.perf_counter() - self.t0
        rec.state_checks = self.checker.state_checks
        rec.segment_checks = self.checker.segment_checks
        rec.effort.append((rec.solve_time, rec.checks))
        if self.best_cost is not None:
            if self.pdef.hasExactSolution():
                self.note_cost(rec.solve_time)
        elif self.pdef.getSolutionCount() != self.seen:
            self.note_solution(rec.solve_time)


class FailedPlanner(ob.Planner):
    """Stands in for a planner that could not be constructed: every run is a CRASH
    carrying ``error``, so the benchmark records it and goes on with the others."""

    def __init__(self, si: ob.SpaceInformation, name: str, error: str) -> None:
        super().__init__(si, name)
        self.last_error = error

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        return ob.PlannerStatus(ob.PlannerStatus.CRASH)


class InstrumentedPlanner(ob.Planner):
    """Wrap ``inner`` (same name) to time-stamp solutions and capture per-run effort.

    Parameters
    ----------
    si : ob.SpaceInformation
    inner : ob.Planner
        Any planner on the same ``si`` (C++ built-in or Python subclass).
    checker : object with ``reset_counters()`` and ``counters()``
        The collision checker behind ``si`` (counts every check of every planner).
    dim : int
        State dimension (for copying the path out).
    """

    def __init__(
        self,
        si: ob.SpaceInformation,
        inner: ob.Planner,
        checker,
        dim: int,
        *,
        budget_checks: int | None = None,
        effort_sample_s: float = 0.05,
    ) -> None:
        super().__init__(si, inner.getName())
        if budget_checks is not None and not (isinstance(budget_checks, int) and budget_checks > 0):
            raise ValueError(f"budget_checks: must be a positive integer, got {budget_checks!r}")
        self.inner = inner
        self.checker = checker
        self.dim = dim
        self.budget_checks = budget_checks
        self.effort_sample_s = float(effort_sample_s)
        self.record = RunRecord()
        # the registry decides by which class defines solve(); a Python planner's own
        # statistics and progress are read only where it offers them
        self.is_python = registry.language_of(inner) == "Python"

    # OMPL's contract -------------------------------------------------------------
    def setup(self) -> None:
        super().setup()
        pdef = self.getProblemDefinition()
        opt = pdef.getOptimizationObjective() if pdef is not None else None
        # AORRTC overwrites the objective's cost threshold with its solution cost; every
        # run must start from the problem's own threshold
        self._threshold = opt.getCostThreshold() if opt is not None else None
        self.inner.setProblemDefinition(pdef)
        self._setup_inner()

    def _setup_inner(self) -> None:
        # an exception escaping into C++ would abort the whole benchmark: keep it, and
        # report every run of this planner as a CRASH with its message
        self._setup_error: str | None = None
        try:
            self.inner.setup()
        except Exception:
            self._setup_error = "setup: " + _last_line(traceback.format_exc(limit=3))

    def clear(self) -> None:
        super().clear()
        pdef = self.getProblemDefinition()
        threshold = getattr(self, "_threshold", None)
        if pdef is not None and threshold is not None:
            pdef.getOptimizationObjective().setCostThreshold(threshold)
        try:
            self.inner.clear()
        except Exception:
            self._setup_error = "clear: " + _last_line(traceback.format_exc(limit=3))
            return
        # Set up again after clearing: OMPL 2.0.1's AORRTC keeps its old cost bound through
        # clear() and only resets it in setup() (measured: every run after the first then
        # times out). setup() after clear() is harmless for every other planner.
        if self.getProblemDefinition() is not None:
            self._setup_inner()
        self.record = RunRecord()

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        rec = RunRecord(budget_checks=self.budget_checks)
        self.record = rec
        if getattr(self, "_setup_error", None):
            rec.error, rec.status, rec.stopped_by = self._setup_error, "Crash", "crash"
            rec.solve_time = 0.0
            return ob.PlannerStatus(ob.PlannerStatus.CRASH)
        try:
            return self._solve(ptc, rec)
        except Exception:
            rec.error = _last_line(traceback.format_exc(limit=3))
            rec.status = "Crash"
            rec.stopped_by = "crash"
            return ob.PlannerStatus(ob.PlannerStatus.CRASH)

    def _solve(self, ptc: ob.PlannerTerminationCondition, rec: RunRecord) -> ob.PlannerStatus:
        pdef = self.getProblemDefinition()
        best_cost = getattr(self.inner, "bestCost", None) if not self.is_python else None
        if best_cost is not None and math.isfinite(best_cost().value()):
            # a stale bound kept through clear() (AORRTC does this): watch pdef instead
            best_cost = None
        watch = _Watch(ptc, rec, pdef, self.checker, best_cost, self.budget_checks)
        inner_ptc = ob.PlannerTerminationCondition(watch.condition(self.effort_sample_s))
        self.checker.reset_counters()
        watch.start()
        try:
            status = self.inner.solve(inner_ptc)
        except Exception:  # a planner must never abort the benchmark
            rec.error = _last_line(traceback.format_exc(limit=3))
            status = ob.PlannerStatus(ob.PlannerStatus.CRASH)
        watch.finish()
        if pdef.hasSolution():
            rec.points = _points(pdef.getSolutionPath(), self.dim)
            rec.exact = bool(pdef.hasExactSolution())
        return self._outcome(rec, status, watch.stopped)

    def _outcome(self, rec: RunRecord, status: Any, stopped: str) -> ob.PlannerStatus:
        """The run's status, its error text and what stopped it (``rec`` completed)."""
        if not isinstance(status, ob.PlannerStatus):
            rec.error = rec.error or f"solve returned {type(status).__name__}"
            status = ob.PlannerStatus(ob.PlannerStatus.CRASH)
        err = self.inner.last_error if isinstance(self.inner, HasLastError) else None
        if err and not rec.error:
            rec.error = str(err)
        if rec.error is None and status == ob.PlannerStatus.CRASH:
            rec.error = f"{self.inner.getName()} returned CRASH without saying why"
        rec.status = str(status)
        if rec.error is not None:
            rec.stopped_by = "crash"
        elif stopped:
            rec.stopped_by = stopped
        else:
            rec.stopped_by = "first_solution" if rec.exact else "returned"
        return status

    # Harness helpers ----------------------------------------------------------------
    def collect(self) -> None:
        """After a run: read the inner planner's own statistics (Python planners)."""
        if not self.is_python:
            return
        rec = self.record
        if isinstance(self.inner, HasStats):
            try:
                rec.planner_stats = dict(self.inner.stats())
            except Exception as exc:
                rec.planner_stats = {}
                rec.error = rec.error or f"stats() failed: {exc!r}"
        if isinstance(self.inner, HasProgress):
            try:
                rec.planner_progress = [(float(t), float(c)) for t, c in self.inner.progress()]
            except Exception:
                rec.planner_progress = []

    def graph_size(self) -> tuple[int, int]:
        """(states, motions) of the inner planner's graph for the last run."""
        if self.is_python:
            s = self.record.planner_stats
            return int(s.get("graph_states", 0) or 0), int(s.get("graph_motions", 0) or 0)
        data = ob.PlannerData(self.getSpaceInformation())
        self.inner.getPlannerData(data)
        return int(data.numVertices()), int(data.numEdges())

    def settings(self) -> dict[str, str]:
        """The inner planner's parameters, for ``plannerConfigs.settings``."""
        if isinstance(self.inner, HasParamsRecord):
            try:
                return {str(k): str(v) for k, v in self.inner.params_record().items()}
            except Exception:
                return {}
        try:
            return parse_settings(self.inner.printSettings())
        except Exception:
            return {}
