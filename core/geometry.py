"""Vertical-cylinder geometry and the one clearance convention of the project.

Obstacles are solid vertical cylinders: a centre ``(x, y)``, a radius ``r`` and a height
range ``[z_min, z_max]`` (in 2-D, discs: ``z_min = -inf``, ``z_max = +inf`` and every
point has ``z = 0``). Arrays of cylinders are rows ``[x, y, radius, z_min, z_max]``,
shape ``(n, 5)``, metres.

Distance
    The distance from a point ``p`` to a cylinder's surface (0 inside) is
    ``hypot(max(0, rho - r), dz)``, with ``rho`` the horizontal distance from ``p`` to
    the axis and ``dz`` the distance of ``p_z`` outside ``[z_min, z_max]``. It is exact.
    Along a segment ``A + t D`` (``t`` in ``[0, 1]``) it is convex in ``t`` (distance
    from a line to a convex set), so its minimum is closed form where the segment stays
    inside the cylinder's height range (``rho(t)^2`` is a quadratic) and a 1-D golden
    section to :data:`T_TOL` elsewhere.

Clearance (the convention every room uses)
    ``clearance = distance to the nearest obstacle surface - inflation``, metres, with
    ``inflation = uav_radius + safety_margin``: negative in collision, ``+inf`` when the
    world has no obstacles (the minimum over an empty set; callers that turn a clearance
    into a step count must handle it). The bounds are not obstacles. A planning state is
    valid when it is inside the bounds and its clearance is ``>= 0`` (it is invalid when
    the distance is strictly below the inflation).

    The trajectory room certifies a flown trajectory against the same distance to the
    bare cylinders, but requires only ``distance >= uav_radius`` — in this convention
    ``clearance >= -safety_margin``: the flown trajectory may spend the safety margin on
    its deviation from the planned path. It receives the collision checker's clearance
    and recovers the distance with :func:`distance_from_clearance`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TypeVar

import numpy as np

__all__ = [
    "GOLDEN",
    "T_TOL",
    "clearance_from_distance",
    "distance_from_clearance",
    "golden_min",
    "point_distance",
    "point_distances",
    "segment_distance",
    "segment_distances",
    "z_pieces",
]

#: A length in metres: one value or an array of them.
_Metres = TypeVar("_Metres", float, np.ndarray)

#: Golden-section tolerance in the segment parameter t (segments up to ~1 km: < 1e-9 m).
T_TOL = 1e-12
#: The golden ratio's conjugate, (sqrt(5) - 1) / 2.
GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
#: Golden-section steps that shrink [0, 1] below T_TOL.
GOLDEN_STEPS = math.ceil(math.log(T_TOL) / math.log(GOLDEN))


def clearance_from_distance(distance_m: _Metres, inflation_m: float) -> _Metres:
    """Clearance (m) from a distance to the nearest obstacle surface (m); arrays work too."""
    return distance_m - inflation_m


def distance_from_clearance(clearance_m: _Metres, inflation_m: float) -> _Metres:
    """Distance to the nearest obstacle surface (m) from a clearance (m); arrays work too."""
    return clearance_m + inflation_m


# --------------------------------------------------------------------------- points


def point_distance(
    px: float, py: float, pz: float, cx: float, cy: float, r: float, z_min: float, z_max: float
) -> float:
    """Distance (m) from the point ``(px, py, pz)`` to one cylinder's surface (0 inside)."""
    dr = math.hypot(px - cx, py - cy) - r
    dr = dr if dr > 0.0 else 0.0
    if z_min <= pz <= z_max:
        return dr
    return math.hypot(dr, z_min - pz if pz < z_min else pz - z_max)


def point_distances(points: np.ndarray, cylinders: np.ndarray) -> np.ndarray:
    """Distance (m) from each point to each cylinder's surface (0 inside).

    Parameters
    ----------
    points : ndarray, shape (k, 3)
        Metres (2-D points with ``z = 0``).
    cylinders : ndarray, shape (n, 5)
        Rows ``[x, y, radius, z_min, z_max]``, metres.

    Returns
    -------
    ndarray, shape (k, n)
    """
    p = points
    c = cylinders
    rho = np.hypot(p[:, None, 0] - c[None, :, 0], p[:, None, 1] - c[None, :, 1])
    dr = np.maximum(rho - c[None, :, 2], 0.0)
    dz = np.maximum(np.maximum(c[None, :, 3] - p[:, None, 2], p[:, None, 2] - c[None, :, 4]), 0.0)
    return np.hypot(dr, dz)


# --------------------------------------------------------------------------- segments


def z_pieces(az: float, dz: float, z_min: float, z_max: float) -> list[tuple[float, float, int]]:
    """Split t in [0, 1] into pieces below (-1), inside (0) and above (+1) [z_min, z_max].

    ``z(t) = az + t dz``; a piece is ``(t0, t1, side)``.
    """
    if dz == 0.0:
        side = -1 if az < z_min else (1 if az > z_max else 0)
        return [(0.0, 1.0, side)]
    ta = (z_min - az) / dz
    tb = (z_max - az) / dz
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


