"""Controllers by name: one registry, lazy imports, user controllers as ``module:Class``.

Built-in names: ``prescribed`` (:class:`~uavbench.control.prescribed.PrescribedTimeController`)
and ``baseline`` (:class:`~uavbench.control.baseline.GeometricController`). A factory is called
as ``factory(params=QuadrotorParams, **options)`` and returns a controller
(``controller(t, state, reference) -> Command``).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

from .params import PAPER_QUADROTOR, QuadrotorParams

__all__ = [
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


def register_controller(name: str, factory: Callable[..., Any] | str) -> None:
    """Register ``factory`` (a callable or ``"module:attr"``) under ``name``."""
    if not name or ":" in name:
        raise ValueError(f"invalid controller name {name!r}")
    _REGISTRY[name] = factory


def known_controllers() -> tuple[str, ...]:
    return tuple(_REGISTRY)


def _load(spec: str) -> Callable[..., Any]:
    mod, _, attr = spec.partition(":")
    try:
        return getattr(importlib.import_module(mod), attr)
    except (ImportError, AttributeError) as exc:
        raise UnknownControllerError(f"controller {spec!r}: cannot import ({exc})") from None


def make_controller(name: str, params: QuadrotorParams = PAPER_QUADROTOR, **options: Any) -> Any:
    """Build the controller registered as ``name`` (or ``module:Class``).

    Raises
    ------
    UnknownControllerError
    """
    entry = _REGISTRY.get(name)
    if entry is None:
        if ":" not in name:
            raise UnknownControllerError(
                f"unknown controller {name!r}; known: {', '.join(known_controllers())}"
            )
        entry = name
    factory = _load(entry) if isinstance(entry, str) else entry
    return factory(params=params, **options)
