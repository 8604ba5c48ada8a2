"""Collision checking against vertical cylinders: an exact analytic checker and an fcl reference.

Both checkers implement :class:`CollisionChecker`. A point ``p`` is *valid* when it is
inside the bounds and its distance to every cylinder (a solid, vertical, finite cylinder;
a disc in 2-D) is at least the world's inflation ``uav_radius + safety_margin``. A segment
is valid when every point of it is valid. *Clearance* is the distance to the nearest
obstacle surface minus the inflation (negative in collision; obstacles only, bounds are
not obstacles).

:class:`ExactChecker` is the fast path. The distance from a point to a vertical cylinder
is ``hypot(max(0, rho - r), dz)`` with ``rho`` the horizontal distance to the axis and
``dz`` the distance outside ``[z_min, z_max]``. For a segment ``A + t D``, ``rho(t)^2`` is
a quadratic in ``t`` and ``z(t)`` is linear, so the closest approach inside the cylinder's
z-range is closed form; only where the segment passes above or below a cylinder's cap
(the rounded edge of the inflated shape) is a 1-D convex minimisation needed (the
distance from a line to a convex set is convex in ``t``), solved by golden section to
``_T_TOL``. A uniform grid over x-y holds, per cell, the cylinders whose inflated
footprint touches the cell (for validity) and the cylinders that can be nearest to some
point of the cell (for clearance), so checks touch a handful of cylinders.

:class:`FCLChecker` is the independent reference built on python-fcl: a broad-phase
``DynamicAABBTreeCollisionManager`` of ``fcl.Cylinder`` objects, a sphere of radius
``inflation`` for states and a capsule of the same radius for segments (the exact swept
sphere).

Every call is counted (``state_checks``, ``segment_checks``), whoever makes it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from .world import CylinderWorld

__all__ = [
    "CHECKERS",
    "CollisionChecker",
    "ExactChecker",
    "FCLChecker",
    "make_checker",
]

#: Golden-section tolerance in the segment parameter t (segments up to ~1 km: < 1e-9 m).
_T_TOL = 1e-12
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
#: Golden-section steps that shrink [0, 1] below _T_TOL.
_GOLDEN_STEPS = math.ceil(math.log(_T_TOL) / math.log(_GOLDEN))
#: Padding (m) when mapping a segment onto grid cells, against rounding at cell borders.
_CELL_PAD = 1e-9
#: Sampling step (m) of the fcl reference's segment clearance before refinement.
_FCL_SAMPLE_M = 0.05


@runtime_checkable
class CollisionChecker(Protocol):
    """What planners' adapters, trajectory validation and benchmarks use."""

    world: CylinderWorld
    state_checks: int
    segment_checks: int

    def is_valid(self, p: Sequence[float]) -> bool: ...

    def segment_valid(self, a: Sequence[float], b: Sequence[float]) -> bool: ...

    def clearance(self, p: Sequence[float]) -> float: ...

    def segment_clearance(self, a: Sequence[float], b: Sequence[float]) -> float: ...

    def reset_counters(self) -> None: ...


class _Counted:
    """Counters and whole-path helpers shared by the checkers."""

    world: CylinderWorld

    def __init__(self) -> None:
        self.state_checks = 0
        self.segment_checks = 0

    def reset_counters(self) -> None:
        self.state_checks = 0
        self.segment_checks = 0

    def counters(self) -> dict[str, int]:
        return {"state_checks": self.state_checks, "segment_checks": self.segment_checks}

    def path_valid(self, points: Sequence[Sequence[float]]) -> bool:
        """True if every vertex and every straight segment between them is valid."""
        pts = list(points)
        if not pts:
            return False
        if not all(self.is_valid(p) for p in pts):
            return False
        return all(self.segment_valid(a, b) for a, b in zip(pts[:-1], pts[1:], strict=True))

    def path_clearance(self, points: Sequence[Sequence[float]]) -> float:
        """Minimum clearance over a polyline (exact: segment-wise closest approach)."""
        pts = list(points)
        if len(pts) == 1:
            return self.clearance(pts[0])
        return min(self.segment_clearance(a, b) for a, b in zip(pts[:-1], pts[1:], strict=True))


