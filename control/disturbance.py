"""Exogenous disturbances: functions of time returning (d_p, d_a) on a time grid.

The paper (§4) introduces "instantaneous disturbances d_p = [10 sin t, 10 sin t, 10 sin 0.5t],
d_a = [0.1 sin t, 0.1 cos t, 0.2 sin 0.5t] ... at time 10 s" and reports that "both errors
rapidly converge after the disturbance". We read this as a pulse: the paper's signals, on
from ``start_s`` = 10 s for ``duration_s`` = :data:`DEFAULT_PULSE_S` = 1 s, zero otherwise.
Why 1 s (measured in ``docs/control.md``): a disturbance that stops is what "after the
disturbance" needs; 1 s is a fifth of the prescribed time T = 5 s and a sixth of the fastest
component's period (2π s), so it is short at the scale of the flight and of the law, yet
nine time constants of the law's slowest pole after T (9.28 s⁻¹), so the law's peak error is
fully developed: 1.5 and 2 s pulses raise the prescribed law's peak error by 0.4 %, while a
0.75 s pulse stays 3.7 % below it.
The persistent reading (``duration_s = inf``, :meth:`PaperDisturbance.persistent`) stays
available as a stress test: 10 N on 1.12 kg needs tilts up to 80° and, near t = 15.7 s,
a vertical thrust near zero, which no limits admit.

To add one: any object with ``__call__(ts) -> ndarray (N, 6)`` (d_p in N, then d_a in N·m),
``start_s``, ``duration_s`` and a ``to_dict()`` for the metrics file works with
:func:`~uavbench.control.simulate.simulate`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["DEFAULT_PULSE_S", "DEFAULT_START_S", "PaperDisturbance"]

#: When the paper's disturbance switches on, s (paper §4).
DEFAULT_START_S = 10.0
#: How long it stays on by default, s (ours: the pulse reading, module docstring).
DEFAULT_PULSE_S = 1.0


@dataclass(frozen=True)
class PaperDisturbance:
    """The paper's test disturbances (§4), on for ``start_s <= t < start_s + duration_s``.

    d_p = [10 sin t, 10 sin t, 10 sin 0.5t] N,  d_a = [0.1 sin t, 0.1 cos t, 0.2 sin 0.5t] N·m,
    active for start_s <= t < start_s + duration_s, zero otherwise. ``t`` is the absolute
    simulation time, as in the paper's formulas (so the signals do not restart at zero when
    switched on: at t = 10 s, d_p = [-5.44, -5.44, -9.59] N).

    Attributes
    ----------
    start_s : float
        Switch-on time, s (paper: 10).
    duration_s : float
        How long it stays on, s (default :data:`DEFAULT_PULSE_S`; ``inf``: the persistent
        stress test).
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

    start_s: float = DEFAULT_START_S
    duration_s: float = DEFAULT_PULSE_S
    force_amplitude_n: tuple[float, float, float] = (10.0, 10.0, 10.0)
    force_omega_radps: tuple[float, float, float] = (1.0, 1.0, 0.5)
    torque_amplitude_nm: tuple[float, float, float] = (0.1, 0.1, 0.2)
    torque_omega_radps: tuple[float, float, float] = (1.0, 1.0, 0.5)
    torque_phase_rad: tuple[float, float, float] = (0.0, math.pi / 2, 0.0)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start_s) and self.start_s >= 0):
            raise ValueError(f"start_s must be >= 0, got {self.start_s}")
        if not self.duration_s > 0:
            raise ValueError(
                f"duration_s must be positive (inf: persistent), got {self.duration_s}"
            )

    @classmethod
    def persistent(cls, start_s: float = DEFAULT_START_S) -> PaperDisturbance:
        """The stress test: the paper's signals from ``start_s`` to the end of the flight."""
        return cls(start_s=start_s, duration_s=math.inf)

    @property
    def end_s(self) -> float:
        """When it switches off, s (``inf`` when persistent)."""
        return self.start_s + self.duration_s

    @property
    def is_persistent(self) -> bool:
        return math.isinf(self.duration_s)

    @property
    def label(self) -> str:
        """How reports name it: ``"pulse 10-11 s"`` or ``"persistent from 10 s (stress test)"``."""
        if self.is_persistent:
            return f"persistent from {self.start_s:g} s (stress test)"
        return f"pulse {self.start_s:g}-{self.end_s:g} s"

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
        """Parameters for ``metrics.json`` (``duration_s`` and ``end_s`` are None when
        persistent)."""
        d = asdict(self)
        d["kind"] = "paper"
        d["reading"] = "persistent (stress test)" if self.is_persistent else "pulse"
        d["label"] = self.label
        if self.is_persistent:
            d["duration_s"] = None
        d["end_s"] = None if self.is_persistent else self.end_s
        return d
