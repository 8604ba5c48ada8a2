"""The dense-cylinder world: vertical cylinders (3-D) or circles (2-D) in an axis-aligned box.

A world is pure data. Validity rules (SPEC §1): a state is invalid when it lies outside
the bounds or its distance to any cylinder's surface is below
``uav_radius + safety_margin`` (the *inflation*). Cylinders are solid and vertical,
spanning ``z_min..z_max``; in 2-D they are circles and ``z`` is absent.

World files are JSON with the required keys of SPEC §1::

    {"bounds": {"low": [x, y, z], "high": [x, y, z]},
     "cylinders": [{"x": .., "y": .., "radius": .., "z_min": .., "z_max": ..}, ...],
     "start": [x, y, z], "goal": [x, y, z],
     "uav_radius": 0.25, "safety_margin": 0.5}

2-D worlds use 2-vectors and may omit ``z_min``/``z_max``. Extra keys are allowed and
preserved (``name``, ``seed`` and anything else under ``extra``).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "DEFAULT_2D_SEED",
    "DEFAULT_3D_SEED",
    "Cylinder",
    "CylinderWorld",
    "WorldError",
    "default_world",
    "generate_world",
    "load_world",
    "resolve_world",
    "save_world",
    "world_from_dict",
    "world_to_dict",
]

#: World seed of ``dense250``. Chosen by ``benchmarks/choose_default_seed.py``: the
#: smallest seed whose straight start-goal segment is blocked and whose best path
#: (InformedRRTstar, 5 s, best of 3 planner seeds) is at least 3 % longer than the straight line,
#: so that the default world needs a real detour. See the README's "Default world".
DEFAULT_3D_SEED = 6
#: World seed of ``dense2d`` (same rule, 2-D generator).
DEFAULT_2D_SEED = 0

#: Paper §4 world: 100 x 100 x 30 m, 250 cylinders; radii and start/goal are SPEC §1 decisions.
DENSE3D = {
    "low": (0.0, 0.0, 0.0),
    "high": (100.0, 100.0, 30.0),
    "n_cylinders": 250,
    "radius_range_m": (1.0, 2.0),
    "start": (10.0, 10.0, 5.0),
    "goal": (75.0, 75.0, 25.0),
    "keep_clear_m": 4.0,
}
#: Paper Table 1 world (2-D): SPEC §1 decisions.
DENSE2D = {
    "low": (0.0, 0.0),
    "high": (30.0, 30.0),
    "n_cylinders": 60,
    "radius_range_m": (0.6, 1.2),
    "start": (3.0, 3.0),
    "goal": (20.0, 20.0),
    "keep_clear_m": 2.0,
}
UAV_RADIUS_M = 0.25  # SPEC §1 (not given in the paper)
SAFETY_MARGIN_M = 0.5  # paper §4: minimum safety distance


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


def generate_world(
    seed: int,
    n_cylinders: int | None = None,
    dim: int = 3,
    *,
    name: str | None = None,
) -> CylinderWorld:
    """Generate a dense-cylinder world (SPEC §1).

    Radii are uniform in the preset's range, centres uniform over the x-y bounds, and a
    centre is rejected (and redrawn) if it lies within ``radius + keep_clear_m`` of the
    start or goal in x-y. 3-D cylinders are full height (``z_min = low_z``,
    ``z_max = high_z``). Deterministic for a given ``(seed, n_cylinders, dim)``.

    Parameters
    ----------
    seed : int
        Generator seed (``numpy.random.default_rng``).
    n_cylinders : int, optional
        Number of obstacles; default 250 in 3-D, 60 in 2-D.
    dim : {2, 3}
    """
    if dim not in (2, 3):
        raise WorldError(f"dim: must be 2 or 3, got {dim!r}")
    preset = DENSE3D if dim == 3 else DENSE2D
    n = preset["n_cylinders"] if n_cylinders is None else int(n_cylinders)
    if n < 0:
        raise WorldError(f"cylinders: count must be >= 0, got {n}")
    if int(seed) < 0:
        raise WorldError(f"seed: must be >= 0, got {seed}")
    rng = np.random.default_rng(int(seed))
    low, high = preset["low"], preset["high"]
    r_lo, r_hi = preset["radius_range_m"]
    start, goal = preset["start"], preset["goal"]
    keep = preset["keep_clear_m"]
    cylinders: list[Cylinder] = []
    attempts = 0
    while len(cylinders) < n:
        attempts += 1
        if attempts > 1000 * max(n, 1):
            raise WorldError(f"cylinders: cannot place {n} cylinders away from start and goal")
        r = float(rng.uniform(r_lo, r_hi))
        x = float(rng.uniform(low[0], high[0]))
        y = float(rng.uniform(low[1], high[1]))
        if math.hypot(x - start[0], y - start[1]) < r + keep:
            continue
        if math.hypot(x - goal[0], y - goal[1]) < r + keep:
            continue
        if dim == 3:
            cylinders.append(Cylinder(x, y, r, float(low[2]), float(high[2])))
        else:
            cylinders.append(Cylinder(x, y, r))
    if name is None:
        name = f"dense{n}_s{seed}" if dim == 3 else f"dense2d{n}_s{seed}"
    world = CylinderWorld(
        low=tuple(float(v) for v in low),
        high=tuple(float(v) for v in high),
        cylinders=tuple(cylinders),
        start=tuple(float(v) for v in start),
        goal=tuple(float(v) for v in goal),
        uav_radius=UAV_RADIUS_M,
        safety_margin=SAFETY_MARGIN_M,
        name=name,
        seed=int(seed),
    )
    validate_world(world)
    return world


def default_world(name: str = "dense250") -> CylinderWorld:
    """The built-in worlds: ``dense250`` (3-D, SPEC §1) and ``dense2d`` (2-D)."""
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
    infl = world.inflation
    for k, c in enumerate(world.cylinders):
        dr = max(0.0, math.hypot(p[0] - c.x, p[1] - c.y) - c.radius)
        dz = 0.0 if world.dim == 2 else max(0.0, c.z_min - p[2], p[2] - c.z_max)
        d = math.hypot(dr, dz)
        if d < infl:
            return (
                f"collides with cylinder {k} (distance {d:.3f} m to its surface is below "
                f"uav_radius + safety_margin = {infl:.3f} m)"
            )
    return None


def validate_world(world: CylinderWorld) -> None:
    """Raise :class:`WorldError` naming the field if ``world`` is inconsistent."""
    d = world.dim
    if d not in (2, 3):
        raise WorldError(f"bounds.low: must have 2 or 3 coordinates, got {d}")
    if len(world.high) != d:
        raise WorldError(f"bounds.high: must have {d} coordinates like bounds.low")
    for i in range(d):
        if not world.low[i] < world.high[i]:
            raise WorldError(
                f"bounds: low[{i}] = {world.low[i]} must be below high[{i}] = {world.high[i]}"
            )
    for key in ("start", "goal"):
        v = getattr(world, key)
        if len(v) != d:
            raise WorldError(f"{key}: must have {d} coordinates (the bounds' dimension)")
    if not world.uav_radius >= 0:
        raise WorldError(f"uav_radius: must be >= 0, got {world.uav_radius}")
    if not world.safety_margin >= 0:
        raise WorldError(f"safety_margin: must be >= 0, got {world.safety_margin}")
    for k, c in enumerate(world.cylinders):
        if not c.radius > 0:
            raise WorldError(f"cylinders[{k}].radius: must be > 0, got {c.radius}")
        if d == 3 and not c.z_min < c.z_max:
            raise WorldError(f"cylinders[{k}]: z_min = {c.z_min} must be below z_max = {c.z_max}")
    for key in ("start", "goal"):
        why = _point_violation(world, getattr(world, key))
        if why is not None:
            raise WorldError(f"{key}: {why}")


# --------------------------------------------------------------------------- JSON


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise WorldError(f"{where}: must be a number, got {type(value).__name__}")
    v = float(value)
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


REQUIRED_KEYS = ("bounds", "cylinders", "start", "goal", "uav_radius", "safety_margin")


def world_from_dict(data: Any, *, name: str = "world") -> CylinderWorld:
    """Build and validate a world from the JSON schema of SPEC §1."""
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
    cylinders = []
    for k, c in enumerate(cyl_list):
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
        cylinders.append(Cylinder(x, y, r, z_min, z_max))
    wname = data.get("name", name)
    if not isinstance(wname, str) or not wname:
        raise WorldError("name: must be a non-empty string")
    seed = data.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int)):
        raise WorldError(f"seed: must be an integer or null, got {type(seed).__name__}")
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
    """The JSON form (SPEC §1). Floats are written in full precision (round-trips exactly)."""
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
    try:
        return world_from_dict(data, name=p.stem)
    except WorldError as exc:
        raise WorldError(f"{p.name}: {exc}") from None


def save_world(world: CylinderWorld, path: str | os.PathLike) -> None:
    """Write ``world`` as JSON (atomically: a temporary file renamed into place)."""
    p = Path(path)
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(json.dumps(world_to_dict(world), indent=1) + "\n", encoding="utf-8")
    os.replace(tmp, p)