# --------------------------------------------------------------------------- exact checker


class ExactChecker(_Counted):
    """Exact analytic checker with a uniform x-y grid index (see module docstring).

    Parameters
    ----------
    world : CylinderWorld
    cell_size : float, optional
        Grid cell edge, metres. Default: the inflated radius of a typical obstacle
        (measured fastest on ``dense250``; see ``benchmarks/bench_collision.py``).
    """

    def __init__(self, world: CylinderWorld, cell_size: float | None = None) -> None:
        super().__init__()
        self.world = world
        self.dim = world.dim
        self.inflation = R = world.inflation
        arr = world.arrays()
        self._arr = arr
        n = len(world.cylinders)
        if cell_size is None:
            mean_r = float(arr["r"].mean()) if n else 1.0
            cell_size = max(0.5, mean_r + R)
        if not cell_size > 0:
            raise ValueError(f"cell_size: must be > 0, got {cell_size}")
        self.cell_size = h = float(cell_size)
        lo, hi = world.low, world.high
        self._lo = tuple(lo)
        self._hi = tuple(hi)
        self._nx = max(1, math.ceil((hi[0] - lo[0]) / h))
        self._ny = max(1, math.ceil((hi[1] - lo[1]) / h))
        self._inv_h = 1.0 / h
        # per cylinder: (cx, cy, r, (r+R)^2, z_min, z_max, index)
        self._cyl = [
            (c.x, c.y, c.radius, (c.radius + R) ** 2, c.z_min, c.z_max, k)
            for k, c in enumerate(world.cylinders)
        ]
        self._full_height = [
            (self.dim == 2) or (c.z_min <= lo[2] and c.z_max >= hi[2]) for c in world.cylinders
        ]
        self._valid_cells = self._build_validity_cells()
        self._near_cells = self._build_clearance_cells()
        self.is_valid = self._make_is_valid()
        self.clearance = self._make_clearance()

    # ---- index construction (numpy, once per world)

    def _cell_rects(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        h, (lx, ly) = self.cell_size, self._lo[:2]
        ii, jj = np.meshgrid(np.arange(self._nx), np.arange(self._ny), indexing="ij")
        x0 = lx + ii.ravel() * h
        y0 = ly + jj.ravel() * h
        return x0, y0, x0 + h, y0 + h

    def _build_validity_cells(self) -> list[tuple]:
        x0, y0, x1, y1 = self._cell_rects()
        cells: list[list] = [[] for _ in range(x0.size)]
        a = self._arr
        reach = a["r"] + self.inflation
        for k, cyl in enumerate(self._cyl):
            # distance from the axis to each cell rectangle, horizontally
            dx = np.maximum(np.maximum(x0 - a["x"][k], a["x"][k] - x1), 0.0)
            dy = np.maximum(np.maximum(y0 - a["y"][k], a["y"][k] - y1), 0.0)
            for c in np.flatnonzero(dx * dx + dy * dy <= (reach[k] + _CELL_PAD) ** 2):
                cells[c].append(cyl)
        return [tuple(c) for c in cells]

    def _build_clearance_cells(self) -> list[tuple]:
        x0, y0, x1, y1 = self._cell_rects()
        a = self._arr
        if not self._cyl:
            return [() for _ in range(x0.size)]
        cx, cy, r = a["x"][None, :], a["y"][None, :], a["r"][None, :]
        X0, Y0, X1, Y1 = (v[:, None] for v in (x0, y0, x1, y1))
        # lower bound: horizontal distance from the cell rectangle to the cylinder
        dx = np.maximum(np.maximum(X0 - cx, cx - X1), 0.0)
        dy = np.maximum(np.maximum(Y0 - cy, cy - Y1), 0.0)
        lb = np.maximum(np.hypot(dx, dy) - r, 0.0)
        # upper bound: farthest corner horizontally, worst z over the bounds
        fx = np.maximum(np.abs(X0 - cx), np.abs(X1 - cx))
        fy = np.maximum(np.abs(Y0 - cy), np.abs(Y1 - cy))
        if self.dim == 3:
            zlo, zhi = self._lo[2], self._hi[2]
            dzmax = np.maximum(np.maximum(a["z_min"] - zlo, zhi - a["z_max"]), 0.0)[None, :]
        else:
            dzmax = 0.0
        ub = np.hypot(np.maximum(np.hypot(fx, fy) - r, 0.0), dzmax)
        best_ub = ub.min(axis=1, keepdims=True)
        mask = lb <= best_ub + _CELL_PAD
        return [tuple(self._cyl[k] for k in np.flatnonzero(row)) for row in mask]

    # ---- grid lookup

    def _segment_cells(self, ax: float, ay: float, bx: float, by: float):
        """Indices of every cell whose rectangle the x-y projection of the segment touches.

        A generator, column by column from the segment's lower-x end, so a blocked segment
        stops at its first hit instead of listing every cell first.
        """
        inv, lx, ly, nx, ny = self._inv_h, self._lo[0], self._lo[1], self._nx, self._ny
        if ax > bx:
            ax, ay, bx, by = bx, by, ax, ay
        i0 = int((ax - lx) * inv - _CELL_PAD)
        i1 = int((bx - lx) * inv + _CELL_PAD)
        i0 = min(max(i0, 0), nx - 1)
        i1 = min(max(i1, 0), nx - 1)
        dx = bx - ax
        slope = (by - ay) / dx if dx > 0.0 else 0.0
        h = self.cell_size
        for i in range(i0, i1 + 1):
            if i0 == i1 or dx <= 0.0:
                ya, yb = ay, by
            else:
                # y-range of the segment inside this column's x-slab
                ya = ay + (max(ax, lx + i * h) - ax) * slope
                yb = ay + (min(bx, lx + (i + 1) * h) - ax) * slope
            if ya > yb:
                ya, yb = yb, ya
            j0 = min(max(int((ya - ly) * inv - _CELL_PAD), 0), ny - 1)
            j1 = min(max(int((yb - ly) * inv + _CELL_PAD), 0), ny - 1)
            base = i * ny
            yield from range(base + j0, base + j1 + 1)

    # ---- states

    def in_bounds(self, p: Sequence[float]) -> bool:
        lo, hi = self._lo, self._hi
        if self.dim == 3:
            return lo[0] <= p[0] <= hi[0] and lo[1] <= p[1] <= hi[1] and lo[2] <= p[2] <= hi[2]
        return lo[0] <= p[0] <= hi[0] and lo[1] <= p[1] <= hi[1]

    def is_valid(self, p: Sequence[float]) -> bool:
        """Exact validity of one state (anything indexable: tuple, array, OMPL state).

        Replaced per instance by a closure over the grid (see ``_make_is_valid``); this
        definition documents the interface.
        """
        raise NotImplementedError  # pragma: no cover - always shadowed in __init__

    def _make_is_valid(self):
        """Build the state check as a closure: constants in cells, not attribute loads.

        Measured on ``dense250`` through OMPL: ~0.1 us faster per call than the same
        code as a method, which matters at millions of calls.
        """
        lx, ly = self._lo[0], self._lo[1]
        hx, hy = self._hi[0], self._hi[1]
        inv_h, nx, ny = self._inv_h, self._nx, self._ny
        cells = self._valid_cells
        R = self.inflation
        R2 = R * R
        sqrt = math.sqrt
        me = self

        def cap_hit(rho2: float, r: float, z: float, zmin: float, zmax: float) -> bool:
            # above or below the cap: distance to the rounded edge of the inflated shape
            dz = zmin - z if z < zmin else z - zmax
            if dz >= R:
                return False
            dr = sqrt(rho2) - r
            return dr <= 0.0 or dr * dr + dz * dz < R2

        if self.dim == 3:
            lz, hz = self._lo[2], self._hi[2]

            def is_valid(p) -> bool:
                me.state_checks += 1
                x = p[0]
                y = p[1]
                z = p[2]
                if not (lx <= x <= hx and ly <= y <= hy and lz <= z <= hz):
                    return False
                i = int((x - lx) * inv_h)
                j = int((y - ly) * inv_h)
                for cx, cy, r, rin2, zmin, zmax, _k in cells[
                    (i if i < nx else nx - 1) * ny + (j if j < ny else ny - 1)
                ]:
                    ddx = x - cx
                    ddy = y - cy
                    rho2 = ddx * ddx + ddy * ddy
                    if rho2 < rin2:
                        if zmin <= z <= zmax or cap_hit(rho2, r, z, zmin, zmax):
                            return False
                return True

        else:

            def is_valid(p) -> bool:
                me.state_checks += 1
                x = p[0]
                y = p[1]
                if not (lx <= x <= hx and ly <= y <= hy):
                    return False
                i = int((x - lx) * inv_h)
                j = int((y - ly) * inv_h)
                for cx, cy, _r, rin2, _zmin, _zmax, _k in cells[
                    (i if i < nx else nx - 1) * ny + (j if j < ny else ny - 1)
                ]:
                    ddx = x - cx
                    ddy = y - cy
                    if ddx * ddx + ddy * ddy < rin2:
                        return False
                return True

        return is_valid

    def clearance(self, p: Sequence[float]) -> float:
        """Distance to the nearest obstacle surface minus the inflation, metres (exact).

        Replaced per instance by a closure (``_make_clearance``), like ``is_valid``.
        """
        raise NotImplementedError  # pragma: no cover - always shadowed in __init__

    def _make_clearance(self):
        lx, ly = self._lo[0], self._lo[1]
        inv_h, nx, ny = self._inv_h, self._nx, self._ny
        cells = self._near_cells
        R = self.inflation
        hypot = math.hypot
        inf = math.inf
        three_d = self.dim == 3

        def clearance(p) -> float:
            x = p[0]
            y = p[1]
            z = p[2] if three_d else 0.0
            i = int((x - lx) * inv_h)
            j = int((y - ly) * inv_h)
            i = 0 if i < 0 else (nx - 1 if i >= nx else i)
            j = 0 if j < 0 else (ny - 1 if j >= ny else j)
            best = inf
            for cx, cy, r, _rin2, zmin, zmax, _k in cells[i * ny + j]:
                d = hypot(x - cx, y - cy) - r
                if d < 0.0:
                    d = 0.0
                if not (zmin <= z <= zmax):
                    d = hypot(d, zmin - z if z < zmin else z - zmax)
                if d < best:
                    best = d
            return best - R

        return clearance

    # ---- segments

    def segment_valid(self, a: Sequence[float], b: Sequence[float]) -> bool:
        """Exact validity of the closed straight segment from ``a`` to ``b``."""
        self.segment_checks += 1
        ax = a[0]
        ay = a[1]
        bx = b[0]
        by = b[1]
        if self.dim == 3:
            az = a[2]
            bz = b[2]
        else:
            az = bz = 0.0
        # the box is convex: a segment is inside iff both ends are
        if not (self.in_bounds(a) and self.in_bounds(b)):
            return False
        dx = bx - ax
        dy = by - ay
        dz = bz - az
        dd = dx * dx + dy * dy
        cells = self._valid_cells
        idx = self._segment_cells(ax, ay, bx, by)
        # one cell (the common short segment): no duplicates to skip
        inv, lx, ly = self._inv_h, self._lo[0], self._lo[1]
        single = int((ax - lx) * inv) == int((bx - lx) * inv) and int((ay - ly) * inv) == int(
            (by - ly) * inv
        )
        seen = None if single else set()
        zlo = az if az < bz else bz
        zhi = bz if az < bz else az
        for c in idx:
            for cyl in cells[c]:
                if seen is not None:
                    k = cyl[6]
                    if k in seen:
                        continue
                    seen.add(k)
                cx, cy, r, rin2, zmin, zmax, _k = cyl
                qx = ax - cx
                qy = ay - cy
                # horizontal closest approach over t in [0, 1]
                if dd > 0.0:
                    t = -(qx * dx + qy * dy) / dd
                    if t < 0.0:
                        t = 0.0
                    elif t > 1.0:
                        t = 1.0
                else:
                    t = 0.0
                hx = qx + t * dx
                hy = qy + t * dy
                if hx * hx + hy * hy >= rin2:
                    continue  # never within r + R horizontally: no contact at any height
                if zmin <= zlo and zhi <= zmax:
                    return False  # the whole segment is within the cylinder's z-range
                if self._segment_cyl_distance(ax, ay, az, dx, dy, dz, cyl) < self.inflation:
                    return False
        return True

    def _segment_cyl_distance(
        self, ax: float, ay: float, az: float, dx: float, dy: float, dz: float, cyl: tuple
    ) -> float:
        """Minimum over t in [0, 1] of the distance from A + tD to a finite cylinder."""
        cx, cy, r, _rin2, zmin, zmax, _k = cyl
        qx = ax - cx
        qy = ay - cy
        dd = dx * dx + dy * dy
        best = math.inf
        # split [0, 1] where z(t) crosses z_min and z_max
        if self.dim == 2:
            pieces = [(0.0, 1.0, 0)]
        else:
            pieces = _z_pieces(az, dz, zmin, zmax)
        for t0, t1, side in pieces:
            if side == 0:
                # inside the z-range: horizontal distance only, closed form
                if dd > 0.0:
                    t = -(qx * dx + qy * dy) / dd
                    t = t0 if t < t0 else (t1 if t > t1 else t)
                else:
                    t = t0
                d = math.hypot(qx + t * dx, qy + t * dy) - r
                d = d if d > 0.0 else 0.0
            else:
                zc = zmin if side < 0 else zmax

                def f(t: float, zc: float = zc) -> float:
                    dr = math.hypot(qx + t * dx, qy + t * dy) - r
                    return math.hypot(dr if dr > 0.0 else 0.0, az + t * dz - zc)

                d = _golden_min(f, t0, t1)
            if d < best:
                best = d
        return best

    def segment_clearance(self, a: Sequence[float], b: Sequence[float]) -> float:
        """Minimum clearance along the segment, metres (exact; all cylinders, numpy)."""
        a3 = _as3(a, self.dim)
        b3 = _as3(b, self.dim)
        if not self._cyl:
            return math.inf
        d = _segment_distances_np(a3, b3, self._arr, self.dim)
        return float(d.min()) - self.inflation


def _z_pieces(az: float, dz: float, zmin: float, zmax: float) -> list[tuple[float, float, int]]:
    """Split t in [0, 1] into pieces below (-1), inside (0) and above (+1) [zmin, zmax]."""
    if dz == 0.0:
        side = -1 if az < zmin else (1 if az > zmax else 0)
        return [(0.0, 1.0, side)]
    ta = (zmin - az) / dz
    tb = (zmax - az) / dz
    if ta > tb:
        ta, tb = tb, ta
    # order along t: for dz > 0, below -> inside -> above; for dz < 0 the reverse
    first, last = (-1, 1) if dz > 0 else (1, -1)
    out = []
    for s0, s1, side in ((0.0, ta, first), (ta, tb, 0), (tb, 1.0, last)):
        s0 = max(s0, 0.0)
        s1 = min(s1, 1.0)
        if s1 >= s0:
            out.append((s0, s1, side))
    return out


def _golden_min(f, a: float, b: float) -> float:
    """Minimum value of a convex function on [a, b] (golden-section search to _T_TOL)."""
    fa, fb = f(a), f(b)
    best = fa if fa < fb else fb
    c = b - _GOLDEN * (b - a)
    d = a + _GOLDEN * (b - a)
    fc, fd = f(c), f(d)
    while b - a > _T_TOL:
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - _GOLDEN * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + _GOLDEN * (b - a)
            fd = f(d)
    return min(best, fc, fd)


def _as3(p: Sequence[float], dim: int) -> np.ndarray:
    if dim == 3:
        return np.array([p[0], p[1], p[2]], dtype=float)
    return np.array([p[0], p[1], 0.0], dtype=float)


def _segment_distances_np(a: np.ndarray, b: np.ndarray, arr: dict, dim: int) -> np.ndarray:
    """Distance from segment ab to every cylinder, exact to ~1e-12 m (vectorised)."""
    cx, cy, r = arr["x"], arr["y"], arr["r"]
    d = b - a
    qx, qy = a[0] - cx, a[1] - cy
    dd = d[0] ** 2 + d[1] ** 2

    def dist(t: np.ndarray) -> np.ndarray:
        dr = np.maximum(np.hypot(qx + t * d[0], qy + t * d[1]) - r, 0.0)
        if dim == 2:
            return dr
        z = a[2] + t * d[2]
        dz = np.maximum(np.maximum(arr["z_min"] - z, z - arr["z_max"]), 0.0)
        return np.hypot(dr, dz)

    n = cx.size
    if dim == 2 or np.all((arr["z_min"] <= min(a[2], b[2])) & (arr["z_max"] >= max(a[2], b[2]))):
        t = -(qx * d[0] + qy * d[1]) / dd if dd > 0 else np.zeros(n)
        return dist(np.clip(t, 0.0, 1.0))
    # general case: golden section on each cylinder's convex distance, all at once
    lo = np.zeros(n)
    hi = np.ones(n)
    c = hi - _GOLDEN * (hi - lo)
    e = lo + _GOLDEN * (hi - lo)
    fc, fe = dist(c), dist(e)
    best = np.minimum(dist(lo), dist(hi))
    for _ in range(_GOLDEN_STEPS):
        left = fc < fe
        hi = np.where(left, e, hi)
        lo = np.where(left, lo, c)
        c, e = (
            np.where(left, hi - _GOLDEN * (hi - lo), e),
            np.where(left, c, lo + _GOLDEN * (hi - lo)),
        )
        fc, fe = dist(c), dist(e)
    return np.minimum(best, np.minimum(fc, fe))


# --------------------------------------------------------------------------- fcl reference


class FCLChecker(_Counted):
    """Reference checker on python-fcl (broad-phase manager; sphere/capsule of radius R).

    2-D worlds are embedded at ``z = 0`` with cylinders taller than the world.
    """

    def __init__(self, world: CylinderWorld) -> None:
        import fcl  # lazy: only the reference needs it

        super().__init__()
        self._fcl = fcl
        self.world = world
        self.dim = world.dim
        self.inflation = world.inflation
        ext = max(h - l for l, h in zip(world.low, world.high, strict=True))
        self._objects = []
        for c in world.cylinders:
            if self.dim == 3:
                zmin, zmax = c.z_min, c.z_max
            else:
                zmin, zmax = -10.0 * ext - 10.0, 10.0 * ext + 10.0
            geom = fcl.Cylinder(c.radius, zmax - zmin)
            tf = fcl.Transform(np.array([c.x, c.y, 0.5 * (zmin + zmax)]))
            self._objects.append(fcl.CollisionObject(geom, tf))
        self._manager = fcl.DynamicAABBTreeCollisionManager()
        if self._objects:
            self._manager.registerObjects(self._objects)
        self._manager.setup()
        self._sphere = fcl.Sphere(self.inflation) if self.inflation > 0 else fcl.Sphere(1e-12)

    def _in_bounds(self, p: Sequence[float]) -> bool:
        return all(
            lo <= p[i] <= hi
            for i, (lo, hi) in enumerate(zip(self.world.low, self.world.high, strict=True))
        )

    def _sphere_obj(self, p: Sequence[float]):
        return self._fcl.CollisionObject(self._sphere, self._fcl.Transform(_as3(p, self.dim)))

    def _capsule_obj(self, a: Sequence[float], b: Sequence[float]):
        fcl = self._fcl
        a3, b3 = _as3(a, self.dim), _as3(b, self.dim)
        axis = b3 - a3
        length = float(np.linalg.norm(axis))
        if length < 1e-12:
            return self._sphere_obj(a)
        rot = _rotation_z_to(axis / length)
        radius = self.inflation if self.inflation > 0 else 1e-12
        return fcl.CollisionObject(fcl.Capsule(radius, length), fcl.Transform(rot, 0.5 * (a3 + b3)))

    def _collides(self, obj) -> bool:
        if not self._objects:
            return False
        data = self._fcl.CollisionData(request=self._fcl.CollisionRequest())
        self._manager.collide(obj, data, self._fcl.defaultCollisionCallback)
        return bool(data.result.is_collision)

    def _distance(self, obj) -> float:
        if not self._objects:
            return math.inf
        data = self._fcl.DistanceData(request=self._fcl.DistanceRequest())
        self._manager.distance(obj, data, self._fcl.defaultDistanceCallback)
        return float(data.result.min_distance)

    def is_valid(self, p: Sequence[float]) -> bool:
        self.state_checks += 1
        return self._in_bounds(p) and not self._collides(self._sphere_obj(p))

    def clearance(self, p: Sequence[float]) -> float:
        return self._distance(self._sphere_obj(p))

    def segment_valid(self, a: Sequence[float], b: Sequence[float]) -> bool:
        self.segment_checks += 1
        if not (self._in_bounds(a) and self._in_bounds(b)):
            return False
        return not self._collides(self._capsule_obj(a, b))

    def segment_clearance(self, a: Sequence[float], b: Sequence[float]) -> float:
        """Minimum over the segment of fcl's sphere distance (sampled, then Brent-refined).

        fcl's capsule-cylinder *distance* (GJK) was measured off by up to 1.5 cm, while its
        sphere-cylinder distance is exact and its capsule *collision* test agrees with
        the analytic one to within 3 mm of grazing. So clearance along a segment is
        minimised over fcl sphere distances instead: samples every 5 cm, then
        ``scipy.optimize.minimize_scalar`` around the best sample.
        """
        from scipy.optimize import minimize_scalar

        a3, b3 = _as3(a, self.dim), _as3(b, self.dim)
        length = float(np.linalg.norm(b3 - a3))
        n = max(3, math.ceil(length / _FCL_SAMPLE_M) + 1)
        ts = np.linspace(0.0, 1.0, n)

        def f(t: float) -> float:
            return self._distance(self._sphere_obj(a3 + t * (b3 - a3)))

        vals = [f(t) for t in ts]
        i = int(np.argmin(vals))
        lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, n - 1)]
        res = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
        return float(min(vals[i], res.fun))


def _rotation_z_to(u: np.ndarray) -> np.ndarray:
    """Rotation matrix taking e_z onto the unit vector u (Rodrigues)."""
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(z, u)
    s = float(np.linalg.norm(v))
    c = float(u[2])
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = v / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * (K @ K)


CHECKERS = {"exact": ExactChecker, "fcl": FCLChecker}


def make_checker(world: CylinderWorld, kind: str = "exact") -> ExactChecker | FCLChecker:
    """Collision checker strategy by name: ``exact`` (default) or ``fcl`` (reference)."""
    try:
        cls = CHECKERS[kind]
    except KeyError:
        raise ValueError(
            f"checker: unknown collision checker {kind!r} (known: {', '.join(CHECKERS)})"
        ) from None
    return cls(world)
