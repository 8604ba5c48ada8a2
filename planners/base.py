"""The contract every uavbench Python planner implements, and the base class that keeps it.

A uavbench Python planner is an ``ompl.base.Planner`` subclass that OMPL's ``SimpleSetup``
and ``ompl.tools.Benchmark`` run like a built-in. :class:`PythonPlanner` provides:

- **Parameters declared once** (:class:`Param` entries in the class-level ``PARAMS``):
  validated at construction and by :meth:`PythonPlanner.set_param` (strings from the CLI
  are parsed; a bad value raises ``ValueError`` naming the parameter and its allowed
  range), recorded by :meth:`PythonPlanner.params_record` (every value as a string, for
  the benchmark log's plannerConfigs). Every planner has ``seed``.
- **Seeding**: the planner's ``numpy.random.Generator`` is seeded once, at construction
  or by ``set_param("seed", k)``, never by ``clear()``: successive runs in one benchmark
  differ, the whole sequence is reproducible. ``seed=None`` draws a seed from an OMPL
  ``ompl.util.RNG``, so ``ompl.util.RNG.setSeed`` governs our planners too.
- **A crash-proof solve**: :meth:`PythonPlanner.solve` runs the subclass's ``_solve``
  and turns *every* exception into ``PlannerStatus.CRASH`` (text in ``last_error``): an
  exception escaping into C++ aborts a whole OMPL benchmark (OMPL_NOTES).
- **Counted checks**: subclasses check states and motions only through
  :meth:`PythonPlanner._bind` closures that call ``si.isValid`` / ``si.checkMotion`` /
  the validity checker's ``clearance`` and count every call.
- **Effort and results**: :meth:`stats`, :meth:`progress`, :meth:`trees`,
  :meth:`solution_points` (see ``planners/README.md`` for the keys).

``getPlannerData`` must never be overridden in Python: the process aborts when C++
calls it (OMPL_NOTES); graph sizes are reported through :meth:`stats` instead.
"""

from __future__ import annotations

import math
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

__all__ = [
    "STAT_KEYS",
    "Param",
    "PythonPlanner",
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

#: Largest seed drawn for ``seed=None`` (numpy accepts any non-negative int).
_SEED_DRAW_MAX = 2**31 - 1
_TRUE = ("true", "yes", "on", "1")
_FALSE = ("false", "no", "off", "0")


def status(kind: Any) -> ob.PlannerStatus:
    """An ``ob.PlannerStatus`` from a ``PlannerStatus.X`` enum value."""
    return ob.PlannerStatus(kind)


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
        Inclusive range for numbers (``None``: unbounded).
    choices : tuple of str, optional
        Allowed values for strings.
    unit : str
        Unit of the value (``"m"``, ``"1"`` for dimensionless).
    description : str
        What it does and where the default comes from (paper section or SPEC decision).
    allow_none : bool
        ``None`` (or the string ``"none"``) is allowed.
    low_open : bool
        ``low`` itself is excluded (``low < value``).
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

    def range_text(self) -> str:
        """The allowed values, for messages and docs."""
        if self.kind is bool:
            text = "true or false"
        elif self.choices is not None:
            text = "one of " + ", ".join(self.choices)
        else:
            lo = "-inf" if self.low is None else repr(self.low)
            hi = "inf" if self.high is None else repr(self.high)
            text = f"{'(' if self.low_open else '['}{lo}, {hi}]"
            if self.kind is int:
                text = "an integer in " + text
        return text + (" or none" if self.allow_none else "")

    def parse(self, value: Any) -> Any:
        """Validate ``value`` (strings are parsed); raise ``ValueError`` naming the parameter."""
        where = f"param {self.name!r}"
        if isinstance(value, str):
            text = value.strip()
            if self.allow_none and text.lower() in ("none", "null", ""):
                return None
            value = self._from_text(text, where)
        if value is None:
            if self.allow_none:
                return None
            raise ValueError(f"{where}: must be {self.range_text()}, got None")
        if self.kind is bool:
            if not isinstance(value, bool | np.bool_):
                raise ValueError(f"{where}: must be true or false, got {value!r}")
            return bool(value)
        if self.kind is str:
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                raise ValueError(f"{where}: must be {self.range_text()}, got {value!r}")
            return value
        if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
            raise ValueError(f"{where}: must be {self.range_text()}, got {value!r}")
        if self.kind is int:
            if float(value) != int(value):
                raise ValueError(f"{where}: must be {self.range_text()}, got {value!r}")
            value = int(value)
        else:
            value = float(value)
            if math.isnan(value):
                raise ValueError(f"{where}: must be {self.range_text()}, got nan")
        below = self.low is not None and (value <= self.low if self.low_open else value < self.low)
        if below or (self.high is not None and value > self.high):
            raise ValueError(f"{where}: must be {self.range_text()}, got {value!r}")
        return value

    def _from_text(self, text: str, where: str) -> Any:
        if self.kind is bool:
            if text.lower() in _TRUE:
                return True
            if text.lower() in _FALSE:
                return False
            raise ValueError(f"{where}: must be true or false, got {text!r}")
        if self.kind is int:
            try:
                return int(text)
            except ValueError:
                raise ValueError(f"{where}: must be {self.range_text()}, got {text!r}") from None
        if self.kind is float:
            try:
                return float(text)
            except ValueError:
                raise ValueError(f"{where}: must be {self.range_text()}, got {text!r}") from None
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


#: The parameter every planner has.
SEED_PARAM = Param(
    "seed",
    int,
    None,
    low=0,
    allow_none=True,
    description="seed of the planner's RNG; none draws one from OMPL's RNG (ompl.util.RNG)",
)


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

    def __init__(self, si: ob.SpaceInformation, name: str | None = None, **params: Any) -> None:
        super().__init__(si, name or self.NAME)
        self._decl = {p.name: p for p in (*self.PARAMS, SEED_PARAM)}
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
        for key, value in params.items():
            self.set_param(key, value)
        if "seed" not in params:
            self._reseed(None)

    # ------------------------------------------------------------------ parameters

    @classmethod
    def declared_params(cls) -> tuple[Param, ...]:
        """Every declared parameter, ``seed`` last."""
        return (*cls.PARAMS, SEED_PARAM)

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
            return status(self._solve(ptc))
        except KeyboardInterrupt:
            self.last_error = "KeyboardInterrupt"
            return status(ob.PlannerStatus.ABORT)
        except BaseException as exc:
            self.last_error = "".join(traceback.format_exception_only(type(exc), exc)).strip()
            self._traceback = traceback.format_exc()
            return status(ob.PlannerStatus.CRASH)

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

    def _record_cost(self, cost: float) -> None:
        """A progress row when ``cost`` improves on the best so far (first row: first solution)."""
        if not self._progress or cost < self._progress[-1][1]:
            t = self._elapsed()
            if not self._progress:
                self._first_time = t
                self._first_length = float(cost)
            self._progress.append((t, float(cost)))

    def _bind(self) -> tuple[Callable, Callable, Callable]:
        """Counted ``(valid(p), motion(p, q), clearance(p))`` over OMPL's interfaces.

        ``p``, ``q`` are sequences of floats. Each call writes into a scratch state
        owned by Python (never freed by us: OMPL_NOTES) and calls ``si.isValid``,
        ``si.checkMotion`` or the validity checker's ``clearance``.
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

    def _add_solution(self, points: np.ndarray, approximate: bool = False, diff: float = 0.0):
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
