"""The dense-cylinder world: vertical cylinders (3-D) or circles (2-D) in an axis-aligned box.

A world is pure data. A state is invalid when it lies outside the bounds or its distance
to any cylinder's surface is below ``uav_radius + safety_margin`` (the *inflation*; the
geometry and the clearance convention are in :mod:`uavbench.core.geometry`). Cylinders
are solid and vertical, spanning ``z_min..z_max``; in 2-D they are circles and ``z`` is
absent. ``docs/world.md`` records every decision taken here and why.

World files are JSON with these required keys::

    {"bounds": {"low": [x, y, z], "high": [x, y, z]},
     "cylinders": [{"x": .., "y": .., "radius": .., "z_min": .., "z_max": ..}, ...],
     "start": [x, y, z], "goal": [x, y, z],
     "uav_radius": 0.25, "safety_margin": 0.5}

2-D worlds use 2-vectors and may omit ``z_min``/``z_max``. Extra keys are allowed and
preserved (``name``, ``seed`` and anything else under ``extra``).

Limits (each refused with a :class:`WorldError` naming the field): every length and
coordinate is finite and at most :data:`MAX_COORDINATE_M` in magnitude; at most
:data:`MAX_CYLINDERS` cylinders; start and goal more than :data:`MIN_START_GOAL_M` apart;
a world seed in ``[0, MAX_SEED]``.
"""

from __future__ import annotations

import gc
import json
import math
import os
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cached_property
from itertools import chain
from pathlib import Path
from typing import Any

import numpy as np

from ..core.geometry import point_distances

__all__ = [
    "DEFAULT_2D_SEED",
    "DEFAULT_3D_SEED",
    "DEFAULT_GOAL_TOLERANCE_M",
    "MAX_COORDINATE_M",
    "MAX_CYLINDERS",
    "MAX_SEED",
    "MIN_START_GOAL_M",
    "Cylinder",
    "CylinderWorld",
    "WorldError",
    "check_goal_tolerance",
    "default_world",
    "generate_world",
    "load_world",
    "resolve_world",
    "save_world",
    "validate_world",
    "world_from_dict",
    "world_to_dict",
]

#: World seed of ``dense250``. Chosen by ``benchmarks/choose_default_seed.py``: the
#: smallest seed whose straight start-goal segment is blocked and whose best path
#: (InformedRRTstar, 5 s, best of 3 planner seeds) is at least 3 % longer than the straight
#: line, so that the default world needs a real detour (docs/world.md, "The default worlds").
DEFAULT_3D_SEED = 6
#: World seed of ``dense2d`` (same rule, 2-D generator).
DEFAULT_2D_SEED = 0

#: The paper's world (its section 4): 100 x 100 x 30 m, 250 cylinders. The paper gives no
#: radii, heights, start or goal; these are ours (docs/world.md).
DENSE3D = {
    "low": (0.0, 0.0, 0.0),
    "high": (100.0, 100.0, 30.0),
    "n_cylinders": 250,
    "radius_range_m": (1.0, 2.0),
    "start": (10.0, 10.0, 5.0),
    "goal": (75.0, 75.0, 25.0),
    "keep_clear_m": 4.0,
}
#: The paper's 2-D world (its Table 1): sizes ours, chosen so paths are about 25 m long.
DENSE2D = {
    "low": (0.0, 0.0),
    "high": (30.0, 30.0),
    "n_cylinders": 60,
    "radius_range_m": (0.6, 1.2),
    "start": (3.0, 3.0),
    "goal": (20.0, 20.0),
    "keep_clear_m": 2.0,
}
UAV_RADIUS_M = 0.25  # not given in the paper (docs/world.md)
SAFETY_MARGIN_M = 0.5  # the paper's minimum safety distance

