"""Collision checking against vertical cylinders: an exact analytic checker and an fcl reference.

Both checkers implement :class:`CollisionChecker`. A point ``p`` is *valid* when it is
inside the bounds and its distance to every cylinder (a solid, vertical, finite cylinder;
a disc in 2-D) is at least the world's inflation ``uav_radius + safety_margin``. A segment
is valid when every point of it is valid. *Clearance* is the distance to the nearest
obstacle surface minus the inflation: negative in collision, ``+inf`` in a world without
obstacles; bounds are not obstacles. The geometry and this convention live in
:mod:`uavbench.core.geometry`; ``docs/world.md`` records the measurements behind the
index described here.

:class:`ExactChecker` is the fast path, exact to rounding (golden sections to 1e-12 in the
segment parameter where a segment passes over or under a cap). Its index never grows
with the box's area, only with the number of cylinders:

- *validity*: a sparse hash of x-y cells (a dict from cell key to the cylinders whose
  inflated footprint touches the cell; empty cells are absent; a grid of at most
  :data:`_FLAT_CELLS` cells is a flat list instead, the fastest read). The cell edge is
  the median inflated radius; a cylinder much wider than that goes to a coarser level
  (cell edge doubled per level, up to :data:`_LEVEL_SPAN_CELLS` cells across its
  footprint), so one huge cylinder cannot fill millions of cells. A state check reads one
  cell per level; a segment check reads the cells its x-y projection touches, or screens
  all cylinders with numpy when it is very long.
- *clearance*: per x-y cell, the cylinders that can be nearest to some point of the cell
  (lower bound of the distance over the cell <= the smallest upper bound). Small worlds
  compute every cell at construction; larger ones compute a block of cells on the first
  query there, finding the candidates with a k-d tree over the cylinder centres
  (``scipy.spatial.cKDTree``, so the search never scans empty cells), and keep at most
  :data:`_MAX_NEAR_CELLS` cells. Points outside the bounds get an exact tree (or
  brute-force) search.

:class:`FCLChecker` is the independent reference built on python-fcl: a broad-phase
``DynamicAABBTreeCollisionManager`` of ``fcl.Cylinder`` objects, a sphere of radius
``inflation`` for states and a capsule of the same radius for segments (the exact swept
sphere).

Every ``is_valid`` and ``segment_valid`` call adds one to the plain int attributes
``state_checks`` and ``segment_checks``, whoever makes it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from itertools import chain
from typing import Protocol, runtime_checkable

import numpy as np

from ..core.geometry import point_distances, segment_distance, segment_distances
from .world import CylinderWorld, paused_gc

__all__ = [
    "CHECKERS",
    "CollisionChecker",
    "ExactChecker",
    "FCLChecker",
    "make_checker",
]

#: Smallest validity cell edge, m (thin cylinders with no inflation).
_MIN_CELL_M = 0.5
#: A cylinder goes to the finest level whose cell edge is at least 1/_LEVEL_SPAN_CELLS of
#: its inflated diameter (at most ~ (_LEVEL_SPAN_CELLS + 2)^2 cells per cylinder).
_LEVEL_SPAN_CELLS = 4
#: Padding of cell membership, m, plus a part relative to the coordinates' magnitude
#: (rounding of ``(x - low) / h`` at cell borders).
_CELL_PAD_M = 1e-9
_CELL_PAD_REL = 1e-13
#: A validity level with at most this many cells is a flat list (8 MB of references at
#: most: every box up to ~2 km at dense250's cell size), a larger one a sparse dict.
_FLAT_CELLS = 1 << 20
#: A segment whose bounding box covers at most this many cells reads them all (cheaper
#: than walking the cells its projection touches).
_BOX_CELLS = 4
#: A segment crossing more than _WALK_MAX_CELLS + (cylinders of the level) / _WALK_PER_CYL
#: cells is screened against all of the level's cylinders with numpy instead, so a check
#: never costs more than O(n), however long the segment and however large the box.
#: Measured: a walked cell costs as much as ~150 screened cylinders; the threshold leaves
#: a factor ~2 for walks, which stop at their first contact.
_WALK_MAX_CELLS = 64
_WALK_PER_CYL = 64
#: Clearance cells are at least this fraction of the mean spacing between cylinders
#: (sqrt(area / n)): bigger cells in sparse worlds, where candidate lists stay short.
_NEAR_CELL_SPACING = 1.0 / 3.0
#: Clearance cells are all computed at construction when there are at most this many
#: cells and cells x cylinders is at most _EAGER_PAIRS (plain numpy, no k-d tree).
_EAGER_CELLS = 65_536
_EAGER_PAIRS = 1 << 22
#: (cell, cylinder) pairs per numpy chunk while computing clearance cells (cache-sized:
#: 2**16 built dense250's cells in half the time of 2**20).
_CHUNK_PAIRS = 1 << 16
#: Lazily computed clearance cells come in blocks of _NEAR_BLOCK x _NEAR_BLOCK cells.
_NEAR_BLOCK = 8
#: At most this many cached clearance cells (about 40 MB); the cache is emptied beyond.
_MAX_NEAR_CELLS = 1 << 18
#: Nearest centres asked of the k-d tree for a first upper bound on the distance.
_TREE_K = 8
#: Up to this many cylinders, exact searches outside the cells scan all of them (numpy).
_BRUTE_MAX = 1024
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
        """Minimum clearance over a polyline, m (exact: segment-wise closest approach)."""
        pts = list(points)
        if len(pts) == 1:
            return self.clearance(pts[0])
        return min(self.segment_clearance(a, b) for a, b in zip(pts[:-1], pts[1:], strict=True))


# --------------------------------------------------------------------------- exact checker


class ExactChecker(_Counted):
    """Exact analytic checker with a sparse x-y cell index (see module docstring).

    Parameters
    ----------
    world : CylinderWorld
    cell_size : float, optional
        Validity cell edge, metres. Default: the median inflated radius of the obstacles
        (on ``dense250``, 2.27 m: inside the flat optimum that
        ``benchmarks/bench_collision.py`` sweeps, where 1 m cells are clearly slower).

    Attributes
    ----------
    state_checks, segment_checks : int
        Calls of :meth:`is_valid` and :meth:`segment_valid` (plain attributes: reading
        them costs one attribute load).
    """

    def __init__(self, world: CylinderWorld, cell_size: float | None = None) -> None:
        super().__init__()
        self.world = world
        self.dim = world.dim
        self.inflation = R = world.inflation
        rows = np.array(world.cylinder_rows, dtype=float).reshape(-1, 5)
        self._rows = rows
        n = len(rows)
        reach = rows[:, 2] + R
        if cell_size is None:
            cell_size = max(_MIN_CELL_M, float(np.median(reach))) if n else 1.0
        if not (math.isfinite(cell_size) and cell_size > 0):
            raise ValueError(f"cell_size: must be a positive number of metres, got {cell_size}")
        self.cell_size = float(cell_size)
        lo, hi = world.low, world.high
        self._lo = tuple(float(v) for v in lo)
        self._hi = tuple(float(v) for v in hi)
        scale = max(1.0, *(abs(v) for v in self._lo + self._hi))
        self._pad = _CELL_PAD_M + _CELL_PAD_REL * scale
        with paused_gc():
            self._build_index(rows, reach)
        self.is_valid = self._make_is_valid()
        self.segment_valid = self._make_segment_valid()
        self.clearance = self._make_clearance()

    def _build_index(self, rows: np.ndarray, reach: np.ndarray) -> None:
        """The validity levels and the clearance cells (module docstring)."""
        R = self.inflation
        # per cylinder: (cx, cy, r, (r+R)^2, z_min, z_max, index); 2-D: z range +-inf
        self._cyl = [
            (x, y, r, (r + R) ** 2, z0, z1, k) for k, (x, y, r, z0, z1) in enumerate(rows.tolist())
        ]
        self._level_of = self._levels_of(reach)
        levels = [self._build_level(lv) for lv in range(int(self._level_of.max(initial=0)) + 1)]
        # levels with no cylinder in the bounds are skipped (one, possibly empty, remains);
        # a small grid becomes a flat list (the fastest read), a large one stays sparse
        self._levels = []
        for inv_h, nx, ny, cells in [lv for lv in levels if lv[3]] or levels[:1]:
            if nx * ny <= _FLAT_CELLS:
                flat: list[tuple] = [()] * (nx * ny)
                for key, cands in cells.items():
                    flat[key] = cands
                self._levels.append((inv_h, nx, ny, flat))
            else:
                self._levels.append((inv_h, nx, ny, cells))
        self._trees: list | None = None
        self._init_near_index()

    # ---- validity index (sparse hash, one per level)

    def _levels_of(self, reach: np.ndarray) -> np.ndarray:
        """Index level of each cylinder: cell edge ``cell_size * 2**level``."""
        ratio = 2.0 * reach / (_LEVEL_SPAN_CELLS * self.cell_size)
        level = np.zeros(len(reach), dtype=np.int64)
        big = ratio > 1.0
        level[big] = np.ceil(np.log2(ratio[big])).astype(np.int64)
        # log2 rounding: make sure each cylinder really fits its level
        level += 2.0 * reach > _LEVEL_SPAN_CELLS * self.cell_size * np.exp2(level)
        return level

    def _grid(self, h: float) -> tuple[int, int]:
        """Cells per axis for edge ``h``: the box, plus a spare row and column past its high
        bound, so a point on that bound (or rounded onto it) needs no clamping."""
        ex = self._hi[0] - self._lo[0]
        ey = self._hi[1] - self._lo[1]
        return math.ceil(ex / h) + 1, math.ceil(ey / h) + 1

    def _build_level(self, level: int) -> tuple[float, int, int, dict]:
        """``(1/h, nx, ny, cells)`` with ``cells[i * ny + j]`` the cylinders touching cell ij."""
        h = self.cell_size * 2.0**level
        nx, ny = self._grid(h)
        lx, ly = self._lo[0], self._lo[1]
        ks = np.flatnonzero(self._level_of == level)
        rows = self._rows[ks]
        cx, cy = rows[:, 0], rows[:, 1]
        reach = rows[:, 2] + self.inflation + self._pad
        i0 = np.floor((cx - reach - lx) / h)
        i1 = np.floor((cx + reach - lx) / h)
        j0 = np.floor((cy - reach - ly) / h)
        j1 = np.floor((cy + reach - ly) / h)
        inside = (i1 >= 0) & (i0 <= nx - 1) & (j1 >= 0) & (j0 <= ny - 1)
        ks, cx, cy, reach = ks[inside], cx[inside], cy[inside], reach[inside]
        i0 = np.clip(i0[inside], 0, nx - 1).astype(np.int64)
        i1 = np.clip(i1[inside], 0, nx - 1).astype(np.int64)
        j0 = np.clip(j0[inside], 0, ny - 1).astype(np.int64)
        j1 = np.clip(j1[inside], 0, ny - 1).astype(np.int64)
        wj = j1 - j0 + 1
        counts = (i1 - i0 + 1) * wj
        owner = np.repeat(np.arange(len(ks)), counts)
        off = np.arange(int(counts.sum())) - np.repeat(np.cumsum(counts) - counts, counts)
        ii = i0[owner] + off // wj[owner]
        jj = j0[owner] + off % wj[owner]
        # distance from the axis to each cell rectangle, horizontally
        x0 = lx + ii * h
        y0 = ly + jj * h
        dx = np.maximum(np.maximum(x0 - cx[owner], cx[owner] - (x0 + h)), 0.0)
        dy = np.maximum(np.maximum(y0 - cy[owner], cy[owner] - (y0 + h)), 0.0)
        touch = dx * dx + dy * dy <= reach[owner] ** 2
        keys = (ii * ny + jj)[touch]
        members = ks[owner[touch]]
        return 1.0 / h, nx, ny, _group(keys, members, self._cyl)

    # ---- states

    def in_bounds(self, p: Sequence[float]) -> bool:
        """True if ``p`` lies inside the world's bounds (closed box)."""
        lo, hi = self._lo, self._hi
        if self.dim == 3:
            return lo[0] <= p[0] <= hi[0] and lo[1] <= p[1] <= hi[1] and lo[2] <= p[2] <= hi[2]
        return lo[0] <= p[0] <= hi[0] and lo[1] <= p[1] <= hi[1]

    def is_valid(self, p: Sequence[float]) -> bool:
        """Exact validity of one state (anything indexable: tuple, array, OMPL state).

        Replaced per instance by a closure over the index (see ``_make_is_valid``); this
        definition documents the interface.
        """
        raise NotImplementedError  # pragma: no cover - always shadowed in __init__

    def _make_is_valid(self):  # noqa: C901 (one flat closure per call: measured faster)
        """Build the state check as a closure: constants in cells, not attribute loads.

        Measured on ``dense250`` through OMPL: ~0.1 us faster per call than the same
        code as a method, which matters at millions of calls. The distance test inlines
        :func:`uavbench.core.geometry.point_distance` in squared form, for the same reason.
        """
        lx, ly = self._lo[0], self._lo[1]
        hx, hy = self._hi[0], self._hi[1]
        three_d = self.dim == 3
        lz, hz = (self._lo[2], self._hi[2]) if three_d else (0.0, 0.0)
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

        if len(self._levels) == 1 and isinstance(self._levels[0][3], list):
            # the common case, one level small enough for a flat list: its own closure per
            # dimension, with the cell read inlined (measured ~50 ns less per call than a
            # dict lookup and a dimension test)
            ((inv_h, _nx, ny, cells),) = self._levels

            def is_valid(p) -> bool:
                me.state_checks += 1
                x = p[0]
                y = p[1]
                z = p[2]
                if not (lx <= x <= hx and ly <= y <= hy and lz <= z <= hz):
                    return False
                for cx, cy, r, rin2, zmin, zmax, _k in cells[
                    int((x - lx) * inv_h) * ny + int((y - ly) * inv_h)
                ]:
                    ddx = x - cx
                    ddy = y - cy
                    rho2 = ddx * ddx + ddy * ddy
                    if rho2 < rin2:
                        if zmin <= z <= zmax or cap_hit(rho2, r, z, zmin, zmax):
                            return False
                return True

            def is_valid_2d(p) -> bool:
                me.state_checks += 1
                x = p[0]
                y = p[1]
                if not (lx <= x <= hx and ly <= y <= hy):
                    return False
                for cx, cy, _r, rin2, _zmin, _zmax, _k in cells[
                    int((x - lx) * inv_h) * ny + int((y - ly) * inv_h)
                ]:
                    ddx = x - cx
                    ddy = y - cy
                    if ddx * ddx + ddy * ddy < rin2:
                        return False
                return True

            return is_valid if three_d else is_valid_2d

        levels = tuple((inv_h, ny, cells.__getitem__) for inv_h, _nx, ny, cells in self._levels)

        def is_valid_levels(p) -> bool:
            me.state_checks += 1
            x = p[0]
            y = p[1]
            z = p[2] if three_d else 0.0
            if not (lx <= x <= hx and ly <= y <= hy and lz <= z <= hz):
                return False
            for inv_h, ny, look in levels:
                for cx, cy, r, rin2, zmin, zmax, _k in look(
                    int((x - lx) * inv_h) * ny + int((y - ly) * inv_h)
                ):
                    ddx = x - cx
                    ddy = y - cy
                    rho2 = ddx * ddx + ddy * ddy
                    if rho2 < rin2:
                        if zmin <= z <= zmax or cap_hit(rho2, r, z, zmin, zmax):
                            return False
            return True

        return is_valid_levels

    # ---- segments

    def segment_valid(self, a: Sequence[float], b: Sequence[float]) -> bool:
        """Exact validity of the closed straight segment from ``a`` to ``b``.

        Replaced per instance by a closure over the index (``_make_segment_valid``).
        """
        raise NotImplementedError  # pragma: no cover - always shadowed in __init__

    def _make_segment_valid(self):  # noqa: C901 (a hot closure, inlined on purpose)
        lx, ly = self._lo[0], self._lo[1]
        hx, hy = self._hi[0], self._hi[1]
        three_d = self.dim == 3
        lz, hz = (self._lo[2], self._hi[2]) if three_d else (0.0, 0.0)
        R = self.inflation
        pad_m = self._pad
        levels = tuple(
            (
                *(inv_h, nx, ny, cells.__getitem__, pad_m * inv_h),
                *(self._screen_limit(lv), self._screener(lv)),
            )
            for lv, (inv_h, nx, ny, cells) in enumerate(self._levels)
        )
        walk = self._walk_cells
        me = self

        def segment_valid(a, b) -> bool:  # noqa: C901 (the per-segment hot path)
            me.segment_checks += 1
            ax = a[0]
            ay = a[1]
            bx = b[0]
            by = b[1]
            if three_d:
                az = a[2]
                bz = b[2]
            else:
                az = bz = 0.0
            # the box is convex: a segment is inside iff both ends are
            if not (
                lx <= ax <= hx
                and ly <= ay <= hy
                and lz <= az <= hz
                and lx <= bx <= hx
                and ly <= by <= hy
                and lz <= bz <= hz
            ):
                return False
            dx = bx - ax
            dy = by - ay
            dz = bz - az
            dd = dx * dx + dy * dy
            zlo = az if az < bz else bz
            zhi = bz if az < bz else az
            for inv_h, nx, ny, look, pad, screen_over, screen in levels:
                fa = (ax - lx) * inv_h
                fb = (bx - lx) * inv_h
                i0 = int((fa if fa < fb else fb) - pad)
                i1 = int((fb if fa < fb else fa) + pad)
                fa = (ay - ly) * inv_h
                fb = (by - ly) * inv_h
                j0 = int((fa if fa < fb else fb) - pad)
                j1 = int((fb if fa < fb else fa) + pad)
                i0 = i0 if i0 > 0 else 0
                j0 = j0 if j0 > 0 else 0
                i1 = i1 if i1 < nx else nx - 1
                j1 = j1 if j1 < ny else ny - 1
                # candidate lists: one cell, the few cells of the bounding box, the cells
                # the segment crosses, or (very long segments) a numpy screen of the level
                seen = None
                if i0 == i1 and j0 == j1:
                    groups = (look(i0 * ny + j0),)
                elif (i1 - i0 + 1) * (j1 - j0 + 1) <= _BOX_CELLS:
                    groups = [
                        look(i * ny + j) for i in range(i0, i1 + 1) for j in range(j0, j1 + 1)
                    ]
                    seen = set()
                elif (i1 - i0) + (j1 - j0) >= screen_over:
                    groups = (screen(ax, ay, dx, dy),)
                else:
                    groups = map(look, walk(ax, ay, bx, by, inv_h, nx, ny, pad))
                    seen = set()
                for cands in groups:
                    for cyl in cands:
                        cx, cy, r, rin2, zmin, zmax, k = cyl
                        if seen is not None:
                            if k in seen:
                                continue
                            seen.add(k)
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
                        ex = qx + t * dx
                        ey = qy + t * dy
                        if ex * ex + ey * ey >= rin2:
                            continue  # never within r + R horizontally: no contact at any z
                        if zmin <= zlo and zhi <= zmax:
                            return False  # the whole segment is within the cylinder's z-range
                        if segment_distance(ax, ay, az, dx, dy, dz, cx, cy, r, zmin, zmax) < R:
                            return False
            return True

        return segment_valid

    def _screen_limit(self, level: int) -> int:
        """Cells a segment may cross at ``level`` before a numpy screen is cheaper."""
        return _WALK_MAX_CELLS + int(np.count_nonzero(self._level_of == level)) // _WALK_PER_CYL

    def _screener(self, level: int):
        """``screen(ax, ay, dx, dy)``: the level's cylinders within reach of the segment
        horizontally (each once), by one vectorised closest-approach test."""
        ks = np.flatnonzero(self._level_of == level)
        cx, cy = self._rows[ks, 0], self._rows[ks, 1]
        reach2 = (self._rows[ks, 2] + self.inflation + self._pad) ** 2
        records = [self._cyl[k] for k in ks.tolist()]

        def screen(ax: float, ay: float, dx: float, dy: float) -> list:
            qx = ax - cx
            qy = ay - cy
            dd = dx * dx + dy * dy
            t = np.clip(-(qx * dx + qy * dy) / dd, 0.0, 1.0) if dd > 0.0 else 0.0
            ex = qx + t * dx
            ey = qy + t * dy
            return [records[k] for k in np.flatnonzero(ex * ex + ey * ey < reach2).tolist()]

        return screen

    def _walk_cells(self, ax, ay, bx, by, inv_h, nx, ny, pad):
        """Keys of every cell whose rectangle the x-y projection of the segment touches.

        A generator, column by column from the segment's lower-x end, so a blocked segment
        stops at its first hit instead of listing every cell first. ``pad`` is in cells.
        """
        lx, ly = self._lo[0], self._lo[1]
        if ax > bx:
            ax, ay, bx, by = bx, by, ax, ay
        i0 = min(max(int((ax - lx) * inv_h - pad), 0), nx - 1)
        i1 = min(max(int((bx - lx) * inv_h + pad), 0), nx - 1)
        dx = bx - ax
        slope = (by - ay) / dx if dx > 0.0 else 0.0
        h = 1.0 / inv_h
        for i in range(i0, i1 + 1):
            if i0 == i1 or dx <= 0.0:
                ya, yb = ay, by
            else:
                # y-range of the segment inside this column's x-slab
                ya = ay + (max(ax, lx + i * h) - ax) * slope
                yb = ay + (min(bx, lx + (i + 1) * h) - ax) * slope
            if ya > yb:
                ya, yb = yb, ya
            j0 = min(max(int((ya - ly) * inv_h - pad), 0), ny - 1)
            j1 = min(max(int((yb - ly) * inv_h + pad), 0), ny - 1)
            base = i * ny
            yield from range(base + j0, base + j1 + 1)

    # ---- clearance index

    def _init_near_index(self) -> None:
        """Choose the clearance cell edge and fill every cell now if the grid is small."""
        n = len(self._rows)
        # clearance candidates per cell key: a dict filled on demand, or a list of all cells
        self._near: dict[int, tuple] | list[tuple] = {}
        if n == 0:
            self._near_h = self.cell_size
            self._near_grid = (1, 1)
            return
        area = (self._hi[0] - self._lo[0]) * (self._hi[1] - self._lo[1])
        h = max(self.cell_size, _NEAR_CELL_SPACING * math.sqrt(area / n))
        self._near_h = h
        nx, ny = self._near_grid = self._grid(h)
        rows = self._rows
        if self.dim == 3:
            zlo, zhi = self._lo[2], self._hi[2]
            self._dz_max = np.maximum(np.maximum(rows[:, 3] - zlo, zhi - rows[:, 4]), 0.0)
        else:
            self._dz_max = np.zeros(n)
        self.near_lazy = not (nx * ny <= _EAGER_CELLS and nx * ny * n <= _EAGER_PAIRS)
        if not self.near_lazy:
            # every cell against every cylinder, by broadcasting, a chunk of cells at a time
            cells = np.arange(nx * ny)
            step = max(1, _CHUNK_PAIRS // n)
            for s in range(0, len(cells), step):
                c = cells[s : s + step]
                lb, ub = self._cell_bounds(c[:, None], slice(None))
                keep = lb <= ub.min(axis=1, keepdims=True) + self._pad
                ci, ki = np.nonzero(keep)  # row-major: ordered by cell, then cylinder
                self._near.update(_group(c[ci], ki, self._cyl, ordered=True))
            # every cell is known: a flat list reads fastest
            flat: list[tuple] = [()] * (nx * ny)
            for key, cands in self._near.items():
                flat[key] = cands
            self._near = flat

    def _cell_bounds(self, cell, cyl) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds (m) of the distance to cylinders ``cyl`` over clearance cells.

        Lower: horizontal distance from the cell rectangle to the cylinder. Upper: from the
        farthest corner horizontally, with the worst z over the bounds. ``cell`` (keys) and
        ``cyl`` (indices, or a slice) broadcast against each other.
        """
        h = self._near_h
        ny = self._near_grid[1]
        x0 = self._lo[0] + (cell // ny) * h
        y0 = self._lo[1] + (cell % ny) * h
        x1, y1 = x0 + h, y0 + h
        rows = self._rows
        cx, cy, r = rows[cyl, 0], rows[cyl, 1], rows[cyl, 2]
        dx = np.maximum(np.maximum(x0 - cx, cx - x1), 0.0)
        dy = np.maximum(np.maximum(y0 - cy, cy - y1), 0.0)
        lb = np.maximum(np.hypot(dx, dy) - r, 0.0)
        fx = np.maximum(np.abs(x0 - cx), np.abs(x1 - cx))
        fy = np.maximum(np.abs(y0 - cy), np.abs(y1 - cy))
        ub = np.hypot(np.maximum(np.hypot(fx, fy) - r, 0.0), self._dz_max[cyl])
        return lb, ub

    def _near_lists(
        self, cells: np.ndarray, pair_cell: np.ndarray, pair_cyl: np.ndarray
    ) -> dict[int, tuple]:
        """Clearance candidates of ``cells`` (sorted keys) from (cell, cylinder) pairs.

        For each cell: every cylinder of its pairs whose lower bound over the cell is at
        most the smallest upper bound among them (:meth:`_cell_bounds`); the pairs must
        include every cylinder that can meet that rule.
        """
        lb, ub = self._cell_bounds(pair_cell, pair_cyl)
        slot = np.searchsorted(cells, pair_cell)
        best = np.full(len(cells), np.inf)
        np.minimum.at(best, slot, ub)
        keep = lb <= best[slot] + self._pad
        out = _group(pair_cell[keep], pair_cyl[keep], self._cyl)
        for c in cells.tolist():
            out.setdefault(c, ())
        return out

    def _tree_groups(self) -> list[tuple[object, np.ndarray, float]]:
        """``(cKDTree over x-y centres, cylinder indices, largest radius)`` per size class.

        One class per validity level, so a few huge cylinders do not widen every search.
        Built on first use (importing scipy.spatial costs ~0.2 s, which small worlds never
        pay).
        """
        if self._trees is None:
            from scipy.spatial import cKDTree

            self._trees = []
            for level in np.unique(self._level_of).tolist():
                ks = np.flatnonzero(self._level_of == level)
                xy = self._rows[ks, :2]
                self._trees.append((cKDTree(xy), ks, float(self._rows[ks, 2].max())))
        return self._trees

    def _ball_pairs(self, centres: np.ndarray, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(query index, cylinder index) of every centre within ``radius + r_max`` of a query."""
        qs, cs = [], []
        for tree, ks, r_max in self._tree_groups():
            lists = tree.query_ball_point(centres, radius + r_max, return_sorted=False)
            sizes = np.fromiter(map(len, lists), dtype=np.int64, count=len(lists))
            found = np.fromiter(chain.from_iterable(lists), dtype=np.int64, count=int(sizes.sum()))
            qs.append(np.repeat(np.arange(len(lists)), sizes))
            cs.append(ks[found])
        return np.concatenate(qs), np.concatenate(cs)

    def _cell_pairs(self, centres: np.ndarray, half_diag: float) -> tuple[np.ndarray, np.ndarray]:
        """(cell index, cylinder index) pairs holding every clearance candidate of each cell.

        ``U``, an upper bound of the nearest-surface distance over a cell (centre ``c``),
        comes from the cell's nearest centres. A candidate's lower bound is at least its
        centre distance minus ``half_diag`` minus its radius, so every candidate has its
        centre within ``U + half_diag + r_max`` of ``c``: the nearest centres already hold
        them when the farthest of those is beyond that radius, a ball query adds the rest.
        """
        m = len(centres)
        found = []
        best = np.full(m, np.inf)
        for tree, ks, r_max in self._tree_groups():
            k = min(_TREE_K, len(ks))
            d, idx = tree.query(centres, k=k)
            d = np.asarray(d).reshape(m, k)
            idx = ks[np.asarray(idx).reshape(m, k)]
            ub = np.hypot(np.maximum(d + half_diag - self._rows[idx, 2], 0.0), self._dz_max[idx])
            best = np.minimum(best, ub.min(axis=1))
            found.append((tree, ks, r_max, d, idx))
        qs, cs = [], []
        for tree, ks, r_max, d, idx in found:
            need = best + half_diag + r_max + self._pad
            enough = (d[:, -1] > need) | (d.shape[1] == len(ks))
            q, col = np.nonzero(enough[:, None] & (d <= need[:, None]))
            qs.append(q)
            cs.append(idx[q, col])
            rest = np.flatnonzero(~enough)
            if rest.size:
                lists = tree.query_ball_point(centres[rest], need[rest], return_sorted=False)
                sizes = np.fromiter(map(len, lists), dtype=np.int64, count=len(lists))
                flat = np.fromiter(
                    chain.from_iterable(lists), dtype=np.int64, count=int(sizes.sum())
                )
                qs.append(rest[np.repeat(np.arange(len(lists)), sizes)])
                cs.append(ks[flat])
        return np.concatenate(qs), np.concatenate(cs)

    def _fill_near(self, key: int) -> tuple:
        """Compute the block of clearance cells around cell ``key``; return that cell's list."""
        nx, ny = self._near_grid
        i, j = divmod(key, ny)
        i0 = i - i % _NEAR_BLOCK
        j0 = j - j % _NEAR_BLOCK
        ii = np.arange(i0, min(i0 + _NEAR_BLOCK, nx))
        jj = np.arange(j0, min(j0 + _NEAR_BLOCK, ny))
        cells = (ii[:, None] * ny + jj[None, :]).ravel()
        h = self._near_h
        centres = np.column_stack(
            [self._lo[0] + (cells // ny + 0.5) * h, self._lo[1] + (cells % ny + 0.5) * h]
        )
        q, pair_cyl = self._cell_pairs(centres, h * math.sqrt(0.5))
        if len(self._near) + len(cells) > _MAX_NEAR_CELLS:
            self._near.clear()
        with paused_gc():
            self._near.update(self._near_lists(cells, cells[q], pair_cyl))
        return self._near[key]

    def _distance_anywhere(self, x: float, y: float, z: float) -> float:
        """Exact distance (m) to the nearest obstacle surface, for any point."""
        n = len(self._rows)
        if n == 0:
            return math.inf
        p = np.array([[x, y, z]])
        if n <= _BRUTE_MAX:
            return float(point_distances(p, self._rows).min())
        # nearest centres give an upper bound; every closer surface has its centre within
        # that bound plus its radius
        best = math.inf
        for tree, ks, _r_max in self._tree_groups():
            _d, idx = tree.query(p[0, :2], k=min(_TREE_K, len(ks)))
            rows = self._rows[ks[np.atleast_1d(idx)]]
            best = min(best, float(point_distances(p, rows).min()))
        _q, cand = self._ball_pairs(p[:, :2], np.array([best + self._pad]))
        return float(point_distances(p, self._rows[cand]).min())

    # ---- clearance

    def clearance(self, p: Sequence[float]) -> float:
        """Distance to the nearest obstacle surface minus the inflation, metres (exact).

        ``+inf`` in a world without obstacles. Replaced per instance by a closure
        (``_make_clearance``), like ``is_valid``.
        """
        raise NotImplementedError  # pragma: no cover - always shadowed in __init__

    def _make_clearance(self):
        R = self.inflation
        inf = math.inf
        if not self._cyl:

            def clearance_free(p) -> float:
                return inf

            return clearance_free

        lx, ly = self._lo[0], self._lo[1]
        hx, hy = self._hi[0], self._hi[1]
        three_d = self.dim == 3
        lz, hz = (self._lo[2], self._hi[2]) if three_d else (0.0, 0.0)
        inv_h = 1.0 / self._near_h
        nx, ny = self._near_grid
        near = self._near
        fill = self._fill_near
        anywhere = self._distance_anywhere
        hypot = math.hypot

        def clearance(p) -> float:
            x = p[0]
            y = p[1]
            z = p[2] if three_d else 0.0
            if not (lx <= x <= hx and ly <= y <= hy and lz <= z <= hz):
                return anywhere(x, y, z) - R
            i = int((x - lx) * inv_h)
            j = int((y - ly) * inv_h)
            key = i * ny + j
            try:
                cands = near[key]
            except KeyError:  # lazy cells, first query here: costs far more than the raise
                cands = fill(key)
            best = inf
            # uavbench.core.geometry.point_distance, inlined (one call less per cylinder)
            for cx, cy, r, _rin2, zmin, zmax, _k in cands:
                d = hypot(x - cx, y - cy) - r
                if d < 0.0:
                    d = 0.0
                if not (zmin <= z <= zmax):
                    d = hypot(d, zmin - z if z < zmin else z - zmax)
                if d < best:
                    best = d
            return best - R

        return clearance

    def segment_clearance(self, a: Sequence[float], b: Sequence[float]) -> float:
        """Minimum clearance along the segment, metres (exact; ``+inf`` without obstacles).

        Up to a thousand cylinders, all of them; beyond, only those whose centre lies
        within (the end points' nearest-surface distance + the largest radius) of the
        segment, found with the k-d trees.
        """
        n = len(self._rows)
        if n == 0:
            return math.inf
        a3 = _as3(a, self.dim)
        b3 = _as3(b, self.dim)
        if n <= _BRUTE_MAX:
            rows = self._rows
        else:
            upper = min(self.clearance(a), self.clearance(b)) + self.inflation
            mid = 0.5 * (a3 + b3)
            half = 0.5 * float(np.hypot(b3[0] - a3[0], b3[1] - a3[1]))
            _q, cand = self._ball_pairs(mid[None, :2], np.array([upper + half + self._pad]))
            rows = self._rows[cand]
        return float(segment_distances(a3, b3, rows).min()) - self.inflation


class _SparseCells(dict):
    """Cell key -> cylinders; a missing (empty) cell reads as ``()``."""

    def __missing__(self, key: int) -> tuple:
        return ()


def _group(
    keys: np.ndarray, members: np.ndarray, records: list, *, ordered: bool = False
) -> _SparseCells:
    """``{key: tuple of records[m] for the members of key, in index order}``.

    ``ordered``: the pairs are already sorted by key, then member.
    """
    if len(keys) == 0:
        return _SparseCells()
    if not ordered:
        order = np.lexsort((members, keys))
        keys = keys[order]
        members = members[order]
    recs = [records[m] for m in members.tolist()]
    uniq, first = np.unique(keys, return_index=True)
    ends = first[1:].tolist() + [len(keys)]
    return _SparseCells(
        (key, tuple(recs[s:e]))
        for key, s, e in zip(uniq.tolist(), first.tolist(), ends, strict=True)
    )


def _as3(p: Sequence[float], dim: int) -> np.ndarray:
    if dim == 3:
        return np.array([p[0], p[1], p[2]], dtype=float)
    return np.array([p[0], p[1], 0.0], dtype=float)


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
