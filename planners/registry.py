"""One registry mapping planner names to allocators, languages, origins and parameters.

A name resolves, in this order, to:

1. ``X+suffix``: a modifier registered with :func:`register_suffix` (``X+greedy``) around
   any resolvable ``X``;
2. ``module.path:ClassName``: a user's ``ompl.base.Planner`` subclass by import path,
   constructed as ``ClassName(si)`` and named ``module.path:ClassName``;
3. a registered name: OMPL's C++ built-ins (``RRTstar``, ``InformedRRTstar``,
   ``RRTConnect``, ``AORRTC``, ``BITstar``, ``SORRTstar``) and our Python planners, which
   register themselves from their own modules;
4. a plug-in: an entry point of the group ``uavbench.planners`` declared by an installed
   distribution (``MyPlanner = "mypkg.mod:MyPlanner"``), an ``ompl.base.Planner``
   subclass constructed as ``MyPlanner(si)`` and named after the entry point.

Plug-ins are discovered only when a name is none of the others, or when every planner is
listed (:func:`all_entries`), so resolving a built-in never reads package metadata. A
plug-in may not take a registered name (it is refused, the built-in keeps it), nor a name
two distributions declare; one that fails to import is reported on one line naming its
distribution, and the other planners are unaffected.

Each :class:`PlannerEntry` knows the planner's language (where its ``solve`` runs), where
it comes from and its declared parameters. Parameters are applied by :func:`apply_params`:
for our planners (``set_param``) through their declaration; for OMPL's C++ built-ins
through their OMPL setters, checked first against the parameter ranges OMPL declares
(:data:`BUILTIN_PARAMS`) and read back through the getter afterwards, so a value is never
silently replaced. ``name`` is never a parameter. :func:`check_params` does the same checks
without allocating a planner. docs/plugins.md holds the user's side of all this.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from typing import Any

from ompl import base as ob
from ompl import geometric as og

from ..core.loader import Plugin, PluginScan, discover, load_object, one_line
from .base import Param
from .ompl_params import BUILTIN_PARAMS, OMPL_PARAMS_VERSION, Setting, settings_of

__all__ = [
    "BUILTIN_PARAMS",
    "BUILTIN_PLANNERS",
    "OMPL_PARAMS_VERSION",
    "PLUGIN_GROUP",
    "SOURCES",
    "PlannerEntry",
    "UnknownPlannerError",
    "all_entries",
    "allocate",
    "apply_params",
    "check_params",
    "describe",
    "describe_modifiers",
    "known_planners",
    "language_of",
    "modifiers",
    "plugin_problems",
    "refresh_plugins",
    "register",
    "register_suffix",
    "resolve",
]

#: OMPL C++ planners offered by name (the wheel binds these; BiTRRT is not bound).
BUILTIN_PLANNERS = ("RRTstar", "InformedRRTstar", "RRTConnect", "AORRTC", "BITstar", "SORRTstar")
#: Entry-point group in which installed distributions declare planners.
PLUGIN_GROUP = "uavbench.planners"

#: Where a planner comes from (``PlannerEntry.source``).
SOURCES = ("ompl", "uavbench", "entry-point", "import-path")

Allocator = Callable[[ob.SpaceInformation], ob.Planner]

#: Characters a planner name may not contain: they separate modifiers (+), import paths
#: (:), variants ([k=v,...]) and planner lists (,).
_NAME_FORBIDDEN = ":+[],= \t\n"


class UnknownPlannerError(ValueError):
    """A planner name that the registry cannot resolve."""


def language_of(obj: Any) -> str:
    """``"C++"`` or ``"Python"``: the language of a planner's ``solve`` (class or instance).

    The class in the planner's MRO that defines ``solve`` decides: a binding class of the
    ompl wheel (module ``ompl._ompl.*``) runs C++, any other class Python. A Python subclass
    of a C++ planner that keeps its ``solve`` therefore counts as C++.
    """
    cls = obj if isinstance(obj, type) else type(obj)
    for klass in cls.__mro__:
        if "solve" in klass.__dict__:
            return "C++" if klass.__module__.startswith("ompl._ompl") else "Python"
    return "C++"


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
        ``"C++"`` or ``"Python"``: where the ``solve`` of the planner object the harness
        runs executes (for ``X+greedy``: Python, the wrapper; ``inner`` tells X's).
    description : str
    source : str
        One of :data:`SOURCES`: ``"ompl"`` (a C++ built-in), ``"uavbench"`` (ours),
        ``"entry-point"`` (an installed plug-in), ``"import-path"`` (``module:Class``).
    distribution : str or None
        The distribution the code comes from (``"ompl"``, ``"uavbench"``, a plug-in's
        package); None for an import path.
    version : str or None
        That distribution's version, when known at resolution (plug-ins).
    params : tuple of Param, or None
        The declared parameters (None: the planner declares none, its ``setX`` methods
        are tried).
    inner : PlannerEntry or None
        For a modifier (``X+greedy``): the entry of X.
    """

    name: str
    allocate: Allocator
    language: str
    description: str = ""
    source: str = "uavbench"
    distribution: str | None = "uavbench"
    version: str | None = None
    params: tuple[Param, ...] | None = None
    inner: PlannerEntry | None = None

    @property
    def is_python(self) -> bool:
        """The harness runs a Python ``solve``: its graph is not in ``PlannerData``, and its
        own ``stats()`` / ``progress()`` (where it has them) are the planner's account."""
        return self.language == "Python"

    @property
    def inner_language(self) -> str | None:
        """The language of the wrapped planner X of ``X+modifier`` (None otherwise)."""
        return None if self.inner is None else self.inner.language

    @property
    def language_text(self) -> str:
        """``"C++"``, ``"Python"``, or ``"Python around C++"`` for a Python modifier of a
        C++ planner (the text reports and logs show)."""
        chain: list[str] = []
        entry: PlannerEntry | None = self
        while entry is not None:
            if not chain or chain[-1] != entry.language:
                chain.append(entry.language)
            entry = entry.inner
        return " around ".join(chain)