#: Largest magnitude of any length or coordinate in a world, m (10,000 km: beyond any
#: city or region, while float spacing stays below 2 nm and grid cell keys stay machine
#: integers).
MAX_COORDINATE_M = 1e7
#: Most cylinders in a world. 100,000 (an 11 MB world file) load and index in seconds and
#: take under 0.5 GB per process; a million took two minutes and 3.5 GB (docs/world.md,
#: "Limits and bad input"), so the generator and the loader refuse more instead.
MAX_CYLINDERS = 100_000
#: Largest world seed (it is stored as a signed 64-bit integer in benchmark databases).
MAX_SEED = 2**63 - 1
#: Default goal tolerance of an OMPL problem built from a world, m.
DEFAULT_GOAL_TOLERANCE_M = 0.5
#: Start and goal must be farther apart than this, m: with the default goal tolerance, a
#: start inside the goal region is "solved" before planning starts.
MIN_START_GOAL_M = DEFAULT_GOAL_TOLERANCE_M


@contextmanager
def paused_gc() -> Iterator[None]:
    """Pause the cyclic garbage collector while building many small acyclic objects.

    Creating tens of thousands of tuples or cylinders triggers repeated collections that
    traverse everything alive; measured on a 10,000-cylinder world, they took a third of
    the checker's index build and of loading the world file.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


class WorldError(ValueError):
    """A world is malformed or inconsistent; the message names the offending field."""


@dataclass(frozen=True)
class Cylinder:
    """A solid vertical cylinder (a circle in 2-D). Units: metres."""

    x: float
    y: float
    radius: float
    z_min: float = -math.inf
    z_max: float = math.inf


@dataclass(frozen=True)
class CylinderWorld:
    """Bounds, obstacles, start, goal and the UAV's size.

    Parameters
    ----------
    low, high : tuple of float, length ``dim``
        Axis-aligned bounds of the state space, metres.
    cylinders : tuple of Cylinder
        Obstacles. In 2-D, ``z_min``/``z_max`` are ignored.
    start, goal : tuple of float, length ``dim``
    uav_radius : float
        Radius of the sphere (circle) enclosing the UAV, metres.
    safety_margin : float
        Minimum distance kept between the UAV's sphere and any obstacle, metres.
    name : str
        Short identifier used for experiment and file names.
    seed : int or None
        Generator seed, if the world was generated.
    extra : dict
        Further keys from the world file, preserved on save.
    """

    low: tuple[float, ...]
    high: tuple[float, ...]
    cylinders: tuple[Cylinder, ...]
    start: tuple[float, ...]
    goal: tuple[float, ...]
    uav_radius: float = UAV_RADIUS_M
    safety_margin: float = SAFETY_MARGIN_M
    name: str = "world"
    seed: int | None = None
    extra: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def dim(self) -> int:
        return len(self.low)

    @property
    def inflation(self) -> float:
        """Minimum allowed distance from the UAV's centre to an obstacle surface, metres."""
        return self.uav_radius + self.safety_margin

    @property
    def straight_line_m(self) -> float:
        return math.dist(self.start, self.goal)

    @cached_property
    def cylinder_rows(self) -> np.ndarray:
        """Obstacles as rows ``[x, y, radius, z_min, z_max]``, shape ``(n, 5)``, read-only.

        In 2-D the height range is ``(-inf, +inf)`` whatever the cylinders hold, the form
        :mod:`uavbench.core.geometry` expects (points then have ``z = 0``).
        """
        c = self.cylinders
        rows = np.empty((len(c), 5))
        if c:
            rows[:] = [(o.x, o.y, o.radius, o.z_min, o.z_max) for o in c]
        if self.dim == 2:
            rows[:, 3] = -math.inf
            rows[:, 4] = math.inf
        rows.flags.writeable = False
        return rows

    def arrays(self) -> dict[str, np.ndarray]:
        """Obstacles as arrays: ``x, y, r, z_min, z_max`` (each shape ``(n,)``)."""
        c = self.cylinders
        return {
            "x": np.array([o.x for o in c], dtype=float),
            "y": np.array([o.y for o in c], dtype=float),
            "r": np.array([o.radius for o in c], dtype=float),
            "z_min": np.array([o.z_min for o in c], dtype=float),
            "z_max": np.array([o.z_max for o in c], dtype=float),
        }

    def describe(self) -> dict[str, Any]:
        """Small summary used for experiment parameters and reports."""
        return {
            "name": self.name,
            "seed": self.seed,
            "dim": self.dim,
            "cylinders": len(self.cylinders),
            "uav_radius_m": self.uav_radius,
            "safety_margin_m": self.safety_margin,
            "straight_line_m": self.straight_line_m,
        }


