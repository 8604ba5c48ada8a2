"""References that the controllers track: anything with ``duration`` and ``evaluate``.

The contract (met by the shared core's trajectory object, so ``control/`` never imports
``trajectory/``)::

    reference.duration                      # s
    reference.evaluate(t, order=4)          # -> (pos_derivs (order+1, 3), yaw_derivs (order+1,))

``t`` is clamped to [0, duration]; row k holds the k-th time derivative (m/s^k, rad/s^k).
An optional ``evaluate_many(ts, order=4) -> ((N, order+1, 3), (N, order+1))`` lets the
simulator sample a whole time grid at once; without it, ``evaluate`` is called per step.

Here:

- :class:`PolynomialReference`: a ``traj.json`` trajectory (schema and evaluation:
  :mod:`uavbench.core.trajfile`, :mod:`uavbench.core.polynomial`): piecewise polynomials in
  ascending powers of each segment's local time τ ∈ [0, T_i], derivatives taken
  analytically from the coefficients.
- :class:`LissajousReference`: a smooth closed-form reference (sinusoids per axis and for
  yaw), for tests, benchmarks and demos.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ..core.polynomial import Trajectory
from ..core.trajfile import read_trajectory, trajectory_from_dict

__all__ = [
    "LissajousReference",
    "PolynomialReference",
    "Reference",
    "load_reference",
    "sample_reference",
]


@runtime_checkable
class Reference(Protocol):
    """What a controller can track: flat outputs (X, ψ) and their derivatives over time."""

    duration: float

    def evaluate(self, t: float, order: int = 4) -> tuple[np.ndarray, np.ndarray]: ...


class PolynomialReference:
    """Piecewise-polynomial reference: the trajectory of a ``traj.json``.

    Parameters
    ----------
    segment_times_s : sequence of float, shape (S,)
        Segment durations T_i, s (positive). Segment i starts at Σ_{j<i} T_j; t = 0 is the
        start of the trajectory.
    coefficients : mapping
        ``{"x": [[c0, ..., cn] per segment], "y": ..., "z": ..., "yaw": ...}`` in ascending
        powers of the segment's local time τ (un-normalised: units m/s^k, rad/s^k).

    Raises
    ------
    ValueError
        Naming the offending field (the shared schema's validation).
    """

    #: highest derivative the controllers use (snap: the flatness map needs it)
    MAX_ORDER = 4

    def __init__(self, segment_times_s: Sequence[float], coefficients: Mapping[str, Any]) -> None:
        self.trajectory = trajectory_from_dict(
            {"segment_times_s": segment_times_s, "coefficients": coefficients}
        )

    @classmethod
    def from_trajectory(cls, trajectory: Trajectory) -> PolynomialReference:
        """Wrap an already validated trajectory."""
        ref = cls.__new__(cls)
        ref.trajectory = trajectory
        return ref

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> PolynomialReference:
        """Build from a parsed ``traj.json`` (extra keys are ignored).

        Raises
        ------
        ValueError
            Naming the offending field.
        """
        return cls.from_trajectory(trajectory_from_dict(data))

    @property
    def segment_times_s(self) -> tuple[float, ...]:
        """Segment durations, s."""
        return tuple(float(v) for v in self.trajectory.segment_times)

    @property
    def duration(self) -> float:
        """Total duration, s."""
        return self.trajectory.duration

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
        return self.trajectory.sample(np.asarray(ts, dtype=float).reshape(-1), order)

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
    """Read ``traj.json`` into a :class:`PolynomialReference`.

    Raises
    ------
    OSError, json.JSONDecodeError, ValueError
    """
    return PolynomialReference.from_trajectory(read_trajectory(path))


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
