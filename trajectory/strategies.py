"""Strategies chosen by name, imported on first use (toppra-style backends)."""

from __future__ import annotations

from collections.abc import Mapping

from ..core.loader import load_object

__all__ = ["instantiate"]


def instantiate(table: Mapping[str, str], name: str, unknown: str) -> object:
    """An instance of ``table[name]`` (``"module:Class"`` under ``uavbench.trajectory``).

    ``unknown`` starts the error for a name not in the table, e.g.
    ``"solver: unknown QP backend"``. The caller checks the instance against the
    protocol it expects.
    """
    try:
        target = table[name]
    except KeyError:
        raise ValueError(f"{unknown} {name!r} (known: {', '.join(table)})") from None
    return load_object(target, what=unknown.split(":")[0], package=__package__, error=ValueError)()