# --------------------------------------------------------------------------- generation

#: Relative width of the band where the generator's vectorised keep-clear test is redone
#: with ``math.hypot`` (numpy's and Python's hypot may differ in the last bit).
_KEEP_CLEAR_RECHECK_REL = 1e-12
#: Most candidates the generator tries per cylinder before giving up.
_ATTEMPTS_PER_CYLINDER = 1000


def generate_world(
    seed: int,
    n_cylinders: int | None = None,
    dim: int = 3,
    *,
    name: str | None = None,
    size: tuple[float, ...] | None = None,
) -> CylinderWorld:
    """Generate a dense-cylinder world.

    Radii are uniform in the preset's range, centres uniform over the x-y bounds, and a
    centre is rejected (and redrawn) if it lies within ``radius + keep_clear_m`` of the
    start or goal in x-y. 3-D cylinders are full height (``z_min = low_z``,
    ``z_max = high_z``). Deterministic for a given ``(seed, n_cylinders, dim, size)``.
    Candidates are drawn in vectorised batches from the same random stream, in the same
    order, as one at a time, so every world is the one a scalar loop would make; time and
    memory are linear in ``n_cylinders``.

    Parameters
    ----------
    seed : int
        Generator seed (``numpy.random.default_rng``), in ``[0, MAX_SEED]``.
    n_cylinders : int, optional
        Number of obstacles, at most :data:`MAX_CYLINDERS`; default 250 in 3-D, 60 in 2-D.
    dim : {2, 3}
    name : str, optional
        Default ``dense<n>_s<seed>`` (``dense2d<n>_s<seed>`` in 2-D), with the size
        inserted when one is given.
    size : tuple of float, optional
        Extent of the box, metres (``dim`` values, each > 0 and at most
        :data:`MAX_COORDINATE_M`); default the preset's (100 x 100 x 30 m, 30 x 30 m).
        Start and goal keep their place relative to the box; radii and the keep-clear
        distance stay in metres.
    """
    if dim not in (2, 3):
        raise WorldError(f"dim: must be 2 or 3, got {dim!r}")
    preset = DENSE3D if dim == 3 else DENSE2D
    n = preset["n_cylinders"] if n_cylinders is None else int(n_cylinders)
    if not 0 <= n <= MAX_CYLINDERS:
        raise WorldError(f"cylinders: count must be in [0, {MAX_CYLINDERS}], got {n}")
    if not 0 <= int(seed) <= MAX_SEED:
        raise WorldError(f"seed: must be in [0, {MAX_SEED}], got {seed}")
    low, high = preset["low"], preset["high"]
    start, goal = preset["start"], preset["goal"]
    if size is not None:
        size = _size(size, dim)
        start = tuple(lo + s / h * e for lo, s, h, e in zip(low, start, high, size, strict=True))
        goal = tuple(lo + g / h * e for lo, g, h, e in zip(low, goal, high, size, strict=True))
        high = tuple(lo + e for lo, e in zip(low, size, strict=True))
    cylinders = _draw_cylinders(np.random.default_rng(int(seed)), n, preset, low, high, start, goal)
    if name is None:
        stem = "dense" if dim == 3 else "dense2d"
        dims = "" if size is None else "_" + "x".join(f"{e:g}" for e in size)
        name = f"{stem}{n}{dims}_s{seed}"
    world = CylinderWorld(
        low=tuple(float(v) for v in low),
        high=tuple(float(v) for v in high),
        cylinders=cylinders,
        start=tuple(float(v) for v in start),
        goal=tuple(float(v) for v in goal),
        uav_radius=UAV_RADIUS_M,
        safety_margin=SAFETY_MARGIN_M,
        name=name,
        seed=int(seed),
    )
    validate_world(world)
    return world


def _size(size: Any, dim: int) -> tuple[float, ...]:
    if not isinstance(size, list | tuple) or len(size) != dim:
        raise WorldError(f"size: must be {dim} extents (the world's dimension), got {size!r}")
    out = tuple(_number(v, f"size[{i}]") for i, v in enumerate(size))
    for i, v in enumerate(out):
        if not 0 < v <= MAX_COORDINATE_M:
            raise WorldError(f"size[{i}]: must be in (0, {MAX_COORDINATE_M:g}] m, got {v}")
    return out