_REGISTRY: dict[str, PlannerEntry] = {}


@dataclass(frozen=True)
class _Suffix:
    wrap: Callable[[PlannerEntry], PlannerEntry]
    params: tuple[Param, ...]
    description: str


_SUFFIXES: dict[str, _Suffix] = {}


def _name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a planner name, or None."""
    if not name:
        return "the name is empty"
    bad = sorted({c for c in name if c in _NAME_FORBIDDEN})
    if bad:
        return f"the name may not contain {' '.join(repr(c) for c in bad)}"
    return None


def _declared(obj: Any) -> tuple[Param, ...] | None:
    """The parameters a planner class declares (``declared_params()`` or ``PARAMS``)."""
    if isinstance(obj, type):
        if hasattr(obj, "declared_params"):
            return tuple(obj.declared_params())
        params = getattr(obj, "PARAMS", None)
        if isinstance(params, tuple | list):
            return tuple(params)
    return None


def register(
    name: str,
    allocate: Allocator,
    *,
    language: str = "Python",
    description: str = "",
    params: tuple[Param, ...] | None = None,
    source: str = "uavbench",
    distribution: str | None = "uavbench",
) -> None:
    """Register ``name``. Re-registering the same name replaces it.

    Parameters
    ----------
    name : str
    allocate : callable
        ``allocate(si) -> ob.Planner`` (a planner class works: ``Class(si)``).
    language : {"Python", "C++"}
    description : str
    params : tuple of Param, optional
        Declared parameters; by default those of ``allocate`` when it is a class declaring
        them (otherwise they are read from an instance when listed).
    source, distribution : str
        Where it comes from (see :class:`PlannerEntry`).
    """
    problem = _name_problem(name)
    if problem:
        raise ValueError(f"planner name {name!r}: {problem}")
    if params is None:
        params = _declared(allocate)
    _REGISTRY[name] = PlannerEntry(
        name, allocate, language, description, source, distribution, params=params
    )


def register_suffix(
    suffix: str,
    wrap: Callable[[PlannerEntry], PlannerEntry],
    *,
    params: tuple[Param, ...] = (),
    description: str = "",
) -> None:
    """Register a modifier ``X+suffix`` applicable to any resolvable planner ``X``.

    ``wrap(entry_of_X)`` returns the modifier's entry; the registry names it ``X+suffix``,
    records X as its ``inner`` and gives it ``params`` (the modifier's own parameters)
    followed by X's.
    """
    _SUFFIXES[suffix] = _Suffix(wrap, tuple(params), description)


def modifiers() -> dict[str, tuple[tuple[Param, ...], str]]:
    """Registered modifiers: ``suffix -> (own parameters, description)``."""
    _load_ours()
    return {s: (m.params, m.description) for s, m in sorted(_SUFFIXES.items())}


# ---------------------------------------------------------------------- OMPL's built-ins


def _builtin(cls_name: str) -> Allocator:
    cls = getattr(og, cls_name)

    def allocate(si: ob.SpaceInformation) -> ob.Planner:
        planner = cls(si)
        planner.setName(cls_name)
        return planner

    return allocate


for _n in BUILTIN_PLANNERS:
    register(
        _n,
        _builtin(_n),
        language="C++",
        description=f"OMPL's built-in {_n} (C++)",
        params=BUILTIN_PARAMS[_n],
        source="ompl",
        distribution="ompl",
    )


def _load_ours() -> None:
    """Import our own planner modules so they register themselves (idempotent)."""
    importlib.import_module("uavbench.planners")


# ---------------------------------------------------------------------- plug-ins

#: discovery result (None: not read yet) and the plug-in entries loaded so far
_SCAN: dict[str, Any] = {"scan": None, "entries": {}, "failures": {}}


def refresh_plugins() -> None:
    """Forget what was discovered, so packages installed since are seen."""
    importlib.invalidate_caches()
    _SCAN.update(scan=None, entries={}, failures={})


def _scan() -> PluginScan:
    if _SCAN["scan"] is None:
        _load_ours()
        _SCAN["scan"] = discover(PLUGIN_GROUP, reserved=set(_REGISTRY), valid=_name_problem)
    return _SCAN["scan"]


def _not_a_planner(spec: str, obj: Any) -> str | None:
    if isinstance(obj, type) and issubclass(obj, ob.Planner):
        return None
    return f"{spec} is {type(obj).__name__}, not an ompl.base.Planner subclass"


def _from_class(
    name: str, cls: Any, source: str, distribution: str | None, version: str | None
) -> PlannerEntry:

    def allocate(si: ob.SpaceInformation) -> ob.Planner:
        planner = cls(si)
        planner.setName(name)
        return planner

    doc = (cls.__doc__ or "").strip().splitlines()
    return PlannerEntry(
        name,
        allocate,
        language_of(cls),
        doc[0] if doc else f"{cls.__module__}.{cls.__qualname__}",
        source,
        distribution,
        version,
        params=_declared(cls),
    )


def _plugin_entry(plugin: Plugin) -> PlannerEntry:
    entries = _SCAN["entries"]
    if plugin.name not in entries:
        cls = plugin.load(error=UnknownPlannerError)
        why = _not_a_planner(plugin.value, cls)
        if why:
            raise UnknownPlannerError(plugin.refusal(why))
        entries[plugin.name] = _from_class(
            plugin.name, cls, "entry-point", plugin.distribution, plugin.version
        )
    return entries[plugin.name]


def plugin_problems() -> tuple[str, ...]:
    """One line per plug-in declaration that was refused or failed to load (so far)."""
    scan = _scan()
    return (*scan.problems, *_SCAN["failures"].values())


# ---------------------------------------------------------------------- resolution


def known_planners() -> list[str]:
    """Registered names and usable plug-in names (plug-ins are discovered here)."""
    _load_ours()
    return sorted({*_REGISTRY, *_scan().plugins})


def resolve(name: str) -> PlannerEntry:
    """The entry for ``name`` (see the module docstring for the order).

    Raises
    ------
    UnknownPlannerError
        One line: the name is unknown (with the known names), a modifier is unknown, an
        import path does not load, or a plug-in was refused or failed to import (naming
        its distribution).
    """
    _load_ours()
    name = name.strip()
    if "+" in name:
        base_name, _, suffix = name.rpartition("+")
        if suffix not in _SUFFIXES:
            raise UnknownPlannerError(
                f"planner {name!r}: unknown modifier '+{suffix}' "
                f"(known: {', '.join('+' + s for s in sorted(_SUFFIXES)) or 'none'})"
            )
        mod = _SUFFIXES[suffix]
        base = resolve(base_name)
        entry = mod.wrap(base)
        own = {p.name for p in mod.params}
        params = None
        if base.params is not None:
            params = (*mod.params, *(p for p in base.params if p.name not in own))
        return replace(entry, name=name, inner=base, params=params)
    if ":" in name:
        obj = load_object(name, what="planner", error=UnknownPlannerError)
        why = _not_a_planner(name, obj)
        if why:
            raise UnknownPlannerError(f"planner {name!r}: {why}")
        return _from_class(name, obj, "import-path", None, None)
    if name in _REGISTRY:
        return _REGISTRY[name]
    scan = _scan()
    if name in scan.plugins:
        return _plugin_entry(scan.plugins[name])
    if name in scan.refused:
        raise UnknownPlannerError(scan.refused[name])
    mods = ", ".join("X+" + s for s in sorted(_SUFFIXES))
    raise UnknownPlannerError(
        f"planner {name!r}: unknown (known: {', '.join(known_planners())}"
        f"{'; modifiers: ' + mods if mods else ''}; or module.path:ClassName)"
    )


def all_entries() -> list[PlannerEntry]:
    """Every planner that resolves by name: built-ins, ours, then the plug-ins.

    A plug-in that fails to import is left out and reported by :func:`plugin_problems`.
    """
    _load_ours()
    entries = [_REGISTRY[n] for n in BUILTIN_PLANNERS]
    entries += [e for n, e in sorted(_REGISTRY.items()) if n not in BUILTIN_PLANNERS]
    for name, plugin in sorted(_scan().plugins.items()):
        try:
            entries.append(_plugin_entry(plugin))
        except UnknownPlannerError as exc:
            _SCAN["failures"][name] = str(exc)
    return entries


# ---------------------------------------------------------------------- parameters


def _instance_params(entry: PlannerEntry) -> tuple[Param, ...] | None:
    """Declared parameters of a Python planner read from an instance (defaults included).

    Used for registered allocators that are not classes (``BiTRRTclearance`` is
    ``BiTRRT(si, cost="clearance")``): the instance's current values are the defaults. Never
    for C++ planners (an AORRTC destroyed before ``setup`` crashes the process).
    """
    if not entry.is_python:
        return None
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0.0)
    bounds.setHigh(1.0)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    planner = entry.allocate(si)
    decl = _declared(type(planner))
    if decl is None or not hasattr(planner, "param"):
        return decl
    return tuple(p if p.name == "seed" else replace(p, default=planner.param(p.name)) for p in decl)


def describe(entry: PlannerEntry) -> dict[str, Any]:
    """What ``uavbench planners --json`` prints for one planner (JSON-ready).

    Keys: ``name``, ``kind`` (``"planner"``), ``language``, ``inner_language``, ``source``,
    ``distribution``,
    ``version``, ``description``, ``params`` (each: ``name``, ``type``, ``default``,
    ``range``, ``low``, ``high``, ``choices``, ``unit``, ``description``; a non-finite
    number is the string ``"inf"`` / ``"-inf"``). ``params`` is null when the planner
    declares none.
    """
    from importlib import metadata

    version = entry.version
    if version is None and entry.distribution is not None:
        try:
            version = metadata.version(entry.distribution)
        except metadata.PackageNotFoundError:
            version = None
    params = entry.params
    if params is None and entry.source == "uavbench":
        params = _instance_params(entry)
    return {
        "name": entry.name,
        "kind": "planner",
        "language": entry.language,
        "inner_language": entry.inner_language,
        "source": entry.source,
        "distribution": entry.distribution,
        "version": version,
        "description": entry.description,
        "params": None if params is None else [_param_json(p) for p in params],
    }


def describe_modifiers() -> list[dict[str, Any]]:
    """Each modifier as :func:`describe` gives a planner, named ``X+suffix``.

    ``kind`` is ``"modifier"``; ``params`` are the modifier's own (X's are added to them).
    """
    from importlib import metadata

    try:
        version = metadata.version("uavbench")
    except metadata.PackageNotFoundError:
        version = None
    return [
        {
            "name": f"X+{suffix}",
            "kind": "modifier",
            "language": "Python",
            "inner_language": None,
            "source": "uavbench",
            "distribution": "uavbench",
            "version": version,
            "description": f"{description} (around any planner X)",
            "params": [_param_json(p) for p in params],
        }
        for suffix, (params, description) in modifiers().items()
    ]


def _json_number(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return "inf" if value > 0 else ("-inf" if value < 0 else "nan")
    return value


def _param_json(p: Param) -> dict[str, Any]:
    return {
        "name": p.name,
        "type": p.kind.__name__,
        "default": _json_number(p.default),
        "range": p.range_text(),
        "low": _json_number(p.low),
        "high": _json_number(p.high),
        "choices": list(p.choices) if p.choices is not None else None,
        "unit": p.unit,
        "description": p.description,
    }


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


def _refuse_name(key: str, planner_name: str) -> None:
    if key == "name":
        raise ValueError(
            f"planner {planner_name}: param 'name' is not a parameter (a planner's name is its"
            " label in the logs; tell configurations apart with a variant Name[k=v])"
        )


def _parse_declared(planner_name: str, decl: Mapping[str, Param], key: str, raw: Any) -> Any:
    param = decl.get(key)
    if param is None:
        raise ValueError(
            f"planner {planner_name}: param {key!r}: no such parameter"
            f" (known: {', '.join(decl) or 'none'})"
        )
    try:
        return param.parse(raw)
    except ValueError as exc:
        raise ValueError(f"planner {planner_name}: {exc}") from None


def _set_builtin(planner: ob.Planner, settings: tuple[Setting, ...], key: str, raw: Any) -> Any:
    name = planner.getName()
    by_name = {s.param.name: s for s in settings}
    value = _parse_declared(name, {k: s.param for k, s in by_name.items()}, key, raw)
    setting = by_name[key]
    try:
        getattr(planner, setting.setter)(value)
    except (TypeError, RuntimeError) as exc:
        raise ValueError(
            f"planner {name}: param {key!r}: OMPL refused {value!r} ({one_line(exc)})"
        ) from None
    stored = getattr(planner, setting.getter)()
    if stored != value:
        raise ValueError(
            f"planner {name}: param {key!r}: OMPL stored {stored!r} instead of {value!r}"
            f" (allowed: {setting.param.range_text()})"
        )
    return value


def apply_params(planner: ob.Planner, params: Mapping[str, Any]) -> dict[str, Any]:
    """Apply ``params`` to ``planner``; return what was applied (for the benchmark log).

    Planners that declare parameters implement ``set_param(name, value)`` (validated
    against their declaration). OMPL's C++ built-ins (and Python subclasses of them) are
    checked against :data:`BUILTIN_PARAMS`, set through OMPL's setter and read back
    through its getter: a value OMPL would change is refused. Any other planner is set
    through its ``setX`` method (``x_y`` -> ``setXY``), read back where ``getXY`` exists.

    Raises
    ------
    ValueError
        Naming the planner, the parameter and its allowed range (or the known parameters);
        ``name`` is refused for every planner.
    """
    applied: dict[str, Any] = {}
    for key, raw in params.items():
        _refuse_name(key, planner.getName())
        if hasattr(planner, "set_param"):
            try:
                planner.set_param(key, raw)
            except ValueError as exc:
                text = str(exc)
                if text.startswith("planner "):  # already named (a wrapper's inner planner)
                    raise
                raise ValueError(f"planner {planner.getName()}: {text}") from None
            applied[key] = raw
            continue
        settings = settings_of(planner)
        if settings is not None:
            applied[key] = _set_builtin(planner, settings, key, raw)
            continue
        applied[key] = _set_undeclared(planner, key, raw)
    return applied


def _set_undeclared(planner: ob.Planner, key: str, raw: Any) -> Any:
    name = planner.getName()
    setter = getattr(planner, _setter_name(key), None)
    if setter is None:
        raise ValueError(
            f"planner {name}: param {key!r}: no such parameter (no method {_setter_name(key)})"
        )
    value = _parse_value(raw)
    try:
        setter(value)
    except (TypeError, ValueError, RuntimeError) as exc:
        raise ValueError(
            f"planner {name}: param {key!r}: bad value {raw!r} ({one_line(exc)})"
        ) from None
    getter = getattr(planner, "g" + _setter_name(key)[1:], None)
    if getter is not None:
        stored = getter()
        if stored != value:
            raise ValueError(
                f"planner {name}: param {key!r}: the planner stored {stored!r} instead of {value!r}"
            )
    return value


def check_params(name: str, params: Mapping[str, Any]) -> dict[str, Any] | None:
    """Validate ``params`` of planner ``name`` against its declaration, without allocating.

    Returns the parsed values, or None when the planner declares no parameters (only an
    allocated planner can tell; :func:`apply_params` checks then). Useful before any
    work: allocating a C++ AORRTC and dropping it before ``setup`` crashes the process.

    Raises
    ------
    UnknownPlannerError, ValueError
        As :func:`resolve` and :func:`apply_params`.
    """
    entry = resolve(name)
    for key in params:
        _refuse_name(key, name)
    if entry.params is None:
        return None if params else {}
    decl = {p.name: p for p in entry.params}
    return {key: _parse_declared(name, decl, key, raw) for key, raw in params.items()}


def allocate(
    name: str, si: ob.SpaceInformation, params: Mapping[str, Any] | None = None
) -> ob.Planner:
    """Allocate planner ``name`` on ``si`` and apply ``params``."""
    planner = resolve(name).allocate(si)
    if params:
        apply_params(planner, params)
    return planner
