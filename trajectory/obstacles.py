"""What this room knows about obstacles: plain cylinder data and a clearance callable.

The trajectory room does not import the world or the collision checkers (rooms meet
through small interfaces; docs/design.md). The root (``uavbench/commands/trajectory.py``)
hands it an :class:`Environment`: the cylinders as an ``(n, 5)`` array
``[x, y, radius, z_min, z_max]`` (for corridor constraints and plots), the UAV radius and
the planner's inflation, and optionally a ``clearance(p)`` callable with the collision
checker's meaning, which validation then uses as the source of truth (the CLI passes the
exact checker's). Without it, :meth:`CylinderSet.distance` (exact, vectorised, the same
formula) is used. The geometry and the clearance convention are the shared ones of
:mod:`uavbench.core.geometry`.

*Distance in this room* is the distance from the UAV's centre to the nearest bare
cylinder surface, metres; a trajectory is collision-free when it is at least
``uav_radius_m`` everywhere — in the shared convention, a clearance of at least
``-safety_margin``: the safety margin is the budget the flown trajectory may spend on its
deviation from the planned path (docs/trajectory.md).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..core.geometry import distance_from_clearance, point_distances

__all__ = ["CylinderSet", "Environment"]


class CylinderSet:
    """Solid vertical cylinders as plain data.

    Parameters
    ----------
    cylinders : array_like, shape (n, 5) or (n, 3)
        Rows ``[x, y, radius, z_min, z_max]`` in metres; 3 columns mean infinite height
        (2-D worlds).
    """

    def __init__(self, cylinders: Sequence[Sequence[float]] | np.ndarray) -> None:
        c = np.asarray(cylinders, dtype=float)
        if c.size == 0:
            c = np.zeros((0, 5))
        if c.ndim != 2 or c.shape[1] not in (3, 5):
            raise ValueError(
                f"cylinders: expected rows [x, y, radius, z_min, z_max], got {c.shape}"
            )
        if c.shape[1] == 3:
            c = np.column_stack([c, np.full(len(c), -np.inf), np.full(len(c), np.inf)])
        if np.any(c[:, 2] <= 0) or np.any(c[:, 3] > c[:, 4]) or np.any(np.isnan(c)):
            raise ValueError("cylinders: radius must be > 0 and z_min <= z_max")
        self.data = c

    def __len__(self) -> int:
        return len(self.data)

    @property
    def x(self) -> np.ndarray:
        return self.data[:, 0]

    @property
    def y(self) -> np.ndarray:
        return self.data[:, 1]

    @property
    def radius(self) -> np.ndarray:
        return self.data[:, 2]

    def distances(self, points: np.ndarray, idx: np.ndarray | None = None) -> np.ndarray:
        """Distance from each point to each cylinder surface (0 inside), shape ``(k, n)``.

        ``hypot(max(0, rho - r), dz)`` with ``rho`` the horizontal distance to the axis and
        ``dz`` the distance outside ``[z_min, z_max]`` (exact for solid vertical cylinders).
        ``idx``: only these cylinders (columns in that order).
        """
        c = self.data if idx is None else self.data[idx]
        return point_distances(np.atleast_2d(np.asarray(points, dtype=float)), c)

    def distance(self, points: np.ndarray, chunk: int = 4096) -> np.ndarray:
        """Distance from each point to the nearest cylinder surface, m, shape ``(k,)``."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        if len(self.data) == 0:
            return np.full(len(p), np.inf)
        out = np.empty(len(p))
        for i in range(0, len(p), chunk):
            out[i : i + chunk] = self.distances(p[i : i + chunk]).min(axis=1)
        return out

    def nearest_points(self, points: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Closest point of cylinder ``idx[k]`` to ``points[k]``, shape ``(k, 3)``.

        For a point inside a cylinder the point itself is returned.
        """
        p = np.atleast_2d(np.asarray(points, dtype=float))
        c = self.data[idx]
        v = p[:, :2] - c[:, :2]
        rho = np.linalg.norm(v, axis=1)
        scale = np.where(rho > c[:, 2], c[:, 2] / np.maximum(rho, 1e-300), 1.0)
        q = np.empty_like(p)
        q[:, :2] = c[:, :2] + v * scale[:, None]
        q[:, 2] = np.clip(p[:, 2], c[:, 3], c[:, 4])
        return q


@dataclass(frozen=True)
class Environment:
    """Obstacles and sizes handed to the trajectory room by the root.

    Attributes
    ----------
    cylinders : CylinderSet
    uav_radius_m : float
        Radius of the UAV's enclosing sphere: the required clearance, m.
    inflation_m : float
        ``uav_radius + safety_margin`` used by the planner, m (the clearance callable
        subtracts it).
    clearance : callable or None
        ``clearance(p) -> float``: distance from ``p`` to the nearest obstacle surface minus
        ``inflation_m`` (the collision checker's convention). If None, the cylinders'
        exact distance is used.
    """

    cylinders: CylinderSet
    uav_radius_m: float
    inflation_m: float
    clearance: Callable[[Sequence[float]], float] | None = None

    def __post_init__(self) -> None:
        for name in ("uav_radius_m", "inflation_m"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: must be a finite number >= 0, got {v!r}")

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Distance from each point to the nearest obstacle surface, m, shape ``(k,)``."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        if self.clearance is None:
            return self.cylinders.distance(p)
        f = self.clearance
        return distance_from_clearance(np.array([f(q) for q in p], dtype=float), self.inflation_m)