def _draw_cylinders(rng, n, preset, low, high, start, goal) -> tuple[Cylinder, ...]:
    """``n`` cylinders by rejection sampling (see :func:`generate_world`).

    The scalar loop drew ``r, x, y`` per candidate with ``rng.uniform``; here candidates
    come in blocks of ``rng.random((m, 3))`` scaled the way ``uniform`` scales (the same
    doubles), and the first ``n`` accepted ones are kept.
    """
    r_lo, r_hi = preset["radius_range_m"]
    keep = preset["keep_clear_m"]
    limit = _ATTEMPTS_PER_CYLINDER * max(n, 1)
    accepted: list[np.ndarray] = []
    count = attempts = 0
    while count < n:
        if attempts >= limit:
            raise WorldError(f"cylinders: cannot place {n} cylinders away from start and goal")
        m = min(limit - attempts, max(64, int(1.25 * (n - count)) + 16))
        u = rng.random((m, 3))
        attempts += m
        r = r_lo + (r_hi - r_lo) * u[:, 0]
        x = low[0] + (high[0] - low[0]) * u[:, 1]
        y = low[1] + (high[1] - low[1]) * u[:, 2]
        ok = _keep_clear(x, y, r + keep, start) & _keep_clear(x, y, r + keep, goal)
        block = np.column_stack([x, y, r])[ok]
        accepted.append(block[: n - count])
        count += len(accepted[-1])
    xyr = np.concatenate(accepted) if accepted else np.zeros((0, 3))
    z0, z1 = (float(low[2]), float(high[2])) if len(low) == 3 else (-math.inf, math.inf)
    with paused_gc():
        return tuple(Cylinder(x, y, r, z0, z1) for x, y, r in xyr.tolist())


def _keep_clear(x: np.ndarray, y: np.ndarray, lim: np.ndarray, p) -> np.ndarray:
    """``math.hypot(x - p_x, y - p_y) >= lim`` per candidate (the scalar loop's test)."""
    d = np.hypot(x - p[0], y - p[1])
    ok = d >= lim
    for k in np.flatnonzero(np.abs(d - lim) <= _KEEP_CLEAR_RECHECK_REL * lim):
        ok[k] = math.hypot(float(x[k]) - p[0], float(y[k]) - p[1]) >= float(lim[k])
    return ok


def default_world(name: str = "dense250") -> CylinderWorld:
    """The built-in worlds: ``dense250`` (3-D) and ``dense2d`` (2-D), docs/world.md."""
    if name == "dense250":
        return generate_world(DEFAULT_3D_SEED, 250, 3, name="dense250")
    if name == "dense2d":
        return generate_world(DEFAULT_2D_SEED, 60, 2, name="dense2d")
    raise WorldError(f"world: unknown built-in world {name!r} (known: dense250, dense2d)")


BUILTIN_WORLDS = ("dense250", "dense2d")


def resolve_world(
    spec: str | os.PathLike | None = None,
    *,
    seed: int | None = None,
    n_cylinders: int | None = None,
    dim: int = 3,
) -> CylinderWorld:
    """A world from a file path, a built-in name, or a generator seed (default ``dense250``)."""
    if spec is not None and seed is not None:
        raise WorldError("world: give a world file or a seed, not both")
    if seed is not None:
        return generate_world(seed, n_cylinders, dim)
    if spec is None:
        return default_world("dense2d" if dim == 2 else "dense250")
    if str(spec) in BUILTIN_WORLDS:
        return default_world(str(spec))
    return load_world(spec)


# --------------------------------------------------------------------------- validation


def _point_violation(world: CylinderWorld, p: tuple[float, ...]) -> str | None:
    """Why ``p`` is not a valid state, or None. Exact (analytic) test."""
    for i, (v, lo, hi) in enumerate(zip(p, world.low, world.high, strict=True)):
        if not lo <= v <= hi:
            return f"coordinate {i} = {v} is outside the bounds [{lo}, {hi}]"
    if not world.cylinders:
        return None
    infl = world.inflation
    q = np.array([[p[0], p[1], p[2] if world.dim == 3 else 0.0]])
    d = point_distances(q, world.cylinder_rows)[0]
    hits = np.flatnonzero(d < infl)
    if hits.size:
        k = int(hits[0])
        return (
            f"collides with cylinder {k} (distance {d[k]:.3f} m to its surface is below "
            f"uav_radius + safety_margin = {infl:.3f} m)"
        )
    return None


