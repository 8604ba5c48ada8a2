"""Yaw per waypoint and the paper's adaptive distance interpolation (§3.2.1), as pure functions.

From a planned path (waypoints, start first, goal last) to the *control points* the
trajectory passes through, each with a yaw angle. Step by step (``docs/trajectory.md``,
"Interpolation", records every reading of the paper):

1. **Clean.** Consecutive duplicate waypoints (closer than ``SAME_POINT_M``) are dropped.
2. **Yaw per waypoint.** ``psi_i = atan2(y_{i+1} - y_i, x_{i+1} - x_i)``; the last waypoint
   takes the previous one's yaw (paper eq. 7). *Our decision:* a purely vertical segment
   (no x-y displacement) keeps the previous yaw (0 for the first segment) instead of
   ``atan2(0, 0) = 0``.
3. **Control points around interior waypoints.** For every waypoint except start and
   goal, ``tp_b`` lies ``d_fix`` before it on the incoming segment and ``tp_f`` ``d_fix``
   after it on the outgoing segment; the waypoint itself is *not* a control point (the
   trajectory rounds the corner). *Our decision (paper silent):* the offset is capped at
   half the segment, so ``tp_f`` of one waypoint and ``tp_b`` of the next never cross
   (at worst they coincide and step 4 merges them).
4. **Merge short spans.** Every span between two consecutive control points shorter than
   ``seg_min`` is replaced by its midpoint (the pair becomes one point). Spans are measured
   anew after every merge (the paper: "d_i is updated as the sequence changes"), repeated
   until no span is shorter. *Our decision:* spans that touch the start or the goal are
   never merged (start and goal stay untouched; the paper is silent).
5. **Split long spans.** Every span longer than ``seg_max`` is divided into
   ``ceil(d / seg_max)`` equal parts, except the spans next to the start and the goal
   (paper: "except near the starting and ending points for flight stability").
6. **Yaw of control points.** Each control point carries the arc-length coordinate ``s`` of
   the planned path it came from (a merged point the mean of its pair, a split point the
   linear interpolation). Its yaw is the yaw of the nearest original waypoint toward the
   start, i.e. of the path segment containing ``s`` (paper: "the yaw angle of the inserted
   point is the same as the yaw angle of the nearest initial path point in the direction of
   the starting point"). Start takes ``psi_1``, the goal ``psi_N``.
7. **Unwrap.** The yaw sequence is unwrapped (``numpy.unwrap``) so that the yaw polynomial
   never turns the long way round across +-pi (our decision: the paper fits raw angles).

All lengths are metres, angles radians.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .constants import SAME_POINT_M

__all__ = [
    "ControlPoints",
    "InterpolationParams",
    "Polyline",
    "adaptive_control_points",
    "clean_waypoints",
    "waypoint_yaw",
]


@dataclass(frozen=True)
class InterpolationParams:
    """Adaptive distance interpolation parameters (paper §4 values).

    Parameters
    ----------
    d_fix_m : float
        Distance of ``tp_b``/``tp_f`` before/after each interior waypoint, m (paper: 4).
    seg_min_m : float
        Spans shorter than this are merged into their midpoint, m (paper: 6).
    seg_max_m : float
        Spans longer than this are split into ``ceil(d / seg_max)`` parts, m (paper: 12).
    """

    d_fix_m: float = 4.0
    seg_min_m: float = 6.0
    seg_max_m: float = 12.0

    def __post_init__(self) -> None:
        for name in ("d_fix_m", "seg_min_m", "seg_max_m"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be a positive number of metres, got {v!r}")
        if self.seg_min_m > self.seg_max_m:
            raise ValueError(
                f"seg_min_m ({self.seg_min_m}) must not exceed seg_max_m ({self.seg_max_m})"
            )


def clean_waypoints(waypoints: Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    """Waypoints as an ``(N, 3)`` float array without consecutive duplicates.

    2-D waypoints (``(N, 2)``) are embedded at ``z = 0``.

    Raises
    ------
    ValueError
        Fewer than two distinct points, a wrong shape, or non-finite coordinates.
    """
    p = np.asarray(waypoints, dtype=float)
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise ValueError(f"waypoints: expected a list of [x, y, z] points, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("waypoints: coordinates must be finite numbers")
    if p.shape[1] == 2:
        p = np.column_stack([p, np.zeros(len(p))])
    if len(p) == 0:
        raise ValueError("waypoints: empty path")
    keep = [0]
    for i in range(1, len(p)):
        if np.linalg.norm(p[i] - p[keep[-1]]) > SAME_POINT_M:
            keep.append(i)
    p = p[keep]
    if len(p) < 2:
        raise ValueError("waypoints: need at least two distinct points")
    return p


def waypoint_yaw(waypoints: np.ndarray) -> np.ndarray:
    """Yaw of each waypoint, rad, shape ``(N,)`` (paper eq. 7; see module docstring, step 2).

    Parameters
    ----------
    waypoints : ndarray, shape (N, 3)
        Distinct consecutive points, metres.
    """
    p = np.asarray(waypoints, dtype=float)
    d = np.diff(p[:, :2], axis=0)
    yaw = np.zeros(len(p))
    prev = 0.0
    for i, (dx, dy) in enumerate(d):
        if math.hypot(dx, dy) > SAME_POINT_M:
            prev = math.atan2(dy, dx)
        yaw[i] = prev
    yaw[-1] = yaw[-2]
    return yaw


class Polyline:
    """A piecewise-linear path with arc-length parametrisation.

    Parameters
    ----------
    waypoints : array_like, shape (N, 2 or 3)
        Cleaned with :func:`clean_waypoints`.
    """

    def __init__(self, waypoints: Sequence[Sequence[float]] | np.ndarray) -> None:
        self.points = clean_waypoints(waypoints)
        seg = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        self.s = np.concatenate([[0.0], np.cumsum(seg)])
        self.yaw = waypoint_yaw(self.points)

    @property
    def length_m(self) -> float:
        return float(self.s[-1])

    def segment_of(self, s: float) -> int:
        """Index ``j`` of the segment ``[p_j, p_{j+1}]`` containing arc length ``s``."""
        j = int(np.searchsorted(self.s, s + SAME_POINT_M, side="right")) - 1
        return min(max(j, 0), len(self.points) - 2)

    def point_at(self, s: float) -> np.ndarray:
        """The point at arc length ``s`` (clipped to ``[0, length]``), shape ``(3,)``."""
        s = min(max(float(s), 0.0), self.length_m)
        j = self.segment_of(s)
        L = self.s[j + 1] - self.s[j]
        u = 0.0 if L <= 0 else (s - self.s[j]) / L
        u = min(max(u, 0.0), 1.0)
        return (1.0 - u) * self.points[j] + u * self.points[j + 1]

    def yaw_at(self, s: float) -> float:
        """Yaw of the nearest original waypoint toward the start (step 6), rad."""
        if s >= self.length_m - SAME_POINT_M:
            return float(self.yaw[-1])
        return float(self.yaw[self.segment_of(s)])

    def distance(self, q: np.ndarray) -> np.ndarray:
        """Distance from each point of ``q`` (shape ``(k, 3)``) to the polyline, m, ``(k,)``."""
        q = np.atleast_2d(np.asarray(q, dtype=float))
        a = self.points[:-1][None, :, :]
        d = np.diff(self.points, axis=0)[None, :, :]
        dd = np.maximum(np.sum(d * d, axis=2), 1e-300)
        w = q[:, None, :] - a
        t = np.clip(np.sum(w * d, axis=2) / dd, 0.0, 1.0)
        diff = w - t[:, :, None] * d
        return np.sqrt(np.min(np.sum(diff * diff, axis=2), axis=1))


@dataclass(frozen=True)
class ControlPoints:
    """Control points of a trajectory.

    Attributes
    ----------
    points : ndarray, shape (m, 3)
        Positions, metres; ``points[0]`` is the start and ``points[-1]`` the goal.
    yaw : ndarray, shape (m,)
        Unwrapped yaw, rad.
    s : ndarray, shape (m,)
        Arc-length coordinate on the planned path each point came from, metres.
    kinds : tuple of str
        Origin of each point: ``start``, ``goal``, ``before``/``after`` (``tp_b``/``tp_f``),
        ``merged``, ``split`` or ``inserted`` (by the collision re-solve loop).
    """

    points: np.ndarray
    yaw: np.ndarray
    s: np.ndarray
    kinds: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.points)

    @property
    def n_segments(self) -> int:
        return len(self.points) - 1

    def chord_lengths(self) -> np.ndarray:
        """Straight distances between consecutive control points, m, shape ``(m-1,)``."""
        return np.linalg.norm(np.diff(self.points, axis=0), axis=1)

    def as_array(self) -> np.ndarray:
        """``[[x, y, z, yaw], ...]``, shape ``(m, 4)``."""
        return np.column_stack([self.points, self.yaw])

    @classmethod
    def build(
        cls,
        points: Sequence[np.ndarray],
        s: Sequence[float],
        kinds: Sequence[str],
        path: Polyline,
    ) -> ControlPoints:
        """Assemble from points and arc lengths; yaw from ``path`` (steps 6 and 7)."""
        yaw = np.unwrap(np.array([path.yaw_at(v) for v in s], dtype=float))
        return cls(
            points=np.array(points, dtype=float).reshape(-1, 3),
            yaw=yaw,
            s=np.array(s, dtype=float),
            kinds=tuple(kinds),
        )


def adaptive_control_points(
    waypoints: Sequence[Sequence[float]] | np.ndarray | Polyline,
    params: InterpolationParams | None = None,
) -> ControlPoints:
    """Control points of the paper's adaptive distance interpolation (module docstring).

    Parameters
    ----------
    waypoints : array_like, shape (N, 2 or 3), or Polyline
        Planned path, start first, goal last, metres.
    params : InterpolationParams, optional
        ``d_fix``, ``seg_min``, ``seg_max`` (default: the paper's 4, 6, 12 m).

    Returns
    -------
    ControlPoints
    """
    params = params or InterpolationParams()
    path = waypoints if isinstance(waypoints, Polyline) else Polyline(waypoints)
    P, S = path.points, path.s
    n = len(P)
    pts: list[np.ndarray] = [P[0]]
    ss: list[float] = [0.0]
    kinds: list[str] = ["start"]
    # step 3: tp_b and tp_f around each interior waypoint
    for i in range(1, n - 1):
        len_in = S[i] - S[i - 1]
        len_out = S[i + 1] - S[i]
        off_in = min(params.d_fix_m, 0.5 * len_in)
        off_out = min(params.d_fix_m, 0.5 * len_out)
        u_in = (P[i] - P[i - 1]) / len_in
        u_out = (P[i + 1] - P[i]) / len_out
        pts += [P[i] - off_in * u_in, P[i] + off_out * u_out]
        ss += [S[i] - off_in, S[i] + off_out]
        kinds += ["before", "after"]
    pts.append(P[-1])
    ss.append(float(S[-1]))
    kinds.append("goal")

    # step 4: merge interior spans shorter than seg_min, re-measuring after each merge
    j = 1
    while j < len(pts) - 2:
        if np.linalg.norm(pts[j + 1] - pts[j]) < params.seg_min_m:
            pts[j : j + 2] = [0.5 * (pts[j] + pts[j + 1])]
            ss[j : j + 2] = [0.5 * (ss[j] + ss[j + 1])]
            kinds[j : j + 2] = ["merged"]
            j = max(j - 1, 1)
        else:
            j += 1

    # step 5: split interior spans longer than seg_max
    out_p, out_s, out_k = [pts[0]], [ss[0]], [kinds[0]]
    last = len(pts) - 1
    for j in range(last):
        a, b = pts[j], pts[j + 1]
        d = float(np.linalg.norm(b - a))
        if j > 0 and j + 1 < last and d > params.seg_max_m:
            parts = math.ceil(d / params.seg_max_m)
            for k in range(1, parts):
                u = k / parts
                out_p.append((1 - u) * a + u * b)
                out_s.append((1 - u) * ss[j] + u * ss[j + 1])
                out_k.append("split")
        out_p.append(b)
        out_s.append(ss[j + 1])
        out_k.append(kinds[j + 1])
    return ControlPoints.build(out_p, out_s, out_k, path)
