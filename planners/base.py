"""The contract every uavbench Python planner implements, and the base class that keeps it.

A uavbench Python planner is an ``ompl.base.Planner`` subclass that OMPL's ``SimpleSetup``
and ``ompl.tools.Benchmark`` run like a built-in. :class:`PythonPlanner` provides:

- **Parameters declared once** (:class:`Param` entries in the class-level ``PARAMS``):
  validated at construction and by :meth:`PythonPlanner.set_param` (strings from the CLI
  are parsed; a bad value raises ``ValueError`` naming the parameter and its allowed
  range), recorded by :meth:`PythonPlanner.params_record` (every value as a string, for
  the benchmark log's plannerConfigs). Every planner has ``seed``. Floating-point
  parameters are finite unless their declaration gives infinity a meaning.
- **Seeding**: the planner's ``numpy.random.Generator`` is seeded once, at construction
  or by ``set_param("seed", k)``, never by ``clear()``: successive runs in one benchmark
  differ, the whole sequence is reproducible. ``seed=None`` draws a seed from an OMPL
  ``ompl.util.RNG``, so ``ompl.util.RNG.setSeed`` governs our planners too.
- **Determinism**: nothing a planner decides depends on a clock, a thread or the order
  of a hash table; the clock is read only to time-stamp results. Under a termination
  condition that counts work (a collision-check budget), a seed gives the same run on
  any machine and under any load.
- **A crash-proof solve**: :meth:`PythonPlanner.solve` runs the subclass's ``_solve``
  and turns *every* exception into ``PlannerStatus.CRASH`` with the exception's text in
  ``last_error`` (never None after a crash): an exception escaping into C++ aborts a
  whole OMPL benchmark (``docs/planners.md``, "The planner contract").
- **Counted checks**: subclasses check states and motions only through
  :meth:`PythonPlanner._bind` closures that call ``si.isValid`` / ``si.checkMotion`` /
  the validity checker's ``clearance`` and count every call.
- **Solutions visible at once**: :meth:`PythonPlanner._improve` adds each better
  solution to the problem definition when it is found, so a timing wrapper watching
  ``pdef.getSolutionCount()`` from the termination condition stamps it exactly.
- **Effort and results**: :meth:`stats`, :meth:`progress`, :meth:`trees`,
  :meth:`solution_points` (see ``docs/planners.md`` for the keys).

The optional methods a harness may use on *any* planner (ours, a user's, or a C++
built-in that has none of them) are described by the runtime-checkable protocols
:class:`HasStats`, :class:`HasProgress`, :class:`HasTrees`, :class:`HasParams`,
:class:`HasParamsRecord`, :class:`HasLastError`, :class:`HasRawPoints` and
:class:`HasSolutionPoints`: test with ``isinstance(planner, HasStats)`` instead of
``hasattr``.

``getPlannerData`` must never be overridden in Python: the process aborts when C++
calls it; graph sizes are reported through :meth:`stats` instead.
"""

from __future__ import annotations

import math
import time
import traceback
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

__all__ = [
    "SEED_MAX",
    "SEED_PARAM",
    "STAT_KEYS",
    "TIME_STAT_KEYS",
    "HasLastError",
    "HasParams",
    "HasParamsRecord",
    "HasProgress",
    "HasRawPoints",
    "HasSolutionPoints",
    "HasStats",
    "HasTrees",
    "Param",
    "PythonPlanner",
    "params_table",
    "status",
]

#: Keys every planner's ``stats()`` contains (become benchmark database columns).
STAT_KEYS = (
    "samples",
    "samples_rejected_bounds",
    "samples_rejected_collision",
    "rgd_steps",
    "state_checks",
    "segment_checks",
    "nodes_a",
    "nodes_b",
    "graph_states",
    "graph_motions",
    "path_points_raw",
    "path_points_greedy",
    "first_solution_time",
    "first_solution_length",
    "iterations",
)

