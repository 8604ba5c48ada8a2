"""Piecewise polynomials in per-segment normalised time, and the flat-output trajectory.

Both the trajectory room (which builds them) and the control room (which tracks them)
evaluate trajectories with this one implementation; ``traj.json`` (see
:mod:`uavbench.core.trajfile`) is how they travel between the two.

Segment ``i`` spans global time ``[t_i, t_i + T_i]``. It is stored in *normalised* local
time ``s = tau / T_i`` in ``[0, 1]`` as ``p_i(s) = sum_j a_ij s^j``; the un-normalised
coefficients of ``p_i(tau) = sum_j c_ij tau^j`` (what ``traj.json`` holds) are
``c_ij = a_ij / T_i^j``. A k-th time derivative is ``T_i^-k`` times the k-th
``s``-derivative. Evaluating in ``s`` keeps every power below 1: the raw coefficients of a
10 s segment of order 7 span seven orders of magnitude, and Horner's rule in ``tau`` adds
them up with that much cancellation.

:class:`Trajectory` is the reference object: ``duration`` (s, from ``t = 0``) and
``evaluate(t, order=4)`` returning position derivatives ``(order+1, 3)`` and yaw
derivatives ``(order+1,)``, with ``t`` clamped to ``[0, duration]``; ``evaluate_many`` /
``sample`` do the same for a whole time grid at once.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "PiecewisePolynomial",
    "Trajectory",
    "derivative_matrix",
    "falling_factorial",
]


def falling_factorial(j: int, k: int) -> float:
    """``j! / (j-k)!`` (0 when ``k > j``): the factor of ``d^k/ds^k s^j``."""
    if k > j:
        return 0.0
    return float(math.perm(j, k))


def derivative_matrix(order: int, k: int) -> np.ndarray:
    """Matrix mapping coefficients of ``p`` to those of ``p^(k)``, shape ``(n+1, n+1)``.

    ``(D @ a)[j] = (j+k)!/j! * a[j+k]`` (ascending powers).
    """
    n1 = order + 1
    D = np.zeros((n1, n1))
    for j in range(n1 - k):
        D[j, j + k] = falling_factorial(j + k, k)
    return D


class PiecewisePolynomial:
    """A piecewise polynomial of ``d`` components over consecutive segments.

    Parameters
    ----------
    coeffs : ndarray, shape (m, n+1, d)
        Normalised coefficients ``a_ij`` (ascending powers of ``s = tau / T_i``).
    segment_times : ndarray, shape (m,)
        Durations ``T_i > 0``, s.
    """

    def __init__(self, coeffs: np.ndarray, segment_times: Sequence[float] | np.ndarray) -> None:
        a = np.asarray(coeffs, dtype=float)
        if a.ndim == 2:
            a = a[:, :, None]
        T = np.asarray(segment_times, dtype=float).ravel()
        if a.ndim != 3 or a.shape[0] != T.size or a.shape[0] == 0:
            raise ValueError(f"coefficients: shape {a.shape} does not match {T.size} segment times")
        if not (np.all(np.isfinite(T)) and np.all(T > 0)):
            raise ValueError("segment_times_s: every segment time must be positive and finite")
        if not np.all(np.isfinite(a)):
            raise ValueError("coefficients: must be finite numbers")
        self.a = a
        self.T = T
        self.breaks = np.concatenate([[0.0], np.cumsum(T)])

    @classmethod
    def from_local(
        cls, coeffs: np.ndarray, segment_times: Sequence[float] | np.ndarray
    ) -> PiecewisePolynomial:
        """From un-normalised coefficients ``c_ij`` (ascending powers of local ``tau``)."""
        c = np.asarray(coeffs, dtype=float)
        if c.ndim == 2:
            c = c[:, :, None]
        T = np.asarray(segment_times, dtype=float).ravel()
        if c.ndim != 3 or c.shape[0] != T.size:
            raise ValueError(f"coefficients: shape {c.shape} does not match {T.size} segment times")
        powers = T[:, None] ** np.arange(c.shape[1])[None, :]
        return cls(c * powers[:, :, None], T)

    @property
    def order(self) -> int:
        return self.a.shape[1] - 1

    @property
    def dim(self) -> int:
        return self.a.shape[2]

    @property
    def n_segments(self) -> int:
        return self.a.shape[0]

    @property
    def duration(self) -> float:
        return float(self.breaks[-1])

    def local_coefficients(self) -> np.ndarray:
        """Un-normalised coefficients ``c_ij = a_ij / T_i^j``, shape ``(m, n+1, d)``."""
        powers = self.T[:, None] ** np.arange(self.order + 1)[None, :]
        return self.a / powers[:, :, None]

    def locate(self, ts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment index and normalised local time ``s`` for each time (clamped)."""
        t = np.clip(np.asarray(ts, dtype=float), 0.0, self.duration)
        i = np.searchsorted(self.breaks, t, side="right") - 1
        i = np.clip(i, 0, self.n_segments - 1)
        s = np.clip((t - self.breaks[i]) / self.T[i], 0.0, 1.0)
        return i, s

    def segment_derivative(self, i: int, k: int) -> np.ndarray:
        """Normalised coefficients of the k-th *time* derivative of segment ``i``.

        Returns shape ``(n+1, d)`` in powers of ``s`` (already scaled by ``T_i^-k``).
        """
        return derivative_matrix(self.order, k) @ self.a[i] / self.T[i] ** k

    def evaluate_segment(self, i: int, s: np.ndarray, k: int) -> np.ndarray:
        """k-th time derivative on segment ``i`` at normalised ``s``, shape ``(len(s), d)``."""
        c = self.segment_derivative(i, k)
        s = np.asarray(s, dtype=float)
        out = np.zeros((s.size, self.dim))
        for j in range(self.order, -1, -1):  # Horner
            out = out * s[:, None] + c[j]
        return out

    def sample(self, ts: Sequence[float] | np.ndarray, order: int = 0) -> np.ndarray:
        """Derivatives 0..order at times ``ts`` (clamped), shape ``(len(ts), order+1, d)``."""
        ts = np.atleast_1d(np.asarray(ts, dtype=float))
        idx, s = self.locate(ts)
        n1 = self.order + 1
        out = np.zeros((ts.size, order + 1, self.dim))
        for k in range(order + 1):
            if k > self.order:
                break
            D = derivative_matrix(self.order, k)
            # coefficients per sample: (len, n+1, d)
            c = np.einsum("jl,ild->ijd", D, self.a)[idx] / (self.T[idx] ** k)[:, None, None]
            acc = np.zeros((ts.size, self.dim))
            for j in range(n1 - 1, -1, -1):
                acc = acc * s[:, None] + c[:, j, :]
            out[:, k, :] = acc
        return out


