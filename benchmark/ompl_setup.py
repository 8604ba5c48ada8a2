"""OMPL problem setup from a :class:`~uavbench.benchmark.world.CylinderWorld`.

Builds a ``RealVectorStateSpace`` (2-D or 3-D) with the world's bounds, a
``SpaceInformation`` whose state validity checker and motion validator are the exact
checker (Python subclasses of ``ob.StateValidityChecker`` / ``ob.MotionValidator``),
a path-length objective, and start and goal (``GoalState`` with a tolerance) in a
``SimpleSetup``. OMPL's default discretised motion check (1 % of the extent, 1.45 m
here) is far too coarse for a 0.75 m inflation, so every motion is checked exactly.

Lifetime rules of the nanobind bindings (docs/ompl-bindings.md): the Python validity
checker and motion validator must not hold a reference to the ``SpaceInformation``
(that cycle through C++ leaks at exit), and OMPL objects live in :class:`Problem`
instances, never in module globals.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from .collision import ExactChecker, FCLChecker, make_checker
from .world import DEFAULT_GOAL_TOLERANCE_M, CylinderWorld, check_goal_tolerance

__all__ = [
    "DEFAULT_GOAL_TOLERANCE_M",
    "ExactMotionValidator",
    "ExactValidityChecker",
    "Problem",
    "build_problem",
    "path_points",
    "quiet_ompl",
]


def quiet_ompl(level: str = "warn") -> None:
    """Set OMPL's console log level (``debug``, ``info``, ``warn``, ``error``, ``none``)."""
    levels = {
        "debug": ou.LOG_DEBUG,
        "info": ou.LOG_INFO,
        "warn": ou.LOG_WARN,
        "error": ou.LOG_ERROR,
        "none": ou.LOG_NONE,
    }
    ou.setLogLevel(levels[level])


class ExactValidityChecker(ob.StateValidityChecker):
    """OMPL state validity checker delegating to a uavbench collision checker.

    ``clearance(state)`` is the exact distance to the nearest inflated obstacle surface,
    which planners such as P-RRT* read through ``si.getStateValidityChecker()``.
    """

    def __init__(self, si: ob.SpaceInformation, checker: ExactChecker | FCLChecker) -> None:
        super().__init__(si)
        self.checker = checker
        # an instance attribute found by the trampoline: one Python call per check
        self.isValid = checker.is_valid

    def clearance(self, state: ob.State) -> float:
        return float(self.checker.clearance(state))


class ExactMotionValidator(ob.MotionValidator):
    """Exact straight-segment check (closest approach to each candidate cylinder).

    Counts in the checker (``segment_checks``); OMPL's own motion counters stay at zero.
    """

    def __init__(self, si: ob.SpaceInformation, checker: ExactChecker | FCLChecker) -> None:
        super().__init__(si)
        self.checker = checker
        self.checkMotion = checker.segment_valid


@dataclass
class Problem:
    """An OMPL planning problem built from a world, with its collision checker.

    Attributes
    ----------
    world : CylinderWorld
    checker : ExactChecker or FCLChecker
        The checker behind OMPL's validity checker and motion validator; its counters
        count every check any planner makes.
    ss : ompl.geometric.SimpleSetup
    goal_tolerance : float
        Metres.
    """

    world: CylinderWorld
    checker: ExactChecker | FCLChecker
    ss: og.SimpleSetup
    goal_tolerance: float

    @property
    def si(self) -> ob.SpaceInformation:
        return self.ss.getSpaceInformation()

    @property
    def space(self) -> ob.StateSpace:
        return self.ss.getStateSpace()

    def state(self, coords: Sequence[float]) -> ob.State:
        """A new OMPL state with the given coordinates (owned by Python)."""
        s = self.si.allocState()
        for i, v in enumerate(coords):
            s[i] = float(v)
        return s

    def close(self) -> None:
        """Drop OMPL references (call before interpreter exit to avoid nanobind noise)."""
        self.ss.clear()


def _space_for(world: CylinderWorld) -> ob.RealVectorStateSpace:
    space = ob.RealVectorStateSpace(world.dim)
    bounds = ob.RealVectorBounds(world.dim)
    for i, (lo, hi) in enumerate(zip(world.low, world.high, strict=True)):
        bounds.setLow(i, float(lo))
        bounds.setHigh(i, float(hi))
    space.setBounds(bounds)
    return space


def build_problem(
    world: CylinderWorld,
    *,
    checker: str | ExactChecker | FCLChecker = "exact",
    goal_tolerance: float = DEFAULT_GOAL_TOLERANCE_M,
) -> Problem:
    """Build the OMPL ``SimpleSetup`` for ``world``.

    Parameters
    ----------
    world : CylinderWorld
    checker : {"exact", "fcl"} or checker instance
        Collision checker strategy (``exact`` is the fast analytic one).
    goal_tolerance : float
        Goal region radius, metres: > 0 and below the start-goal distance (a path is an
        exact solution when it ends within this distance of the goal).
    """
    goal_tolerance = check_goal_tolerance(world, goal_tolerance)
    chk = make_checker(world, checker) if isinstance(checker, str) else checker
    space = _space_for(world)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    si.setStateValidityChecker(ExactValidityChecker(si, chk))
    si.setMotionValidator(ExactMotionValidator(si, chk))
    si.setup()
    start = si.allocState()
    goal = si.allocState()
    for i in range(world.dim):
        start[i] = float(world.start[i])
        goal[i] = float(world.goal[i])
    ss.setStartAndGoalStates(start, goal, float(goal_tolerance))
    ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    return Problem(world=world, checker=chk, ss=ss, goal_tolerance=float(goal_tolerance))


def path_points(path: og.PathGeometric, dim: int) -> list[tuple[float, ...]]:
    """Coordinates of a geometric path's states (copied out of OMPL)."""
    if dim == 3:
        return [(s[0], s[1], s[2]) for s in path.getStates()]
    return [(s[0], s[1]) for s in path.getStates()]