def _check_length(v: float, where: str) -> None:
    if not (math.isfinite(v) and abs(v) <= MAX_COORDINATE_M):
        raise WorldError(f"{where}: must be finite and within +-{MAX_COORDINATE_M:g} m, got {v}")


def validate_world(world: CylinderWorld) -> None:
    """Raise :class:`WorldError` naming the field if ``world`` is inconsistent."""
    _validate_bounds(world)
    d = world.dim
    for key in ("start", "goal"):
        v = getattr(world, key)
        if len(v) != d:
            raise WorldError(f"{key}: must have {d} coordinates (the bounds' dimension)")
    for key in ("uav_radius", "safety_margin"):
        v = getattr(world, key)
        if not v >= 0:
            raise WorldError(f"{key}: must be >= 0, got {v}")
        _check_length(v, key)
    if len(world.cylinders) > MAX_CYLINDERS:
        raise WorldError(
            f"cylinders: at most {MAX_CYLINDERS} cylinders, got {len(world.cylinders)}"
        )
    if world.seed is not None and not 0 <= world.seed <= MAX_SEED:
        raise WorldError(f"seed: must be in [0, {MAX_SEED}] or null, got {world.seed}")
    _validate_cylinders(world)
    for key in ("start", "goal"):
        why = _point_violation(world, getattr(world, key))
        if why is not None:
            raise WorldError(f"{key}: {why}")
    gap = world.straight_line_m
    if not gap > MIN_START_GOAL_M:
        raise WorldError(
            f"goal: must be more than {MIN_START_GOAL_M} m from start (the default goal "
            f"tolerance), got {gap:.6g} m"
        )


def _validate_bounds(world: CylinderWorld) -> None:
    d = world.dim
    if d not in (2, 3):
        raise WorldError(f"bounds.low: must have 2 or 3 coordinates, got {d}")
    if len(world.high) != d:
        raise WorldError(f"bounds.high: must have {d} coordinates like bounds.low")
    for key, v in (("bounds.low", world.low), ("bounds.high", world.high)):
        for i in range(d):
            _check_length(v[i], f"{key}[{i}]")
    for i in range(d):
        if not world.low[i] < world.high[i]:
            raise WorldError(
                f"bounds: low[{i}] = {world.low[i]} must be below high[{i}] = {world.high[i]}"
            )


def _validate_cylinders(world: CylinderWorld) -> None:
    """Radii > 0, finite bounded numbers, ``z_min < z_max`` (3-D); vectorised."""
    if not world.cylinders:
        return
    c = world.cylinder_rows
    fields = ("x", "y", "radius", "z_min", "z_max")[: 5 if world.dim == 3 else 3]
    cols = c[:, : len(fields)]
    with np.errstate(invalid="ignore"):
        bad = ~(np.isfinite(cols) & (np.abs(cols) <= MAX_COORDINATE_M))
        if bad.any():
            k, j = (int(v) for v in np.argwhere(bad)[0])
            _check_length(float(cols[k, j]), f"cylinders[{k}].{fields[j]}")
        bad_r = np.flatnonzero(~(c[:, 2] > 0))
        if bad_r.size:
            k = int(bad_r[0])
            raise WorldError(f"cylinders[{k}].radius: must be > 0, got {c[k, 2]}")
        if world.dim == 3:
            bad_z = np.flatnonzero(~(c[:, 3] < c[:, 4]))
            if bad_z.size:
                k = int(bad_z[0])
                raise WorldError(
                    f"cylinders[{k}]: z_min = {c[k, 3]} must be below z_max = {c[k, 4]}"
                )


