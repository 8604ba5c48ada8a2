"""Objects by import path (``"module:attr"``) and plug-ins declared as entry points.

Three registries name code by a string: the planner registry (``my.module:MyPlanner``), the
controller registry (``my.module:MyController``) and the trajectory strategies (QP backends
and timing modes, ``"qp:OSQPBackend"`` relative to ``uavbench.trajectory``). They all load
through :func:`load_object`, so every one gives the same one-line errors.

Installed packages add planners and controllers by name through entry-point groups
(``uavbench.planners``, ``uavbench.controllers``); :func:`discover` reads a group's
declarations from the installed distributions' metadata without importing anything, and
:meth:`Plugin.load` imports one declaration. Discovery is the registries' last resort (a
name that is not built-in, or a listing), so a command that never needs a plug-in never
pays for reading the metadata (``benchmarks/bench_cli.py`` prints the cost).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["LoadError", "Plugin", "PluginScan", "discover", "load_object", "one_line"]


class LoadError(ValueError):
    """An import path that does not name a loadable object (the message is one line).

    Attributes
    ----------
    reason : str
        What went wrong, without the leading ``what 'spec':``.
    """

    def __init__(self, message: str, reason: str = "") -> None:
        super().__init__(message)
        self.reason = reason or message


def one_line(exc: BaseException) -> str:
    """``"ExceptionType: first line of its message"`` — an exception for a one-line report."""
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text and text[0] else type(exc).__name__


def load_object(
    spec: str,
    *,
    what: str = "object",
    package: str | None = None,
    error: type[ValueError] = LoadError,
) -> Any:
    """The object ``spec`` names: ``"module.path:attr"`` (``attr`` may be dotted).

    Parameters
    ----------
    spec : str
        ``"module.path:attr"``; with ``package``, the module path is relative to it.
    what : str
        What is being loaded, for the message (``"planner"``, ``"controller"``).
    package : str, optional
        Package the module path is relative to (``"uavbench.trajectory"``).
    error : type
        The ``ValueError`` subclass to raise (each registry raises its own).

    Raises
    ------
    error
        One line naming ``spec`` and what went wrong: a malformed path, a module that cannot
        be imported (with the exception that stopped it, whatever its type: the module is the
        user's code), or a missing attribute.
    """
    try:
        return _load(spec, package)
    except LoadError as exc:
        message = f"{what} {spec!r}: {exc.reason}"
        if error is LoadError:
            raise LoadError(message, exc.reason) from None
        raise error(message) from None


def _load(spec: str, package: str | None) -> Any:
    module_name, sep, attr = spec.partition(":")
    module_name, attr = module_name.strip(), attr.strip()
    if not sep or not module_name or not attr or ":" in attr:
        raise LoadError("expected module.path:Name")
    full = f"{package}.{module_name}" if package else module_name
    try:
        obj: Any = importlib.import_module(full)
    except Exception as exc:  # user code may raise anything while it is imported
        raise LoadError(f"cannot import {full!r} ({one_line(exc)})") from None
    for part in attr.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            raise LoadError(f"module {full!r} has no attribute {attr!r}") from None
    return obj


@dataclass(frozen=True)
class Plugin:
    """One entry point of an installed distribution.

    Attributes
    ----------
    name : str
        The entry point's name: the name users write (``MyPlanner``).
    value : str
        What it points at, ``"module.path:attr"``.
    group : str
        The entry-point group (``uavbench.planners``).
    distribution : str
        The distribution (pip package) that declares it.
    version : str
        That distribution's version.
    """

    name: str
    value: str
    group: str
    distribution: str
    version: str

    @property
    def source(self) -> str:
        """``"mypkg 1.0"``: where the plug-in comes from."""
        return f"{self.distribution} {self.version}"

    def refusal(self, reason: str) -> str:
        """The one line reporting this plug-in as unusable for ``reason``."""
        return (
            f"plug-in {self.name!r} of {self.source}: {reason}"
            f" (entry point {self.name} = {self.value}, group {self.group})"
        )

    def load(self, error: type[ValueError] = LoadError) -> Any:
        """Import the object; a failure raises ``error`` naming the distribution, on one line."""
        try:
            return _load(self.value, None)
        except LoadError as exc:
            raise error(self.refusal(exc.reason)) from None


@dataclass(frozen=True)
class PluginScan:
    """What :func:`discover` found in one group.

    Attributes
    ----------
    plugins : dict
        Usable plug-ins by name.
    refused : dict
        Refused names (clashing with a built-in, declared twice, unusable), each with the
        one line that says why, naming the distribution.
    """

    plugins: dict[str, Plugin]
    refused: dict[str, str]

    @property
    def problems(self) -> tuple[str, ...]:
        """The lines of :attr:`refused`, in name order."""
        return tuple(self.refused[n] for n in sorted(self.refused))


def discover(
    group: str,
    reserved: frozenset[str] | set[str] = frozenset(),
    valid: Callable[[str], str | None] | None = None,
) -> PluginScan:
    """Read the entry points of ``group`` from the installed distributions (imports nothing).

    Parameters
    ----------
    group : str
        Entry-point group, e.g. ``"uavbench.planners"``.
    reserved : set of str
        Built-in names: a plug-in declaring one is refused (the built-in keeps its name).
    valid : callable, optional
        ``valid(name) -> str | None``: why a name is unusable, or None.

    Returns
    -------
    PluginScan
        A name declared by two distributions is refused for both (which one would win
        depends on the order of ``sys.path``: results must not).
    """
    from importlib import metadata  # here, not at import: commands that never discover skip it

    found: dict[str, list[Plugin]] = {}
    # entry_points() reads only the entry_points.txt files (a distribution found twice on
    # sys.path counts once, the first: the one Python imports); the METADATA of a
    # distribution is parsed only when it declares something in the group (parsing every
    # distribution's METADATA costs several times as much: benchmarks/bench_cli.py)
    for ep in metadata.entry_points(group=group):
        dist = ep.dist
        dist_name = (dist.name if dist is not None else None) or "unknown distribution"
        version = (dist.version if dist is not None else None) or "?"
        found.setdefault(ep.name, []).append(Plugin(ep.name, ep.value, group, dist_name, version))
    plugins: dict[str, Plugin] = {}
    refused: dict[str, str] = {}
    for name in sorted(found):
        decl = found[name]
        why = valid(name) if valid is not None else None
        if len(decl) > 1:
            sources = " and ".join(p.source for p in decl)
            refused[name] = f"plug-in {name!r}: refused, declared by both {sources} (group {group})"
        elif name in reserved:
            refused[name] = decl[0].refusal(
                f"refused, {name!r} is a built-in name; rename the entry point"
            )
        elif why:
            refused[name] = decl[0].refusal(f"refused, {why}")
        else:
            plugins[name] = decl[0]
    return PluginScan(plugins, refused)
