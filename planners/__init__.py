"""Planners: a registry of OMPL built-ins and our Python ``ompl.base.Planner`` subclasses.

Everything here talks to the problem only through OMPL's interfaces, so each planner can
be dropped into any OMPL problem. Allocate a planner by name with :func:`allocate`; the
contract our Python planners keep is in ``planners/README.md`` and :mod:`.base`.

Importing this package registers our planners (each module registers itself):
``PRRTstar``, ``BDIPRRTstar``, ``BiTRRT``, ``BiTRRTclearance`` and the modifier
``X+greedy`` for any resolvable ``X``.
"""

from . import bdiprrtstar, bitrrt, greedy, prrtstar  # noqa: F401  (they register themselves)
from .base import STAT_KEYS, Param, PythonPlanner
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
    "STAT_KEYS",
    "BDIPRRTstar",
    "BiTRRT",
    "GreedyPlanner",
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
    "planner_data_trees",
    "register",
    "register_suffix",
    "resolve",
]
