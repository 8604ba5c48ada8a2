"""Planners: a registry of OMPL built-ins and our Python ``ompl.base.Planner`` subclasses.

Everything here talks to the problem only through OMPL's interfaces, so each planner can
be dropped into any OMPL problem. Import a planner by name with :func:`allocate`.
"""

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
    "PlannerEntry",
    "UnknownPlannerError",
    "allocate",
    "apply_params",
    "known_planners",
    "register",
    "register_suffix",
    "resolve",
]