def check_goal_tolerance(world: CylinderWorld, goal_tolerance: float) -> float:
    """Return ``goal_tolerance`` (m) if it is usable with ``world``; else :class:`WorldError`.

    It must be finite, > 0 and below the start-goal distance: a start inside the goal
    region would be "solved" before planning starts.
    """
    tol = float(goal_tolerance)
    if not (math.isfinite(tol) and tol > 0):
        raise WorldError(f"goal_tolerance: must be a positive number, got {goal_tolerance}")
    gap = world.straight_line_m
    if not tol < gap:
        raise WorldError(
            f"goal_tolerance: must be below the start-goal distance {gap:.6g} m of world "
            f"{world.name!r}, got {tol:g} m"
        )
    return tol


# --------------------------------------------------------------------------- JSON


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise WorldError(f"{where}: must be a number, got {type(value).__name__}")
    try:
        v = float(value)
    except OverflowError:  # an integer beyond the float range (JSON allows any length)
        digits = int(value.bit_length() * math.log10(2)) + 1
        raise WorldError(f"{where}: must be finite, got an integer of {digits} digits") from None
    if not math.isfinite(v):
        raise WorldError(f"{where}: must be finite, got {value}")
    return v


def _vector(value: Any, where: str, dim: int | None = None) -> tuple[float, ...]:
    if not isinstance(value, list | tuple):
        raise WorldError(f"{where}: must be a list of numbers, got {type(value).__name__}")
    if dim is not None and len(value) != dim:
        raise WorldError(f"{where}: must have {dim} coordinates, got {len(value)}")
    if dim is None and len(value) not in (2, 3):
        raise WorldError(f"{where}: must have 2 or 3 coordinates, got {len(value)}")
    return tuple(_number(v, f"{where}[{i}]") for i, v in enumerate(value))


def _require(d: dict, key: str, where: str = "") -> Any:
    if key not in d:
        raise WorldError(f"{where}{key}: missing required key")
    return d[key]


def _cylinders(cyl_list: list, dim: int) -> list[Cylinder]:
    """The cylinders of a world file; :func:`_cylinder` per entry names any bad field.

    Well-formed lists (the usual case) are read in one pass and checked with numpy:
    per-field checks in Python took most of the load time of 100,000 cylinders.
    """
    keys = ("x", "y", "radius", "z_min", "z_max") if dim == 3 else ("x", "y", "radius")
    try:
        values = [[c[k] for k in keys] for c in cyl_list]
        if not set(map(type, chain.from_iterable(values))) <= {int, float}:
            raise TypeError("not numbers")  # bool, str, null, ...: the slow path names it
        rows = np.array(values, dtype=float).reshape(-1, len(keys))
        if not np.isfinite(rows).all():
            raise ValueError("not finite")
    except (KeyError, TypeError, ValueError, OverflowError):
        return [_cylinder(c, k, dim) for k, c in enumerate(cyl_list)]
    if dim == 3:
        return [Cylinder(*row) for row in rows.tolist()]
    return [Cylinder(x, y, r) for x, y, r in rows.tolist()]


def _cylinder(c: Any, k: int, dim: int) -> Cylinder:
    where = f"cylinders[{k}]"
    if not isinstance(c, dict):
        raise WorldError(f"{where}: must be an object, got {type(c).__name__}")
    x = _number(_require(c, "x", f"{where}."), f"{where}.x")
    y = _number(_require(c, "y", f"{where}."), f"{where}.y")
    r = _number(_require(c, "radius", f"{where}."), f"{where}.radius")
    if dim == 3:
        z_min = _number(_require(c, "z_min", f"{where}."), f"{where}.z_min")
        z_max = _number(_require(c, "z_max", f"{where}."), f"{where}.z_max")
    else:
        z_min, z_max = -math.inf, math.inf
    return Cylinder(x, y, r, z_min, z_max)


REQUIRED_KEYS = ("bounds", "cylinders", "start", "goal", "uav_radius", "safety_margin")


