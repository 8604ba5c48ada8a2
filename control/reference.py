"""References that the controllers track: anything with ``duration`` and ``evaluate``.

The contract (shared with the trajectory room's own trajectory object, so ``control/`` never
imports ``trajectory/``)::

    reference.duration                      # s
    reference.evaluate(t, order=4)          # -> (pos_derivs (order+1, 3), yaw_derivs (order+1,))

``t`` is clamped to [0, duration]; row k holds the k-th time derivative (m/s^k, rad/s^k).
An optional ``evaluate_many(ts, order=4) -> ((N, order+1, 3), (N, order+1))`` lets the
simulator sample a whole time grid at once; without it, ``evaluate`` is called per step.

Here:

- :class:`PolynomialReference`: the adapter for ``traj.json`` (issue 5 item 5): piecewise
  polynomials in ascending powers of each segment's local time τ ∈ [0, T_i], derivatives taken
  analytically from the coefficients.
- :class:`LissajousReference`: a smooth closed-form reference (sinusoids per axis and for
  yaw), for tests, benchmarks and demos.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

__all__ = [
    "LissajousReference",
    "PolynomialReference",
    "Reference",
    "load_reference",
    "sample_reference",
]

_AXES = ("x", "y", "z", "yaw")


@runtime_checkable
class Reference(Protocol):
    """What a controller can track: flat outputs (X, ψ) and their derivatives over time."""

    duration: float

    def evaluate(self, t: float, order: int = 4) -> tuple[np.ndarray, np.ndarray]: ...


def _derivative_coefficients(coef: np.ndarray, order: int) -> np.ndarray:
    """Ascending-power coefficients of the 0..order-th derivatives.

    coef (..., n+1) -> (..., order+1, n+1); row k holds d^k/dτ^k, zero-padded at the top.
    """
    n1 = coef.shape[-1]
    out = np.zeros((*coef.shape[:-1], order + 1, n1))
    cur = coef.astype(float)
    for k in range(order + 1):
        out[..., k, : cur.shape[-1]] = cur
        if cur.shape[-1] > 1:
            cur = cur[..., 1:] * np.arange(1, cur.shape[-1])
        else:
            cur = np.zeros((*coef.shape[:-1], 1))
    return out


@dataclass(frozen=True)
class PolynomialReference:
    """Piecewise-polynomial reference from a ``traj.json`` dictionary.

    Parameters
    ----------
    segment_times_s : sequence of float, shape (S,)
        Segment durations T_i, s (positive). Segment i starts at Σ_{j<i} T_j; t = 0 is the
        start of the trajectory.
    coefficients : mapping
        ``{"x": [[c0, ..., cn] per segment], "y": ..., "z": ..., "yaw": ...}`` in ascending
        powers of the segment's local time τ (un-normalised: units m/s^k, rad/s^k).
    """

    segment_times_s: tuple[float, ...]
    coefficients: Mapping[str, Any]
    _breaks: np.ndarray = field(init=False, repr=False, compare=False)
    _dcoef: np.ndarray = field(init=False, repr=False, compare=False)

    #: derivatives precomputed up to this order
    MAX_ORDER = 4

    def __post_init__(self) -> None:
        times = tuple(float(v) for v in self.segment_times_s)
        if not times:
            raise ValueError("segment_times_s: need at least one segment")
        if not all(math.isfinite(v) and v > 0 for v in times):
            raise ValueError("segment_times_s: every segment time must be positive and finite")
        if not isinstance(self.coefficients, Mapping):
            raise ValueError("coefficients: expected an object with keys x, y, z, yaw")
        arrays = []
        for axis in _AXES:
            if axis not in self.coefficients:
                raise ValueError(f"coefficients: missing key {axis!r}")
            try:
                a = np.asarray(self.coefficients[axis], dtype=float)
            except (TypeError, ValueError):
                raise ValueError(
                    f"coefficients.{axis}: expected a list of equal-length number lists"
                ) from None
            if a.ndim != 2 or a.shape[0] != len(times) or a.shape[1] < 1:
                raise ValueError(
                    f"coefficients.{axis}: expected {len(times)} segments of coefficients, "
                    f"got shape {a.shape}"
                )
            if not np.all(np.isfinite(a)):
                raise ValueError(f"coefficients.{axis}: non-finite coefficient")
            arrays.append(a)
        n1 = max(a.shape[1] for a in arrays)
        coef = np.zeros((len(times), 4, n1))
        for j, a in enumerate(arrays):
            coef[:, j, : a.shape[1]] = a
        object.__setattr__(self, "segment_times_s", times)
        object.__setattr__(self, "_breaks", np.concatenate([[0.0], np.cumsum(times)]))
        object.__setattr__(self, "_dcoef", _derivative_coefficients(coef, self.MAX_ORDER))

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> PolynomialReference:
        """Build from a parsed ``traj.json`` (extra keys are ignored).

        Raises
        ------
        ValueError
            Naming the offending field.
        """
        if not isinstance(data, Mapping):
            raise ValueError("trajectory: expected a JSON object")
        for key in ("segment_times_s", "coefficients"):
            if key not in data:
                raise ValueError(f"trajectory: missing key {key!r}")
        times = data["segment_times_s"]
        if not isinstance(times, list | tuple):
            raise ValueError("segment_times_s: expected a list of seconds")
        try:
            times = tuple(float(v) for v in times)
        except (TypeError, ValueError):
            raise ValueError("segment_times_s: expected numbers") from None
        ref = cls(times, data["coefficients"])
        if "order" in data:
            order = data["order"]
            if not isinstance(order, int) or isinstance(order, bool) or order < 0:
                raise ValueError(f"order: expected a non-negative integer, got {order!r}")
            if ref._dcoef.shape[-1] > order + 1:
                raise ValueError(
                    f"order: {order} but coefficients have {ref._dcoef.shape[-1]} terms"
                )
        return ref

    @property
    def duration(self) -> float:
        """Total duration, s."""
        return float(self._breaks[-1])

    def _locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.clip(t, 0.0, self.duration)
        seg = np.clip(np.searchsorted(self._breaks, t, side="right") - 1, 0, len(self._breaks) - 2)
        return seg, t - self._breaks[seg]

    def evaluate_many(self, ts: Sequence[float], order: int = 4) -> tuple[np.ndarray, np.ndarray]:
        """Sample at many times.

        Parameters
        ----------
        ts : array_like, shape (N,)
            Times, s (clamped to [0, duration]).
        order : int
            Highest derivative, 0..4.

        Returns
        -------
        pos : ndarray, shape (N, order+1, 3)
        yaw : ndarray, shape (N, order+1)
        """
        if not 0 <= order <= self.MAX_ORDER:
            raise ValueError(f"order must be in 0..{self.MAX_ORDER}, got {order}")
        seg, tau = self._locate(np.asarray(ts, dtype=float).reshape(-1))
        c = self._dcoef[seg][:, :, : order + 1, :]  # (N, 4, order+1, n+1)
        val = np.zeros(c.shape[:-1])
        for j in range(c.shape[-1] - 1, -1, -1):  # Horner in τ
            val = val * tau[:, None, None] + c[..., j]
        val = np.swapaxes(val, 1, 2)  # (N, order+1, 4)
        return np.ascontiguousarray(val[..., :3]), np.ascontiguousarray(val[..., 3])

    def evaluate(self, t: float, order: int = 4) -> tuple[np.ndarray, np.ndarray]:
        """Position derivatives (order+1, 3) and yaw derivatives (order+1,) at time t (s)."""
        pos, yaw = self.evaluate_many([t], order)
        return pos[0], yaw[0]


@dataclass(frozen=True)
class LissajousReference:
    """Smooth closed-form reference: X_i(t) = c_i + A_i sin(ω_i t + φ_i), ψ likewise.

    Parameters
    ----------
    duration : float
        s.
    center_m, amplitude_m, omega_radps, phase_rad : 3-tuples
        Per axis x, y, z.
    yaw_offset_rad, yaw_amplitude_rad, yaw_omega_radps, yaw_phase_rad : float
    """

    duration: float = 60.0
    center_m: tuple[float, float, float] = (0.0, 0.0, 5.0)
    amplitude_m: tuple[float, float, float] = (4.0, 3.0, 1.0)
    omega_radps: tuple[float, float, float] = (0.3, 0.6, 0.2)
    phase_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw_offset_rad: float = 0.0
    yaw_amplitude_rad: float = 0.5
    yaw_omega_radps: float = 0.25
    yaw_phase_rad: float = 0.0

    def __post_init__(self) -> None:
        if not (self.duration > 0 and math.isfinite(self.duration)):
            raise ValueError(f"duration must be positive, got {self.duration}")

    def evaluate_many(self, ts: Sequence[float], order: int = 4) -> tuple[np.ndarray, np.ndarray]:
        """Same contract as :meth:`PolynomialReference.evaluate_many`."""
        t = np.clip(np.asarray(ts, dtype=float).reshape(-1), 0.0, self.duration)
        c = np.array([*self.center_m, self.yaw_offset_rad])
        a = np.array([*self.amplitude_m, self.yaw_amplitude_rad])
        w = np.array([*self.omega_radps, self.yaw_omega_radps])
        ph = np.array([*self.phase_rad, self.yaw_phase_rad])
        arg = t[:, None] * w + ph  # (N, 4)
        out = np.empty((t.size, order + 1, 4))
        for k in range(order + 1):
            # d^k/dt^k sin(ωt + φ) = ω^k sin(ωt + φ + kπ/2)
            out[:, k, :] = a * w**k * np.sin(arg + k * math.pi / 2)
        out[:, 0, :] += c
        return np.ascontiguousarray(out[..., :3]), np.ascontiguousarray(out[..., 3])

    def evaluate(self, t: float, order: int = 4) -> tuple[np.ndarray, np.ndarray]:
        """Position derivatives (order+1, 3) and yaw derivatives (order+1,) at time t (s)."""
        pos, yaw = self.evaluate_many([t], order)
        return pos[0], yaw[0]


def load_reference(path: str | os.PathLike) -> PolynomialReference:
    """Read ``traj.json`` (issue 5 item 5) into a :class:`PolynomialReference`.

    Raises
    ------
    OSError, json.JSONDecodeError, ValueError
    """
    with open(path, encoding="utf-8") as fh:
        data = json.load(fh)
    return PolynomialReference.from_dict(data)


def sample_reference(reference: Any, ts: np.ndarray, order: int = 4) -> np.ndarray:
    """Flat outputs and derivatives on a time grid, shape (N, order+1, 4): [x, y, z, ψ].

    Uses ``evaluate_many`` when the reference has it, else ``evaluate`` per time.
    """
    ts = np.asarray(ts, dtype=float).reshape(-1)
    many = getattr(reference, "evaluate_many", None)
    if callable(many):
        pos, yaw = many(ts, order)
    else:
        pairs = [reference.evaluate(float(t), order) for t in ts]
        pos = np.array([p for p, _ in pairs], dtype=float)
        yaw = np.array([y for _, y in pairs], dtype=float)
    pos = np.asarray(pos, dtype=float).reshape(ts.size, order + 1, 3)
    yaw = np.asarray(yaw, dtype=float).reshape(ts.size, order + 1)
    return np.concatenate([pos, yaw[..., None]], axis=-1)