class Trajectory:
    """Position (x, y, z) and yaw as piecewise polynomials on shared segment times.

    The reference contract of the control room: ``duration`` and ``evaluate(t, order)``
    (plus the vectorised ``evaluate_many``).

    Parameters
    ----------
    position : PiecewisePolynomial
        Three components, metres.
    yaw : PiecewisePolynomial
        One component, rad (unwrapped).
    control_points : ndarray, shape (m+1, 4), optional
        ``[x, y, z, yaw]`` the trajectory was built through (for plots and output).
    """

    def __init__(
        self,
        position: PiecewisePolynomial,
        yaw: PiecewisePolynomial,
        control_points: np.ndarray | None = None,
    ) -> None:
        if position.dim != 3 or yaw.dim != 1:
            raise ValueError("trajectory: position needs 3 components and yaw 1")
        if position.n_segments != yaw.n_segments or not np.allclose(
            position.T, yaw.T, rtol=1e-12, atol=0.0
        ):
            raise ValueError("trajectory: position and yaw must share segment times")
        self.position = position
        self.yaw = yaw
        self.control_points = None if control_points is None else np.asarray(control_points)

    @property
    def duration(self) -> float:
        """Total duration, s (the trajectory starts at ``t = 0``)."""
        return self.position.duration

    @property
    def order(self) -> int:
        return self.position.order

    @property
    def segment_times(self) -> np.ndarray:
        return self.position.T

    @property
    def breaks(self) -> np.ndarray:
        return self.position.breaks

    def evaluate(self, t: float, order: int = 4) -> tuple[np.ndarray, np.ndarray]:
        """Derivatives at one time ``t`` (clamped to ``[0, duration]``).

        Returns
        -------
        pos : ndarray, shape (order+1, 3)
            Rows: position (m), velocity (m/s), acceleration (m/s^2), jerk, snap, ...
        yaw : ndarray, shape (order+1,)
            Yaw (rad) and its derivatives (rad/s^k).
        """
        p, y = self.sample([t], order)
        return p[0], y[0]

    def sample(
        self, ts: Sequence[float] | np.ndarray, order: int = 4
    ) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised :meth:`evaluate`: shapes ``(k, order+1, 3)`` and ``(k, order+1)``."""
        if order < 0:
            raise ValueError(f"order: must be >= 0, got {order}")
        return self.position.sample(ts, order), self.yaw.sample(ts, order)[:, :, 0]

    def evaluate_many(
        self, ts: Sequence[float] | np.ndarray, order: int = 4
    ) -> tuple[np.ndarray, np.ndarray]:
        """Same as :meth:`sample` (the name the control room's simulator looks for)."""
        return self.sample(ts, order)