def world_from_dict(data: Any, *, name: str = "world") -> CylinderWorld:
    """Build and validate a world from its JSON form (module docstring)."""
    if not isinstance(data, dict):
        raise WorldError(f"world: top level must be a JSON object, got {type(data).__name__}")
    for key in REQUIRED_KEYS:
        _require(data, key)
    bounds = data["bounds"]
    if not isinstance(bounds, dict):
        raise WorldError("bounds: must be an object with keys low and high")
    low = _vector(_require(bounds, "low", "bounds."), "bounds.low")
    dim = len(low)
    high = _vector(_require(bounds, "high", "bounds."), "bounds.high", dim)
    start = _vector(data["start"], "start", dim)
    goal = _vector(data["goal"], "goal", dim)
    uav_radius = _number(data["uav_radius"], "uav_radius")
    safety_margin = _number(data["safety_margin"], "safety_margin")
    cyl_list = data["cylinders"]
    if not isinstance(cyl_list, list):
        raise WorldError(f"cylinders: must be a list, got {type(cyl_list).__name__}")
    if len(cyl_list) > MAX_CYLINDERS:
        raise WorldError(f"cylinders: at most {MAX_CYLINDERS} cylinders, got {len(cyl_list)}")
    with paused_gc():
        cylinders = _cylinders(cyl_list, dim)
    wname = data.get("name", name)
    if not isinstance(wname, str) or not wname:
        raise WorldError("name: must be a non-empty string")
    seed = data.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise WorldError(f"seed: must be an integer or null, got {type(seed).__name__}")
    if seed is not None and not 0 <= seed <= MAX_SEED:
        raise WorldError(f"seed: must be in [0, {MAX_SEED}] or null")
    extra = {k: v for k, v in data.items() if k not in REQUIRED_KEYS and k not in ("name", "seed")}
    world = CylinderWorld(
        low=low,
        high=high,
        cylinders=tuple(cylinders),
        start=start,
        goal=goal,
        uav_radius=uav_radius,
        safety_margin=safety_margin,
        name=wname,
        seed=seed,
        extra=extra,
    )
    validate_world(world)
    return world


def world_to_dict(world: CylinderWorld) -> dict[str, Any]:
    """The JSON form (module docstring). Floats are written in full precision (round-trips
    exactly)."""
    cyl = []
    for c in world.cylinders:
        entry = {"x": c.x, "y": c.y, "radius": c.radius}
        if world.dim == 3:
            entry["z_min"] = c.z_min
            entry["z_max"] = c.z_max
        cyl.append(entry)
    out: dict[str, Any] = {
        "name": world.name,
        "seed": world.seed,
        "bounds": {"low": list(world.low), "high": list(world.high)},
        "cylinders": cyl,
        "start": list(world.start),
        "goal": list(world.goal),
        "uav_radius": world.uav_radius,
        "safety_margin": world.safety_margin,
    }
    for k, v in world.extra.items():
        out.setdefault(k, v)
    return out


def load_world(path: str | os.PathLike) -> CylinderWorld:
    """Read and validate a world file. Raises :class:`WorldError` on any problem."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise WorldError(f"world: file not found: {p}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise WorldError(f"world: cannot read {p}: {exc}") from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise WorldError(f"world: {p} is not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except ValueError:  # an integer literal beyond Python's digit limit (4300)
        raise WorldError(f"world: {p} holds an integer too long to be a number") from None
    except RecursionError:
        raise WorldError(f"world: {p} is nested too deeply to be a world") from None
    try:
        return world_from_dict(data, name=p.stem)
    except WorldError as exc:
        raise WorldError(f"{p.name}: {exc}") from None


def _dumps(data: dict[str, Any]) -> str:
    """JSON text with one key, and one cylinder, per line.

    An indented dump runs json's pure-Python encoder; the whole cylinder list goes through
    the C encoder in one call instead and is then split between entries (they hold only
    numbers, so ``"}, {"`` occurs nowhere else): measured 2.5 times faster on 100,000
    cylinders.
    """
    parts = []
    for key, value in data.items():
        text = json.dumps(value)
        if key == "cylinders" and value:
            text = "[\n  " + text[1:-1].replace("}, {", "},\n  {") + "\n ]"
        parts.append(f" {json.dumps(key)}: {text}")
    return "{\n" + ",\n".join(parts) + "\n}\n"


def save_world(world: CylinderWorld, path: str | os.PathLike) -> None:
    """Write ``world`` as JSON (atomically: a temporary file renamed into place)."""
    p = Path(path)
    text = _dumps(world_to_dict(world))
    tmp = p.with_name(p.name + ".tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, p)
    except BaseException:
        tmp.unlink(missing_ok=True)  # never leave a half-written file behind
        raise