def golden_min(f: Callable[[float], float], a: float, b: float) -> float:
    """Minimum value of a convex function ``f`` on ``[a, b]`` (golden section to T_TOL)."""
    fa, fb = f(a), f(b)
    best = fa if fa < fb else fb
    c = b - GOLDEN * (b - a)
    d = a + GOLDEN * (b - a)
    fc, fd = f(c), f(d)
    while b - a > T_TOL:
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - GOLDEN * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + GOLDEN * (b - a)
            fd = f(d)
    return min(best, fc, fd)


def segment_distance(
    ax: float,
    ay: float,
    az: float,
    dx: float,
    dy: float,
    dz: float,
    cx: float,
    cy: float,
    r: float,
    z_min: float,
    z_max: float,
) -> float:
    """Minimum over t in [0, 1] of the distance (m) from ``A + t D`` to one cylinder.

    ``A = (ax, ay, az)`` and ``D = (dx, dy, dz)`` in metres (2-D: ``az = dz = 0`` and an
    infinite height range).
    """
    qx = ax - cx
    qy = ay - cy
    dd = dx * dx + dy * dy
    best = math.inf
    for t0, t1, side in z_pieces(az, dz, z_min, z_max):
        if side == 0:
            # inside the height range: horizontal distance only, closed form
            if dd > 0.0:
                t = -(qx * dx + qy * dy) / dd
                t = t0 if t < t0 else (t1 if t > t1 else t)
            else:
                t = t0
            d = math.hypot(qx + t * dx, qy + t * dy) - r
            d = d if d > 0.0 else 0.0
        else:
            zc = z_min if side < 0 else z_max

            def f(t: float, zc: float = zc) -> float:
                dr = math.hypot(qx + t * dx, qy + t * dy) - r
                return math.hypot(dr if dr > 0.0 else 0.0, az + t * dz - zc)

            d = golden_min(f, t0, t1)
        if d < best:
            best = d
    return best


def segment_distances(a: np.ndarray, b: np.ndarray, cylinders: np.ndarray) -> np.ndarray:
    """Distance (m) from the segment ``ab`` to each cylinder, exact to ~1e-12 m.

    Closed form for the cylinders whose height range holds the whole segment, a golden
    section on the convex distance (all those cylinders at once) for the others.

    Parameters
    ----------
    a, b : ndarray, shape (3,)
        End points, metres (2-D: ``z = 0``).
    cylinders : ndarray, shape (n, 5)
        Rows ``[x, y, radius, z_min, z_max]``.

    Returns
    -------
    ndarray, shape (n,)
    """
    d = b - a
    cols = np.ascontiguousarray(cylinders.T)  # contiguous x, y, r, z_min, z_max
    inside = (cols[3] <= min(a[2], b[2])) & (cols[4] >= max(a[2], b[2]))
    if inside.all():
        return _closest_in_range(a, d, cols)
    out = np.empty(len(cylinders))
    if inside.any():
        out[inside] = _closest_in_range(a, d, cols[:, inside])
    out[~inside] = _golden_min_along(a, d, cols[:, ~inside])
    return out


def _closest_in_range(a: np.ndarray, d: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """Closed-form minimum for cylinders whose height range holds the whole segment."""
    dd = d[0] ** 2 + d[1] ** 2
    if dd > 0:
        t = np.clip(-((a[0] - cols[0]) * d[0] + (a[1] - cols[1]) * d[1]) / dd, 0.0, 1.0)
    else:
        t = np.zeros(cols.shape[1])
    return _distance_along(a, d, cols, t)


def _distance_along(a: np.ndarray, d: np.ndarray, cols: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Distance (m) from ``a + t_k d`` to cylinder k; ``cols`` = (x, y, r, z_min, z_max)."""
    cx, cy, r, z_min, z_max = cols
    dr = np.maximum(np.hypot((a[0] - cx) + t * d[0], (a[1] - cy) + t * d[1]) - r, 0.0)
    z = a[2] + t * d[2]
    return np.hypot(dr, np.maximum(np.maximum(z_min - z, z - z_max), 0.0))


def _golden_min_along(a: np.ndarray, d: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Minimum over t in [0, 1] of :func:`_distance_along` per cylinder (golden section).

    Convex in t, so the golden section converges to the minimum; all cylinders move in
    step, with one new evaluation per step (the other inner point is kept).
    """
    lo = np.zeros(len(c[0]))
    hi = np.ones(len(c[0]))
    pc = hi - GOLDEN * (hi - lo)
    pe = lo + GOLDEN * (hi - lo)
    fc, fe = _distance_along(a, d, c, pc), _distance_along(a, d, c, pe)
    best = np.minimum(_distance_along(a, d, c, lo), _distance_along(a, d, c, hi))
    for _ in range(GOLDEN_STEPS):
        left = fc < fe
        hi = np.where(left, pe, hi)
        lo = np.where(left, lo, pc)
        new = np.where(left, hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo))
        f_new = _distance_along(a, d, c, new)
        pc, pe = np.where(left, new, pe), np.where(left, pc, new)
        fc, fe = np.where(left, f_new, fe), np.where(left, fc, f_new)
    return np.minimum(best, np.minimum(fc, fe))