#: ``stats()`` keys that are wall-clock times (s). Every other key, the path and the
#: progress costs are identical for a seed under a work-counting termination condition.
TIME_STAT_KEYS = frozenset(
    {"first_solution_time", "raw_first_solution_time", "greedy_time", "inner_time"}
)

#: Largest seed (the CLI refuses seeds of 2^64 and more; numpy would take any).
SEED_MAX = 2**64 - 1
#: Largest seed drawn for ``seed=None``.
_SEED_DRAW_MAX = 2**31 - 1
#: A solution is an improvement when it is shorter than the best by more than this (m):
#: far above the rounding of a path length (about 1e-12 m here), so the problem
#: definition, which orders solutions by their length, agrees on the best one.
IMPROVEMENT_EPS_M = 1e-9
_TRUE = ("true", "yes", "on", "1")
_FALSE = ("false", "no", "off", "0")


def status(kind: Any) -> ob.PlannerStatus:
    """An ``ob.PlannerStatus`` from a ``PlannerStatus.X`` enum value."""
    return ob.PlannerStatus(kind)


# ---------------------------------------------------------------------- optional methods


@runtime_checkable
class HasStats(Protocol):
    """A planner reporting its own effort and results for the last solve."""

    def stats(self) -> Mapping[str, int | float]:
        """Statistics of the last solve (:data:`STAT_KEYS` and more)."""
        ...


@runtime_checkable
class HasProgress(Protocol):
    """A planner reporting ``(seconds since solve start, best cost)`` at each improvement."""

    def progress(self) -> list[tuple[float, float]]:
        """One row per improvement of the last solve."""
        ...


