"""Plan once: world -> OMPL problem -> registered planner -> verified path.

This wires the rooms together for ``uavbench plan`` and the end-to-end pipeline; the
benchmark harness runs planners through ``ompl.tools.Benchmark`` instead.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Any

from ompl import geometric as og
from ompl import util as ou

from .benchmark.collision import ExactChecker
from .benchmark.instrument import InstrumentedPlanner
from .benchmark.ompl_setup import DEFAULT_GOAL_TOLERANCE_M, build_problem, path_points, quiet_ompl
from .benchmark.world import CylinderWorld
from .planners import HasParams, HasStats, registry

__all__ = ["PlanResult", "plan_once", "seed_ompl"]

_SEEDED: list[int] = []


def seed_ompl(seed: int) -> None:
    """Seed OMPL's global RNG (only effective before any space or sampler exists).

    OMPL accepts one seed per process; asking again for another is an error here rather
    than OMPL's silent "no effect".
    """
    if _SEEDED:
        if _SEEDED[0] != seed:
            raise RuntimeError(
                f"OMPL's RNG was already seeded with {_SEEDED[0]} in this process; "
                "use one process per seed"
            )
        return
    ou.RNG.setSeed(int(seed) if seed > 0 else 1 << 30)  # OMPL ignores seed 0
    _SEEDED.append(seed)


@dataclass
class PlanResult:
    """What ``uavbench plan`` writes (see the README for each field)."""

    planner: str
    language: str
    solved: bool
    status: str
    waypoints: list[list[float]]
    length_m: float | None
    planning_time_s: float
    state_checks: int
    segment_checks: int
    stopped_by: str
    budget_checks: int | None
    first_solution_time_s: float | None
    world: str
    world_name: str
    dim: int
    straight_line_m: float
    time_limit_s: float
    planner_seed: int | None
    goal_tolerance_m: float
    exactly_valid: bool
    min_clearance_m: float | None
    goal_appended: bool
    params: dict[str, Any] = field(default_factory=dict)
    planner_stats: dict[str, Any] = field(default_factory=dict)
    error: str | None = None

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["length_over_straight"] = (
            self.length_m / self.straight_line_m
            if self.length_m is not None and self.straight_line_m > 0
            else None
        )
        return d


def _polyline_length(points: list[tuple[float, ...]]) -> float:
    return sum(math.dist(a, b) for a, b in zip(points[:-1], points[1:], strict=True))


def _setting(entry, world, time_s, planner_seed, goal_tolerance, world_label, budget_checks):
    """The fields of a result that describe what was asked, whatever the planner did."""
    return dict(
        planner=entry.name,
        language=entry.language,
        budget_checks=budget_checks,
        world=world_label or world.name,
        world_name=world.name,
        dim=world.dim,
        straight_line_m=world.straight_line_m,
        time_limit_s=float(time_s),
        planner_seed=planner_seed,
        goal_tolerance_m=goal_tolerance,
    )


def _crashed(setting: dict[str, Any], error: str) -> PlanResult:
    """The result of a planner that raised before it could run."""
    return PlanResult(
        **setting,
        solved=False,
        status="Crash",
        waypoints=[],
        length_m=None,
        planning_time_s=0.0,
        state_checks=0,
        segment_checks=0,
        stopped_by="crash",
        first_solution_time_s=None,
        exactly_valid=False,
        min_clearance_m=None,
        goal_appended=False,
        error=error,
    )


def plan_once(
    world: CylinderWorld,
    planner_name: str,
    time_s: float,
    *,
    planner_seed: int | None = None,
    params: dict[str, Any] | None = None,
    goal_tolerance: float = DEFAULT_GOAL_TOLERANCE_M,
    world_label: str | None = None,
    keep_planner: bool = False,
    budget_checks: int | None = None,
):
    """Plan once and verify the result exactly.

    If the planner ends within the goal tolerance but not on the goal, the goal itself
    is appended when that last segment is collision-free (``goal_appended``), so that
    waypoints always run from start to goal. The written path is re-verified with a
    fresh exact checker whose counts are not part of the planner's effort.

    Returns
    -------
    PlanResult, or (PlanResult, planner, problem) with ``keep_planner`` (for plotting;
    call ``problem.close()`` when done).
    """
    quiet_ompl("error")
    entry = registry.resolve(planner_name)  # raises UnknownPlannerError before any work
    if planner_seed is not None:
        seed_ompl(planner_seed)
    setting = _setting(
        entry, world, time_s, planner_seed, goal_tolerance, world_label, budget_checks
    )
    problem = build_problem(world, goal_tolerance=goal_tolerance)
    try:
        planner = entry.allocate(problem.si)
    except Exception as exc:  # the planner itself failed: a result, not bad input
        problem.close()
        crashed = _crashed(setting, f"allocate: {type(exc).__name__}: {exc}")
        return (crashed, None, None) if keep_planner else crashed
    applied: dict[str, Any] = {}
    if planner_seed is not None and isinstance(planner, HasParams):
        planner.set_param("seed", planner_seed)
        applied["seed"] = planner_seed
    if params:
        applied.update(registry.apply_params(planner, params))  # ValueError: bad input
    wrapped = InstrumentedPlanner(
        problem.si, planner, problem.checker, world.dim, budget_checks=budget_checks
    )
    problem.ss.setPlanner(wrapped)
    problem.ss.setup()
    t0 = time.perf_counter()
    status = problem.ss.solve(float(time_s))
    wall = time.perf_counter() - t0
    rec = wrapped.record
    solved = bool(problem.ss.haveExactSolutionPath())
    points: list[tuple[float, ...]] = []
    if problem.ss.haveSolutionPath():
        points = path_points(og.PathGeometric(problem.ss.getSolutionPath()), world.dim)
    verifier = ExactChecker(world)
    appended = False
    if solved and points and math.dist(points[-1], world.goal) > 1e-9:
        if verifier.segment_valid(points[-1], world.goal):
            points.append(tuple(world.goal))
            appended = True
    valid = bool(points) and verifier.path_valid(points)
    error = None
    if solved and not valid:
        error = "planner returned a path that fails the exact collision check"
        solved = False
    stats = {}
    if isinstance(planner, HasStats):
        try:
            stats = dict(planner.stats())
        except Exception as exc:  # a user's planner must not spoil the result
            stats = {"stats_error": repr(exc)}
    result = PlanResult(
        **setting,
        solved=solved,
        status=str(status),
        waypoints=[list(map(float, p)) for p in points],
        length_m=_polyline_length(points) if points else None,
        planning_time_s=wall,
        state_checks=rec.state_checks,
        segment_checks=rec.segment_checks,
        stopped_by=rec.stopped_by,
        first_solution_time_s=(
            rec.first_solution_time if math.isfinite(rec.first_solution_time) else None
        ),
        exactly_valid=valid,
        min_clearance_m=verifier.path_clearance(points) if points else None,
        goal_appended=appended,
        params=applied,
        planner_stats=stats,
        error=error or rec.error,
    )
    if keep_planner:
        return result, planner, problem
    problem.close()
    return result
