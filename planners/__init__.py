"""Planners: a registry of OMPL built-ins and our Python ``ompl.base.Planner`` subclasses.

Everything here talks to the problem only through OMPL's interfaces, so each planner can
be dropped into any OMPL problem. Allocate a planner by name with :func:`allocate`; the
contract our Python planners keep is in ``docs/planners.md`` and :mod:`.base`, whose
protocols (:class:`HasStats`, :class:`HasProgress`, ...) name the optional methods a
harness may use on any planner.

Importing this package registers our planners (each module registers itself):
``PRRTstar``, ``BDIPRRTstar``, ``BiTRRT``, ``BiTRRTclearance`` and the modifier
``X+greedy`` for any resolvable ``X``.
"""

from . import bdiprrtstar, bitrrt, greedy, prrtstar  # noqa: F401  (they register themselves)
from .base import (
    SEED_MAX,
    STAT_KEYS,
    TIME_STAT_KEYS,
    HasLastError,
    HasParams,
    HasParamsRecord,
    HasProgress,
    HasRawPoints,
    HasSolutionPoints,
    HasStats,
    HasTrees,
    Param,
    PythonPlanner,
    params_table,
)
from .bdiprrtstar import BDIPRRTstar
from .bitrrt import BiTRRT, TransitionTest
from .greedy import GreedyPlanner, greedy_shortcut, planner_data_trees
from .prrtstar import PRRTstar
from .registry import (
    BUILTIN_PLANNERS,
    PlannerEntry,
    UnknownPlannerError,
    allocate,
    apply_params,
    known_planners,
    register,
    register_suffix,
    resolve,
)

__all__ = [
    "BUILTIN_PLANNERS",
    "SEED_MAX",
    "STAT_KEYS",
    "TIME_STAT_KEYS",
    "BDIPRRTstar",
    "BiTRRT",
    "GreedyPlanner",
    "HasLastError",
    "HasParams",
    "HasParamsRecord",
    "HasProgress",
    "HasRawPoints",
    "HasSolutionPoints",
    "HasStats",
    "HasTrees",
    "PRRTstar",
    "Param",
    "PlannerEntry",
    "PythonPlanner",
    "TransitionTest",
    "UnknownPlannerError",
    "allocate",
    "apply_params",
    "greedy_shortcut",
    "known_planners",
    "params_table",
    "planner_data_trees",
    "register",
    "register_suffix",
    "resolve",
]
