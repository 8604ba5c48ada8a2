"""One registry mapping planner names to allocators.

Names:

- OMPL's C++ built-ins, under exactly these names: ``RRTstar``, ``InformedRRTstar``,
  ``RRTConnect``, ``AORRTC``, ``BITstar``, ``SORRTstar``.
- Our Python planners register themselves here from their own modules.
- ``module.path:ClassName`` allocates a user's own ``ompl.base.Planner`` subclass (it is
  constructed as ``ClassName(si)``), so a planner plugs in without editing any list.
- Modifiers registered with :func:`register_suffix` (for example ``X+greedy``) wrap any
  resolvable name.

Parameters (``--param name=value``) are applied by :func:`apply_params`: for planners
declaring parameters (``PARAMS`` and ``set_param``) through their declaration; for C++
built-ins through OMPL's setters (``range`` → ``setRange``, ``goal_bias`` →
``setGoalBias``).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from ompl import base as ob
from ompl import geometric as og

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

#: OMPL C++ planners offered by name (the wheel binds these; BiTRRT is not bound).
BUILTIN_PLANNERS = ("RRTstar", "InformedRRTstar", "RRTConnect", "AORRTC", "BITstar", "SORRTstar")

Allocator = Callable[[ob.SpaceInformation], ob.Planner]


class UnknownPlannerError(ValueError):
    """A planner name that the registry cannot resolve."""


@dataclass(frozen=True)
class PlannerEntry:
    """A resolvable planner.

    Attributes
    ----------
    name : str
        The name as written (also the planner's name in benchmark logs).
    allocate : callable
        ``allocate(si) -> ob.Planner``; the returned planner carries ``name``.
    language : str
        ``"C++"`` for OMPL built-ins, ``"Python"`` for planners written in Python
        (reports state which code ran where).
    description : str
    """

    name: str
    allocate: Allocator
    language: str
    description: str = ""


_REGISTRY: dict[str, PlannerEntry] = {}
#: suffix -> function(base_entry) -> PlannerEntry
_SUFFIXES: dict[str, Callable[[PlannerEntry], PlannerEntry]] = {}


def register(
    name: str, allocate: Allocator, *, language: str = "Python", description: str = ""
) -> None:
    """Register ``name``. Re-registering the same name replaces it."""
    if not name or ":" in name or "+" in name:
        raise ValueError(f"planner name {name!r}: must be non-empty without ':' or '+'")
    _REGISTRY[name] = PlannerEntry(name, allocate, language, description)


def register_suffix(suffix: str, wrap: Callable[[PlannerEntry], PlannerEntry]) -> None:
    """Register a modifier ``X+suffix`` applicable to any resolvable planner ``X``."""
    _SUFFIXES[suffix] = wrap


def _builtin(cls_name: str) -> Allocator:
    cls = getattr(og, cls_name)

    def allocate(si: ob.SpaceInformation) -> ob.Planner:
        planner = cls(si)
        planner.setName(cls_name)
        return planner

    return allocate


for _n in BUILTIN_PLANNERS:
    register(_n, _builtin(_n), language="C++", description=f"OMPL's built-in {_n} (C++)")


def _load_plugins() -> None:
    """Import our own planner modules so they register themselves (idempotent)."""
    importlib.import_module("uavbench.planners")


def known_planners() -> list[str]:
    """Registered names, plus the available suffixes as ``X+suffix`` hints."""
    _load_plugins()
    return sorted(_REGISTRY)


def _from_import_path(spec: str) -> PlannerEntry:
    module_name, _, attr = spec.partition(":")
    if not module_name or not attr:
        raise UnknownPlannerError(f"planner {spec!r}: expected module.path:ClassName")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise UnknownPlannerError(
            f"planner {spec!r}: cannot import {module_name!r}: {exc}"
        ) from None
    obj = module
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise UnknownPlannerError(
                f"planner {spec!r}: module {module_name!r} has no attribute {attr!r}"
            ) from None
    if not (isinstance(obj, type) and issubclass(obj, ob.Planner)):
        raise UnknownPlannerError(f"planner {spec!r}: {attr} is not an ompl.base.Planner subclass")

    def allocate(si: ob.SpaceInformation) -> ob.Planner:
        planner = obj(si)
        planner.setName(spec)
        return planner

    return PlannerEntry(spec, allocate, "Python", f"user planner {spec}")


def resolve(name: str) -> PlannerEntry:
    """The entry for ``name`` (registered, ``module:Class``, or ``X+suffix``)."""
    _load_plugins()
    name = name.strip()
    if "+" in name:
        base, _, suffix = name.rpartition("+")
        if suffix not in _SUFFIXES:
            raise UnknownPlannerError(
                f"planner {name!r}: unknown modifier '+{suffix}' "
                f"(known: {', '.join('+' + s for s in sorted(_SUFFIXES)) or 'none'})"
            )
        entry = _SUFFIXES[suffix](resolve(base))
        if entry.name != name:
            entry = PlannerEntry(name, entry.allocate, entry.language, entry.description)
        return entry
    if ":" in name:
        return _from_import_path(name)
    try:
        return _REGISTRY[name]
    except KeyError:
        hint = ", ".join(known_planners())
        mods = ", ".join("X+" + s for s in sorted(_SUFFIXES))
        raise UnknownPlannerError(
            f"planner {name!r}: unknown (known: {hint}{'; modifiers: ' + mods if mods else ''};"
            " or module.path:ClassName)"
        ) from None


def _setter_name(param: str) -> str:
    return "set" + "".join(part[:1].upper() + part[1:] for part in param.split("_"))


def _parse_value(raw: Any) -> Any:
    if not isinstance(raw, str):
        return raw
    low = raw.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    for conv in (int, float):
        try:
            return conv(raw)
        except ValueError:
            pass
    return raw


def apply_params(planner: ob.Planner, params: Mapping[str, Any]) -> dict[str, Any]:
    """Apply ``params`` to ``planner``; return what was applied (for the benchmark log).

    Planners that declare parameters implement ``set_param(name, value)`` (validated
    against their declaration); C++ built-ins are set through OMPL's ``setX`` methods.
    Unknown parameters raise ``ValueError`` naming them.
    """
    applied: dict[str, Any] = {}
    for key, raw in params.items():
        if hasattr(planner, "set_param"):
            planner.set_param(key, raw)
            applied[key] = raw
            continue
        setter = getattr(planner, _setter_name(key), None)
        if setter is None:
            raise ValueError(
                f"param {key!r}: planner {planner.getName()} has no parameter {key!r}"
                f" (no method {_setter_name(key)})"
            )
        value = _parse_value(raw)
        try:
            setter(value)
        except TypeError as exc:
            raise ValueError(f"param {key!r}: bad value {raw!r} ({exc})") from None
        applied[key] = value
    return applied


def allocate(
    name: str, si: ob.SpaceInformation, params: Mapping[str, Any] | None = None
) -> ob.Planner:
    """Allocate planner ``name`` on ``si`` and apply ``params``."""
    planner = resolve(name).allocate(si)
    if params:
        apply_params(planner, params)
    return planner
