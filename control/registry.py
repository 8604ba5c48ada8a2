"""Controllers by name: one registry, lazy imports, user controllers as ``module:Class``.

Built-in names: ``prescribed`` (:class:`~uavbench.control.prescribed.PrescribedTimeController`)
and ``baseline`` (:class:`~uavbench.control.baseline.GeometricController`). A factory is called
as ``factory(params=QuadrotorParams, **options)`` and returns a controller
(``controller(t, state, reference) -> Command``).

Installed distributions add controllers by name in the entry-point group
``uavbench.controllers`` (``mypd = "mypkg.control:MyPD"``), read only when a name is not
registered (docs/plugins.md). A plug-in may not take a registered name.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..core.loader import PluginScan, discover, load_object
from .params import PAPER_QUADROTOR, QuadrotorParams

__all__ = [
    "PLUGIN_GROUP",
    "UnknownControllerError",
    "known_controllers",
    "make_controller",
    "register_controller",
]


class UnknownControllerError(ValueError):
    """A controller name that the registry cannot resolve."""


#: name -> "module:attribute" of a factory (imported on first use)
_BUILTIN = {
    "prescribed": "uavbench.control.prescribed:PrescribedTimeController",
    "baseline": "uavbench.control.baseline:GeometricController",
}
_REGISTRY: dict[str, Callable[..., Any] | str] = dict(_BUILTIN)
#: Entry-point group in which installed distributions declare controllers.
PLUGIN_GROUP = "uavbench.controllers"


def register_controller(name: str, factory: Callable[..., Any] | str) -> None:
    """Register ``factory`` (a callable or ``"module:attr"``) under ``name``."""
    if not name or ":" in name:
        raise ValueError(f"invalid controller name {name!r}")
    _REGISTRY[name] = factory


def known_controllers(plugins: bool = False) -> tuple[str, ...]:
    """Registered names; with ``plugins``, also the installed plug-ins' (reads metadata)."""
    if not plugins:
        return tuple(_REGISTRY)
    return (*_REGISTRY, *sorted(_plugins().plugins))


def _plugins() -> PluginScan:
    return discover(PLUGIN_GROUP, reserved=set(_REGISTRY))


def _load(spec: str) -> Callable[..., Any]:
    return load_object(spec, what="controller", error=UnknownControllerError)


def make_controller(name: str, params: QuadrotorParams = PAPER_QUADROTOR, **options: Any) -> Any:
    """Build the controller registered as ``name`` (or ``module:Class``).

    Raises
    ------
    UnknownControllerError
    """
    entry = _REGISTRY.get(name)
    if entry is None and ":" in name:
        entry = name
    if entry is None:
        scan = _plugins()
        if name not in scan.plugins:
            if name in scan.refused:
                raise UnknownControllerError(scan.refused[name])
            raise UnknownControllerError(
                f"unknown controller {name!r}; known: {', '.join(known_controllers(True))}"
                " (or module.path:Class)"
            )
        factory = scan.plugins[name].load(error=UnknownControllerError)
    else:
        factory = _load(entry) if isinstance(entry, str) else entry
    if not callable(factory):
        raise UnknownControllerError(f"controller {name!r}: {factory!r} is not callable")
    return factory(params=params, **options)
