"""The parameters of OMPL's C++ built-in planners, as OMPL declares them.

The wheel's ``params()`` and ``getSpecs()`` raise ``TypeError``, so the declarations OMPL
makes in each planner's constructor (``declareParam(name, setter, getter, range)``) are
written down here, read from OMPL's sources at release :data:`OMPL_PARAMS_VERSION` (the
wheel's release): ``RRTstar.cpp``, ``InformedRRTstar.cpp``, ``SORRTstar.cpp``,
``RRTConnect.cpp``, ``AORRTC.cpp`` and ``BITstar.cpp``. The registry checks a value against
its range, sets it through the setter and reads it back through the getter.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

from ompl import base as ob
from ompl import geometric as og

from .base import Param

__all__ = ["BUILTIN_PARAMS", "BUILTIN_SETTINGS", "OMPL_PARAMS_VERSION", "Setting", "settings_of"]

#: The OMPL release whose sources these declarations were read from (the wheel's release).
OMPL_PARAMS_VERSION = "2.0.1"


@dataclass(frozen=True)
class Setting:
    """A parameter of a C++ built-in: its declaration and its OMPL setter and getter."""

    param: Param
    setter: str
    getter: str


#: What each built-in parameter does (OMPL's documentation of the setter, shortened).
_MEANING = {
    "range": "maximum motion length; OMPL's default 0 means 0.2 x the space's maximum extent,"
    " chosen at setup (a value set here must be > 0: OMPL would replace it)",
    "goal_bias": "probability of sampling the goal",
    "rewire_factor": "multiplier of the rewiring radius (or k) over its asymptotic bound",
    "use_k_nearest": "rewire (connect) to the k nearest neighbours instead of a ball",
    "delay_collision_checking": "check a candidate parent's edge only once it is the cheapest",
    "tree_pruning": "prune tree states that cannot improve the solution",
    "prune_threshold": "fractional cost improvement that triggers pruning",
    "pruned_measure": "use the measure of the pruned subproblem in the rewiring radius",
    "informed_sampling": "sample directly from the informed subset (the ellipse)",
    "sample_rejection": "reject samples that cannot improve the solution",
    "new_state_rejection": "reject new states that cannot improve the solution",
    "use_admissible_heuristic": "prune and reject with an admissible cost-to-come heuristic",
    "ordered_sampling": "draw samples in batches ordered by their heuristic cost",
    "ordering_batch_size": "batch size of ordered sampling",
    "focus_search": "informed sampling, pruning and new-state rejection together",
    "number_sampling_attempts": "attempts at drawing a sample under rejection or informed sampling",
    "intermediate_states": "add the intermediate states of each extension to the trees",
    "samples_per_batch": "samples added per batch",
    "use_graph_pruning": "prune the graph when the solution improves",
    "prune_threshold_as_fractional_cost_change": "fractional cost improvement that triggers"
    " pruning",
    "use_just_in_time_sampling": "generate samples only when needed (unbounded spaces)",
    "drop_unconnected_samples_on_prune": "drop unconnected samples when pruning",
    "stop_on_each_solution_improvement": "return from solve at every improvement",
    "find_approximate_solutions": "track approximate solutions",
}


def _table(*rows: tuple) -> tuple[Setting, ...]:
    """Settings from ``(name, kind, default, low, high, accessor)`` rows; the OMPL setter
    and getter are ``set`` / ``get`` + accessor. ``range`` excludes its low end 0."""
    out = []
    for name, kind, default, low, high, accessor in rows:
        unit = "m" if name == "range" else "1"
        param = Param(
            name,
            kind,
            default,
            low=low,
            high=high,
            unit=unit,
            description=_MEANING[name],
            low_open=name == "range",
        )
        out.append(Setting(param, "set" + accessor, "get" + accessor))
    return tuple(out)


# fmt: off
_RRTSTAR = _table(
    # name                        kind   default low  high     OMPL accessor
    ("range",                     float, 0.0,    0.0, 10000.0, "Range"),
    ("goal_bias",                 float, 0.05,   0.0, 1.0,     "GoalBias"),
    ("rewire_factor",             float, 1.1,    1.0, 2.0,     "RewireFactor"),
    ("use_k_nearest",             bool,  True,   None, None,   "KNearest"),
    ("delay_collision_checking",  bool,  True,   None, None,   "DelayCC"),
    ("tree_pruning",              bool,  False,  None, None,   "TreePruning"),
    ("prune_threshold",           float, 0.05,   0.0, 1.0,     "PruneThreshold"),
    ("pruned_measure",            bool,  False,  None, None,   "PrunedMeasure"),
    ("informed_sampling",         bool,  False,  None, None,   "InformedSampling"),
    ("sample_rejection",          bool,  False,  None, None,   "SampleRejection"),
    ("new_state_rejection",       bool,  False,  None, None,   "NewStateRejection"),
    ("use_admissible_heuristic",  bool,  True,   None, None,   "AdmissibleCostToCome"),
    ("ordered_sampling",          bool,  False,  None, None,   "OrderedSampling"),
    ("ordering_batch_size",       int,   1,      1,   1000000, "BatchSize"),
    ("focus_search",              bool,  False,  None, None,   "FocusSearch"),
    ("number_sampling_attempts",  int,   100,    10,  100000,  "NumSamplingAttempts"),
)
_RRTCONNECT = _table(
    ("range",                     float, 0.0,    0.0, 10000.0, "Range"),
    ("intermediate_states",       bool,  False,  None, None,   "IntermediateStates"),
)
_BITSTAR = _table(
    ("rewire_factor",             float, 1.1,    1.0, 3.0,     "RewireFactor"),
    ("samples_per_batch",         int,   100,    1,   1000000, "SamplesPerBatch"),
    ("use_k_nearest",             bool,  True,   None, None,   "UseKNearest"),
    ("use_graph_pruning",         bool,  True,   None, None,   "Pruning"),
    ("prune_threshold_as_fractional_cost_change",
                                  float, 0.05,   0.0, 1.0,     "PruneThresholdFraction"),
    ("use_just_in_time_sampling", bool,  False,  None, None,   "JustInTimeSampling"),
    ("drop_unconnected_samples_on_prune",
                                  bool,  False,  None, None,   "DropSamplesOnPrune"),
    ("stop_on_each_solution_improvement",
                                  bool,  False,  None, None,   "StopOnSolnImprovement"),
    ("find_approximate_solutions",
                                  bool,  False,  None, None,   "ConsiderApproximateSolutions"),
)
# fmt: on
# InformedRRTstar's constructor removes these parameters: it fixes them itself
_INFORMED_FIXED = {
    "use_admissible_heuristic",
    "informed_sampling",
    "pruned_measure",
    "tree_pruning",
    "sample_rejection",
    "new_state_rejection",
    "focus_search",
}
_INFORMED = tuple(s for s in _RRTSTAR if s.param.name not in _INFORMED_FIXED)


def _with_default(settings: tuple[Setting, ...], **defaults: Any) -> tuple[Setting, ...]:
    return tuple(
        replace(s, param=replace(s.param, default=defaults[s.param.name]))
        if s.param.name in defaults
        else s
        for s in settings
    )


#: The parameters of OMPL's built-ins, as OMPL 2.0.1 declares them (``declareParam`` in
#: each planner's constructor), keeping only those whose setter and getter the wheel
#: binds. Ranges are OMPL's declared ranges, except that ``range`` excludes 0 (OMPL's
#: "choose for me" value). Not offered: BITstar's ``delay_rewiring_to_first_solution``
#: and ``use_strict_queue_ordering`` (their setters only warn that the option no longer
#: has any effect). AORRTC declares no parameter; its bound ``setRange`` is offered.
#: SORRTstar keeps ``ordered_sampling``: its constructor removes a parameter named
#: ``use_ordered_sampling``, which does not exist. The defaults are the getters' values
#: on a fresh planner (tests/test_registry.py checks them against the wheel).
BUILTIN_SETTINGS: dict[str, tuple[Setting, ...]] = {
    "RRTstar": _RRTSTAR,
    "InformedRRTstar": _INFORMED,
    "SORRTstar": _with_default(_INFORMED, ordered_sampling=True, ordering_batch_size=100),
    "RRTConnect": _RRTCONNECT,
    "AORRTC": _RRTCONNECT[:1],
    "BITstar": _BITSTAR,
}


#: Declared parameters of each C++ built-in (see ``BUILTIN_SETTINGS``).
BUILTIN_PARAMS: dict[str, tuple[Param, ...]] = {
    n: tuple(s.param for s in settings) for n, settings in BUILTIN_SETTINGS.items()
}
#: binding class -> settings (looked up along a planner's MRO)
_SETTINGS_BY_CLASS = {getattr(og, n): BUILTIN_SETTINGS[n] for n in BUILTIN_SETTINGS}


def settings_of(planner: ob.Planner) -> tuple[Setting, ...] | None:
    """The declared settings of a C++ built-in (or of a Python subclass of one), or None."""
    for klass in type(planner).__mro__:
        if klass in _SETTINGS_BY_CLASS:
            return _SETTINGS_BY_CLASS[klass]
    return None