@runtime_checkable
class HasTrees(Protocol):
    """A planner exposing its trees: ``(points (n, dim), parent index (n,), -1 at roots)``."""

    def trees(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Each tree of the last solve."""
        ...


@runtime_checkable
class HasParams(Protocol):
    """A planner whose parameters are set by name from values or CLI strings."""

    def set_param(self, name: str, value: Any) -> None:
        """Validate and set ``name``; raise ``ValueError`` naming it and its range."""
        ...


@runtime_checkable
class HasParamsRecord(Protocol):
    """A planner recording every parameter value as a string (benchmark plannerConfigs)."""

    def params_record(self) -> dict[str, str]:
        """Every parameter's current value (``seed``: the seed in effect)."""
        ...


@runtime_checkable
class HasLastError(Protocol):
    """A planner that states why its last solve crashed (None when it did not)."""

    last_error: str | None


@runtime_checkable
class HasRawPoints(Protocol):
    """A post-processing planner exposing its input path (``X+greedy``)."""

    def raw_points(self) -> np.ndarray | None:
        """The path before post-processing, ``(n, dim)``, or None."""
        ...


@runtime_checkable
class HasSolutionPoints(Protocol):
    """A planner exposing the path it added in its last solve."""

    def solution_points(self) -> np.ndarray | None:
        """The path, ``(n, dim)``, or None."""
        ...


# ---------------------------------------------------------------------- parameters


@dataclass(frozen=True)
class Param:
    """One declared planner parameter (like OMPL's ``declareParam``).

    Attributes
    ----------
    name : str
    kind : type
        ``int``, ``float``, ``bool`` or ``str``.
    default : Any
    low, high : float, optional
        Inclusive range for numbers (``None``: unbounded on that side).
    choices : tuple of str, optional
        Allowed values for strings.
    unit : str
        Unit of the value (``"m"``, ``"1"`` for dimensionless).
    description : str
        What it does and where the default comes from (paper section, OMPL, or the
        decision recorded in ``docs/planners.md``).
    allow_none : bool
        ``None`` (or the string ``"none"``) is allowed.
    low_open : bool
        ``low`` itself is excluded (``low < value``).
    allow_inf : bool
        Infinity is allowed on an unbounded side (floats). Off by default: a float
        parameter is finite unless its description says what infinity means.
    """

    name: str
    kind: type
    default: Any
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None
    unit: str = "1"
    description: str = ""
    allow_none: bool = False
    low_open: bool = False
    allow_inf: bool = False

    def range_text(self) -> str:
        """The allowed values, for messages and docs (``inf)``: finite, ``inf]``: inf allowed)."""
        if self.kind is bool:
            text = "true or false"
        elif self.choices is not None:
            text = "one of " + ", ".join(self.choices)
        else:
            inf_ok = self.allow_inf and self.kind is float
            if self.low is None:
                lo = "[-inf" if inf_ok else "(-inf"
            else:
                lo = ("(" if self.low_open else "[") + repr(self.low)
            if self.high == SEED_MAX:
                hi = "2^64 - 1]"
            elif self.high is not None:
                hi = repr(self.high) + "]"
            else:
                hi = "inf]" if inf_ok else "inf)"
            text = f"{lo}, {hi}"
            if self.kind is int:
                text = "an integer in " + text
        return text + (" or none" if self.allow_none else "")

    def _bad(self, got: Any) -> ValueError:
        return ValueError(f"param {self.name!r}: must be {self.range_text()}, got {got!r}")

    def parse(self, value: Any) -> Any:
        """Validate ``value`` (strings are parsed); raise ``ValueError`` naming the parameter."""
        if isinstance(value, str):
            text = value.strip()
            if self.allow_none and text.lower() in ("none", "null", ""):
                return None
            value = self._from_text(text)
        if value is None:
            if self.allow_none:
                return None
            raise self._bad(None)
        if self.kind is bool:
            if not isinstance(value, bool | np.bool_):
                raise self._bad(value)
            return bool(value)
        if self.kind is str:
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                raise self._bad(value)
            return value
        if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
            raise self._bad(value)
        if self.kind is int:
            if isinstance(value, float | np.floating) and not (
                math.isfinite(value) and float(value).is_integer()
            ):
                raise self._bad(value)
            value = int(value)
        else:
            try:
                value = float(value)
            except OverflowError:  # an int beyond the float range
                raise self._bad(value) from None
            if math.isnan(value) or (math.isinf(value) and not self.allow_inf):
                raise self._bad(value)
        below = self.low is not None and (value <= self.low if self.low_open else value < self.low)
        if below or (self.high is not None and value > self.high):
            raise self._bad(value)
        return value

    def _from_text(self, text: str) -> Any:
        if self.kind is bool:
            if text.lower() in _TRUE:
                return True
            if text.lower() in _FALSE:
                return False
            raise self._bad(text)
        if self.kind in (int, float):
            try:
                return self.kind(text)
            except ValueError:
                raise self._bad(text) from None
        return text

    def format(self, value: Any) -> str:
        """The value as the string written into the benchmark log."""
        if value is None:
            return "none"
        if self.kind is bool:
            return "true" if value else "false"
        if self.kind is float:
            return repr(float(value))
        return str(value)

    def table_row(self) -> str:
        """This parameter as a row of the Markdown tables in ``planners/README.md``."""
        cells = (
            f"`{self.name}`",
            self.kind.__name__,
            self.format(self.default),
            self.range_text(),
            self.unit,
            self.description,
        )
        return "| " + " | ".join(cells) + " |"


#: Header of the parameter tables (:func:`params_table`).
PARAMS_TABLE_HEADER = (
    "| name | type | default | allowed | unit | meaning and source |",
    "|---|---|---|---|---|---|",
)


def params_table(params: Sequence[Param]) -> str:
    """The Markdown table of ``params`` (the README's tables are checked against it)."""
    return "\n".join((*PARAMS_TABLE_HEADER, *(p.table_row() for p in params)))


#: The parameter every planner has.
SEED_PARAM = Param(
    "seed",
    int,
    None,
    low=0,
    high=SEED_MAX,
    allow_none=True,
    description="seed of the planner's RNG; none draws one from OMPL's RNG (ompl.util.RNG)",
)


def _exception_text(exc: BaseException) -> str:
    """``"Type: message"`` of an exception, never empty."""
    text = "".join(traceback.format_exception_only(type(exc), exc)).strip()
    return text or type(exc).__name__


class _Effort:
    """Per-solve counters (plain attributes: incremented on hot paths)."""

    __slots__ = (
        "samples",
        "samples_rejected_bounds",
        "samples_rejected_collision",
        "rgd_steps",
        "state_checks",
        "segment_checks",
        "clearance_checks",
        "iterations",
    )
    samples: int
    samples_rejected_bounds: int
    samples_rejected_collision: int
    rgd_steps: int
    state_checks: int
    segment_checks: int
    clearance_checks: int
    iterations: int

    def __init__(self) -> None:
        for k in self.__slots__:
            setattr(self, k, 0)

    def as_dict(self) -> dict[str, int]:
        return {k: getattr(self, k) for k in self.__slots__}


class PythonPlanner(ob.Planner):
    """Base class of uavbench's Python planners (see the module docstring).

    Subclasses set ``NAME`` and ``PARAMS`` (``seed`` is added automatically), implement
    ``_solve(ptc) -> PlannerStatus.X`` and ``_clear()``, and may extend ``_stats()``.

    Parameters
    ----------
    si : ompl.base.SpaceInformation
    name : str, optional
        Planner name (default ``NAME``); it is the name in benchmark logs.
    **params
        Initial parameter values (validated like :meth:`set_param`).
    """

    NAME: ClassVar[str] = "PythonPlanner"
    PARAMS: ClassVar[tuple[Param, ...]] = ()
    #: The ``seed`` declaration (a subclass may describe what its seed does).
    SEED: ClassVar[Param] = SEED_PARAM

    def __init__(self, si: ob.SpaceInformation, name: str | None = None, **params: Any) -> None:
        super().__init__(si, name or self.NAME)
        self._decl = {p.name: p for p in self.declared_params()}
        self._values: dict[str, Any] = {}
        for p in self._decl.values():
            self._values[p.name] = p.parse(p.default) if p.default is not None else None
        self.last_error: str | None = None
        self._effort = _Effort()
        self._progress: list[tuple[float, float]] = []
        self._first_time = math.nan
        self._first_length = math.nan
        self._solution: np.ndarray | None = None
        self._t0 = 0.0
        # set by _reseed below; None only for a wrapper that draws no random numbers
        self._seed_used: int | None = None
        for key, value in params.items():
            self.set_param(key, value)
        if "seed" not in params:
            self._reseed(None)

    # ------------------------------------------------------------------ parameters

    @classmethod
    def declared_params(cls) -> tuple[Param, ...]:
        """Every declared parameter, ``seed`` last."""
        return (*cls.PARAMS, cls.SEED)

    def param(self, name: str) -> Any:
        """Current value of parameter ``name``."""
        try:
            return self._values[name]
        except KeyError:
            raise ValueError(self._unknown(name)) from None

    def set_param(self, name: str, value: Any) -> None:
        """Validate and set parameter ``name`` (strings are parsed)."""
        decl = self._decl.get(name)
        if decl is None:
            raise ValueError(self._unknown(name))
        parsed = decl.parse(value)
        self._values[name] = parsed
        if name == "seed":
            self._reseed(parsed)
        self._param_changed(name)

    def params_record(self) -> dict[str, str]:
        """Every parameter's current value as a string (benchmark log plannerConfigs).

        ``seed`` is the seed in effect (the drawn one when it was ``none``).
        """
        out = {n: self._decl[n].format(v) for n, v in self._values.items()}
        out["seed"] = str(self._seed_used)
        return out

    def _unknown(self, name: str) -> str:
        known = ", ".join(self._decl)
        return (
            f"param {name!r}: planner {self.getName()} has no parameter {name!r} (known: {known})"
        )

    def _param_changed(self, name: str) -> None:
        """Hook for subclasses (e.g. derived quantities)."""

    def _reseed(self, seed: int | None) -> None:
        if seed is None:
            # one OMPL RNG per planner constructed without a seed: the drawn seeds follow
            # the order of construction, which OMPL's seed (ompl.util.RNG.setSeed) fixes
            seed = int(ou.RNG().uniformInt(0, _SEED_DRAW_MAX))
        self._seed_used = int(seed)
        self.rng = np.random.default_rng(self._seed_used)

    # ------------------------------------------------------------------ OMPL interface

    def setup(self) -> None:
        super().setup()

    def clear(self) -> None:
        """Forget trees, solutions and statistics (the RNG is *not* reseeded)."""
        super().clear()
        self._clear()
        self._reset_run()

    def solve(self, ptc: ob.PlannerTerminationCondition) -> ob.PlannerStatus:
        """Run ``_solve``; every exception becomes ``CRASH`` (message in ``last_error``)."""
        self._reset_run()
        self._t0 = time.perf_counter()
        try:
            result = status(self._solve(ptc))
        except KeyboardInterrupt:
            self.last_error = "KeyboardInterrupt"
            return status(ob.PlannerStatus.ABORT)
        except BaseException as exc:
            self.last_error = _exception_text(exc)
            self._traceback = traceback.format_exc()
            return status(ob.PlannerStatus.CRASH)
        if result.getStatus() == ob.PlannerStatus.CRASH and not self.last_error:
            self.last_error = f"{self.getName()} returned CRASH without an error text"
        return result

    # ------------------------------------------------------------------ subclass API

    def _solve(self, ptc: ob.PlannerTerminationCondition) -> Any:  # pragma: no cover
        raise NotImplementedError

    def _clear(self) -> None:  # pragma: no cover - subclasses override
        pass

    def _reset_run(self) -> None:
        self._effort = _Effort()
        self._progress = []
        self._first_time = math.nan
        self._first_length = math.nan
        self._solution = None
        self.last_error = None

    def _elapsed(self) -> float:
        return time.perf_counter() - self._t0

    def _record_cost(self, cost: float) -> bool:
        """A progress row if ``cost`` improves on the best so far (the first row is the
        first solution); True if it did. See :data:`IMPROVEMENT_EPS_M`."""
        if self._progress and not cost < self._progress[-1][1] - IMPROVEMENT_EPS_M:
            return False
        t = self._elapsed()
        if not self._progress:
            self._first_time = t
            self._first_length = float(cost)
        self._progress.append((t, float(cost)))
        return True

    def _improve(self, cost: float, points: Callable[[], np.ndarray]) -> bool:
        """Record an exact solution of ``cost`` and add it to the problem definition at once.

        ``points()`` builds the path only when ``cost`` is an improvement. Adding every
        improvement when it is found (not only the best one at the end) is what makes
        first-solution times and progress rows exact for a wrapper that watches
        ``pdef.getSolutionCount()`` from the termination condition. True if it improved.
        """
        if not self._record_cost(cost):
            return False
        self._add_solution(points())
        return True

    def _bind(self) -> tuple[Callable, Callable, Callable]:
        """Counted ``(valid(p), motion(p, q), clearance(p))`` over OMPL's interfaces.

        ``p``, ``q`` are sequences of floats. Each call writes into a scratch state
        owned by Python (never freed by us: freeing a state Python owns is a double
        free) and calls ``si.isValid``, ``si.checkMotion`` or the validity checker's
        ``clearance`` (which may be ``inf`` or any large value in an empty world).
        """
        si = self.getSpaceInformation()
        dim = si.getStateDimension()
        a = si.allocState()
        b = si.allocState()
        self._scratch = (a, b)  # keep the states alive as long as the closures
        is_valid = si.isValid
        check_motion = si.checkMotion
        svc_clearance = si.getStateValidityChecker().clearance
        eff = self._effort

        if dim == 3:

            def valid(p: Sequence[float]) -> bool:
                eff.state_checks += 1
                a[0] = p[0]
                a[1] = p[1]
                a[2] = p[2]
                return is_valid(a)

            def motion(p: Sequence[float], q: Sequence[float]) -> bool:
                eff.segment_checks += 1
                a[0] = p[0]
                a[1] = p[1]
                a[2] = p[2]
                b[0] = q[0]
                b[1] = q[1]
                b[2] = q[2]
                return check_motion(a, b)

            def clearance(p: Sequence[float]) -> float:
                eff.clearance_checks += 1
                a[0] = p[0]
                a[1] = p[1]
                a[2] = p[2]
                return svc_clearance(a)

        else:
            rng = range(dim)

            def valid(p: Sequence[float]) -> bool:
                eff.state_checks += 1
                for i in rng:
                    a[i] = p[i]
                return is_valid(a)

            def motion(p: Sequence[float], q: Sequence[float]) -> bool:
                eff.segment_checks += 1
                for i in rng:
                    a[i] = p[i]
                    b[i] = q[i]
                return check_motion(a, b)

            def clearance(p: Sequence[float]) -> float:
                eff.clearance_checks += 1
                for i in rng:
                    a[i] = p[i]
                return svc_clearance(a)

        return valid, motion, clearance

    def _space_info(self) -> tuple[int, np.ndarray, np.ndarray]:
        """``(dim, low, high)`` of the real-vector state space (our planners need R^n)."""
        si = self.getSpaceInformation()
        space = si.getStateSpace()
        if not isinstance(space, ob.RealVectorStateSpace):
            raise TypeError(
                f"{self.getName()} needs a RealVectorStateSpace, got {type(space).__name__}"
            )
        bounds = space.getBounds()
        dim = si.getStateDimension()
        low = np.array([bounds.low[i] for i in range(dim)], dtype=float)
        high = np.array([bounds.high[i] for i in range(dim)], dtype=float)
        return dim, low, high

    def _start_goal(self, dim: int) -> tuple[tuple[float, ...] | None, tuple[float, ...] | None]:
        """First start state and first goal state (sampled from the goal region), as tuples."""
        pis = self.getPlannerInputStates()
        s = pis.nextStart()
        g = pis.nextGoal()
        start = None if s is None else tuple(float(s[i]) for i in range(dim))
        goal = None if g is None else tuple(float(g[i]) for i in range(dim))
        return start, goal

    def _add_solution(
        self, points: np.ndarray, approximate: bool = False, diff: float = 0.0
    ) -> None:
        """Add ``points`` (n, dim) as a ``PathGeometric`` to the problem definition."""
        si = self.getSpaceInformation()
        path = og.PathGeometric(si)
        s = si.allocState()
        dim = points.shape[1]
        for row in points.tolist():
            for i in range(dim):
                s[i] = row[i]
            path.append(s)  # PathGeometric.append copies the state
        self.getProblemDefinition().addSolutionPath(path, approximate, float(diff), self.getName())
        self._solution = np.array(points, dtype=float)

    # ------------------------------------------------------------------ results

    def _stats(self) -> dict[str, int | float]:
        """Planner-specific statistics (subclasses extend)."""
        return {}

    def stats(self) -> dict[str, int | float]:
        """Effort and results of the last solve (keys: :data:`STAT_KEYS` and more)."""
        out: dict[str, int | float] = dict(self._effort.as_dict())
        n_raw = 0 if self._solution is None else len(self._solution)
        out.update(
            nodes_a=0,
            nodes_b=0,
            graph_states=0,
            graph_motions=0,
            path_points_raw=n_raw,
            path_points_greedy=n_raw,
            first_solution_time=self._first_time,
            first_solution_length=self._first_length,
        )
        out.update(self._stats())
        return out

    def progress(self) -> list[tuple[float, float]]:
        """``(seconds since solve start, best cost)`` rows, one per improvement."""
        return list(self._progress)

    def trees(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Each tree as ``(points (n, dim), parent index (n,), -1 at the root)``."""
        return []

    def solution_points(self) -> np.ndarray | None:
        """The path this planner added in its last solve, ``(n, dim)``, or None."""
        return None if self._solution is None else self._solution.copy()
