"""Sampling: uniform in a box, and uniform (by volume) in an ellipsoid or its outer shell.

The ellipsoid is the prolate hyperspheroid of Informed RRT* (Gammell et al. 2014), as
BDIP-RRT* builds it (paper §3.1.1; ``docs/planners.md``): foci ``f1``, ``f2``,
``c = |f2 - f1|`` (floored at ``c_min``), transverse semi-axis ``k_e c / 2``, conjugate
semi-axes ``sqrt(k_e^2 - 1) c / 2``, and ``x = C L x_ball + (f1 + f2) / 2`` with ``C`` the
rotation taking ``e1`` onto ``(f2 - f1) / c``.

The *shell* is the paper's probability adjustment: ``x_ball`` uniform by volume in
``p <= |x| <= 1`` (``0.5 < p < 1``; we read the paper's bound as the radius ``p``, not
``p^2``). Its image under the affine map is uniform by volume in the ellipsoid minus the
concentric inner ellipsoid scaled by ``p``.

Random numbers come from a ``numpy.random.Generator`` in batches (one numpy call per
batch, then plain floats), so samples are reproducible for a seed and cheap.

Bit-identical on any CPU: every sample is built from the generator's uniform doubles
with additions, multiplications and comparisons only (each IEEE-rounded, element by
element, in a fixed order). numpy's vectorised transcendental kernels are avoided:
numpy picks their implementation by the CPU's features at run time, and they round
differently (measured: ``x ** (1/3)`` on an array gives other bits with the AVX-512
kernels than without, and ``BDIPRRTstar`` then found another path for the same seed).
So in up to ``REJECTION_MAX_DIM`` dimensions shell points are drawn by rejection from
the cube (acceptance 0.30 in 3-D and 0.34 in 2-D for ``p = 0.75``); above it, by a
normal direction and the radius ``(p^d + U (1 - p^d))^(1/d)`` taken with the C
library's ``pow`` one value at a time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "BallShellSource",
    "BoxSource",
    "Ellipsoid",
    "rotation_to",
    "squared_norms",
]

_BATCH = 256
#: Largest dimension sampled by rejection from the cube (acceptance 0.21 in 4-D).
REJECTION_MAX_DIM = 4


def rotation_to(u: np.ndarray) -> np.ndarray:
    """A rotation matrix ``C`` (``det C = +1``) with ``C e1 = u`` for a unit vector ``u``.

    A Householder reflection maps ``e1`` onto ``u``; negating its second column makes it
    a proper rotation without changing the first column.
    """
    u = np.asarray(u, dtype=float)
    d = u.shape[0]
    e1 = np.zeros(d)
    e1[0] = 1.0
    v = e1 - u
    vv = float(v @ v)
    if vv < 1e-24:
        return np.eye(d)
    H = np.eye(d) - (2.0 / vv) * np.outer(v, v)
    if d > 1:
        H[:, 1] = -H[:, 1]
    else:  # pragma: no cover - 1-D: u = -e1
        H = -H
    return H


def _rotation_rows(u: list[float]) -> list[list[float]]:
    """:func:`rotation_to` in plain floats (rows of C)."""
    d = len(u)
    v = [(1.0 if i == 0 else 0.0) - u[i] for i in range(d)]
    vv = sum(x * x for x in v)
    if vv < 1e-24:
        return [[1.0 if i == j else 0.0 for j in range(d)] for i in range(d)]
    f = 2.0 / vv
    rows = [[(1.0 if i == j else 0.0) - f * v[i] * v[j] for j in range(d)] for i in range(d)]
    if d > 1:
        for row in rows:
            row[1] = -row[1]
    return rows


class Ellipsoid:
    """The sampling ellipsoid for foci ``f1``, ``f2`` (see the module docstring).

    Parameters
    ----------
    f1, f2 : array_like, shape (dim,)
    k_e : float
        Ratio of the transverse diameter to the focal distance (> 1).
    c_min : float
        Floor of the focal distance, metres (keeps the ellipsoid from collapsing).
    """

    __slots__ = ("axes_list", "centre_list", "dim", "rows")

    def __init__(
        self,
        f1: Sequence[float] | np.ndarray,
        f2: Sequence[float] | np.ndarray,
        k_e: float,
        c_min: float = 0.0,
    ) -> None:
        f1 = [float(v) for v in f1]
        f2 = [float(v) for v in f2]
        d = len(f1)
        axis = [b - a for a, b in zip(f1, f2, strict=True)]
        c = math.sqrt(sum(v * v for v in axis))
        u = [v / c for v in axis] if c > 0.0 else [1.0] + [0.0] * (d - 1)
        c = max(c, c_min)
        a = 0.5 * k_e * c
        # k_e sqrt(1 - 1/k_e^2) = sqrt(k_e^2 - 1), without overflowing for a huge k_e
        b = 0.5 * k_e * math.sqrt(max((1.0 - 1.0 / k_e) * (1.0 + 1.0 / k_e), 0.0)) * c
        self.dim = d
        axes = [a] + [b] * (d - 1)
        self.axes_list = axes
        self.centre_list = [0.5 * (p + q) for p, q in zip(f1, f2, strict=True)]
        # M = C diag(axes), C = rotation_to(u), in plain floats (built every iteration)
        C = _rotation_rows(u)
        self.rows = [[C[i][j] * axes[j] for j in range(d)] for i in range(d)]

    @property
    def axes(self) -> np.ndarray:
        """Semi-axes ``(a, b, ..., b)``, metres."""
        return np.array(self.axes_list)

    @property
    def center(self) -> np.ndarray:
        return np.array(self.centre_list)

    @property
    def M(self) -> np.ndarray:
        """``C diag(axes)``."""
        return np.array(self.rows)

    def map(self, xb: Sequence[float]) -> list[float]:
        """The point ``C L xb + centre`` for a unit-ball point ``xb`` (plain floats)."""
        c = self.centre_list
        if self.dim == 3:  # the hot case, spelt out (about 5x faster than the general one)
            (a0, a1, a2), (b0, b1, b2), (d0, d1, d2) = self.rows
            x0, x1, x2 = xb
            return [
                c[0] + a0 * x0 + a1 * x1 + a2 * x2,
                c[1] + b0 * x0 + b1 * x1 + b2 * x2,
                c[2] + d0 * x0 + d1 * x1 + d2 * x2,
            ]
        return [
            ci + sum(m * x for m, x in zip(row, xb, strict=True))
            for ci, row in zip(c, self.rows, strict=True)
        ]

    def to_ball(self, x: np.ndarray) -> np.ndarray:
        """Inverse map: unit-ball coordinates of points ``x`` (n, dim)."""
        # M = C diag(axes) with C orthogonal: M^-1 = diag(1/axes) C^T
        C = self.M / self.axes[None, :]
        return ((np.asarray(x, dtype=float) - self.center) @ C) / self.axes[None, :]


class BallShellSource:
    """Points uniform by volume in ``p_inner <= |x| <= 1`` of the unit ``dim``-ball.

    ``p_inner = 0`` gives the whole ball. Up to :data:`REJECTION_MAX_DIM` dimensions:
    uniform points of the cube ``[-1, 1]^dim`` kept when ``p_inner^2 <= |x|^2 <= 1``;
    above: a normalised standard normal direction and the radius
    ``(p^d + U (1 - p^d))^(1/d)``.
    """

    def __init__(self, rng: np.random.Generator, dim: int, p_inner: float, batch: int = _BATCH):
        if not 0.0 <= p_inner < 1.0:
            raise ValueError(f"p_inner: must be in [0, 1), got {p_inner}")
        self.rng = rng
        self.dim = dim
        self.p_inner = float(p_inner)
        self.batch = int(batch)
        self._buf: list[list[float]] = []

    def _refill(self) -> None:
        d = self.dim
        if d <= REJECTION_MAX_DIM:
            x = self.rng.random((self.batch, d)) * 2.0 - 1.0
            r2 = squared_norms(x)
            keep = (r2 <= 1.0) & (r2 >= self.p_inner * self.p_inner)
            self._buf = x[keep].tolist()
        else:
            g = self.rng.standard_normal((self.batch, d))
            g /= np.sqrt(squared_norms(g))[:, None]
            pd = self.p_inner**d
            inv_d = 1.0 / d
            u = self.rng.random(self.batch).tolist()
            r = np.array([math.pow(pd + v * (1.0 - pd), inv_d) for v in u])
            self._buf = (g * r[:, None]).tolist()
        self._buf.reverse()

    def next(self) -> list[float]:
        while not self._buf:  # a rejection batch can (very rarely) keep nothing
            self._refill()
        return self._buf.pop()


def squared_norms(x: np.ndarray) -> np.ndarray:
    """Row-wise squared norms summed column by column (the same rounding on any CPU)."""
    out = x[:, 0] * x[:, 0]
    for k in range(1, x.shape[1]):
        out += x[:, k] * x[:, k]
    return out


class BoxSource:
    """Points uniform in the box ``[low, high]``, plus uniform scalars in [0, 1)."""

    def __init__(
        self,
        rng: np.random.Generator,
        low: Sequence[float] | np.ndarray,
        high: Sequence[float] | np.ndarray,
        batch: int = _BATCH,
    ) -> None:
        self.rng = rng
        self.low = np.asarray(low, dtype=float)
        self.span = np.asarray(high, dtype=float) - self.low
        self.batch = int(batch)
        self._buf: list[list[float]] = []
        self._u: list[float] = []

    def next(self) -> list[float]:
        if not self._buf:
            x = self.low + self.rng.random((self.batch, self.low.shape[0])) * self.span
            self._buf = x.tolist()
            self._buf.reverse()
        return self._buf.pop()

    def uniform01(self) -> float:
        if not self._u:
            self._u = self.rng.random(self.batch).tolist()
        return self._u.pop()
