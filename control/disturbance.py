"""Exogenous disturbances: functions of time returning (d_p, d_a) on a time grid.

To add one: any object with ``__call__(ts) -> ndarray (N, 6)`` (d_p in N, then d_a in N·m)
and a ``to_dict()`` for the metrics file works with :func:`~uavbench.control.simulate.simulate`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["PaperDisturbance"]


@dataclass(frozen=True)
class PaperDisturbance:
    """The paper's test disturbances (§4), switched on at ``start_s``.

    d_p = [10 sin t, 10 sin t, 10 sin 0.5t] N,  d_a = [0.1 sin t, 0.1 cos t, 0.2 sin 0.5t] N·m,
    active for start_s <= t < start_s + duration_s, zero otherwise. ``t`` is the absolute
    simulation time, as in the paper's formulas (so the signals do not restart at zero when
    switched on: at t = 10 s, d_p = [-5.44, -5.44, -9.59] N).

    Attributes
    ----------
    start_s : float
        Switch-on time, s (paper: 10).
    duration_s : float
        How long it stays on, s (paper: until the end, ``inf``).
    force_amplitude_n : 3-tuple
        (paper: 10, 10, 10 N).
    force_omega_radps : 3-tuple
        (paper: 1, 1, 0.5 rad/s).
    torque_amplitude_nm : 3-tuple
        (paper: 0.1, 0.1, 0.2 N·m).
    torque_omega_radps : 3-tuple
        (paper: 1, 1, 0.5 rad/s).
    torque_phase_rad : 3-tuple
        (paper: sin, cos, sin → 0, π/2, 0).
    """

    start_s: float = 10.0
    duration_s: float = math.inf
    force_amplitude_n: tuple[float, float, float] = (10.0, 10.0, 10.0)
    force_omega_radps: tuple[float, float, float] = (1.0, 1.0, 0.5)
    torque_amplitude_nm: tuple[float, float, float] = (0.1, 0.1, 0.2)
    torque_omega_radps: tuple[float, float, float] = (1.0, 1.0, 0.5)
    torque_phase_rad: tuple[float, float, float] = (0.0, math.pi / 2, 0.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start_s) and self.start_s >= 0):
            raise ValueError(f"start_s must be >= 0, got {self.start_s}")
        if not self.duration_s > 0:
            raise ValueError(f"duration_s must be positive, got {self.duration_s}")

    @property
    def end_s(self) -> float:
        return self.start_s + self.duration_s

    def __call__(self, ts: Sequence[float]) -> np.ndarray:
        """Disturbances at times ``ts`` (s): shape (N, 6), [d_p (N), d_a (N·m)]."""
        t = np.asarray(ts, dtype=float).reshape(-1, 1)
        dp = np.asarray(self.force_amplitude_n) * np.sin(np.asarray(self.force_omega_radps) * t)
        da = np.asarray(self.torque_amplitude_nm) * np.sin(
            np.asarray(self.torque_omega_radps) * t + np.asarray(self.torque_phase_rad)
        )
        on = (t >= self.start_s) & (t < self.end_s)
        return np.where(on, np.concatenate([dp, da], axis=1), 0.0)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["kind"] = "paper"
        return d
