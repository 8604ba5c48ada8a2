"""Time allocation: segment durations for the QP, as strategies chosen by name.

Every mode maps control points to segment times ``T_i`` (s). Modes (:data:`TIMING_MODES`):

``average``
    ``T_i = d_i / v`` with ``d_i`` the straight distance between control points ``i`` and
    ``i+1`` and ``v`` the average speed (paper §4: 2 m/s).
``trapezoid``
    One trapezoidal speed profile over the whole polyline through the control points:
    accelerate from rest at ``accel_mps2`` to ``speed_mps``, cruise, decelerate to rest at
    the goal (triangular if the path is too short to reach the cruise speed). ``T_i`` is the
    time the profile takes between the arc lengths of control points ``i`` and ``i+1``.
    *Our decision:* one profile for the whole path rather than one per segment (a profile
    per segment would stop at every control point, which the QP's continuity then smooths
    into a slow, wavy trajectory).
``toppra``
    Time-optimal path parametrisation (toppra's TOPPRA, seidel solver) of a cubic spline
    through the control points (toppra's ``SplineInterpolator``, parametrised by chord
    length, not-a-knot ends) under *per-axis* velocity (``speed_mps``) and acceleration
    (``accel_mps2``) limits, rest to rest. The control points' path positions are grid
    points, so ``T_i`` is the time between them; the QP is then solved with these times.
    toppra's failure return (``ParameterizationReturnCode`` other than ``Ok``, or NaN in the
    profile) raises :class:`TimingError` naming the code — never a silent fallback.

To add a mode: implement the :class:`TimingMode` protocol (``name`` and
``allocate(control_points, params) -> TimingResult``) and register it in
:data:`TIMING_MODES` as ``"module:Class"``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .interpolation import ControlPoints
from .strategies import instantiate

__all__ = [
    "TIMING_MODES",
    "AverageSpeedTiming",
    "TimingError",
    "TimingMode",
    "TimingParams",
    "TimingResult",
    "ToppraTiming",
    "TrapezoidTiming",
    "allocate_times",
    "get_timing",
]


class TimingError(RuntimeError):
    """A timing mode could not produce segment times (e.g. toppra failed)."""


@runtime_checkable
class TimingMode(Protocol):
    """A time-allocation strategy (registered by name in :data:`TIMING_MODES`).

    ``allocate`` returns positive, finite segment times, one per segment of the control
    points, or raises :class:`TimingError`; it never falls back silently to another mode.
    """

    name: str

    def allocate(self, cps: ControlPoints, params: TimingParams) -> TimingResult: ...


@dataclass(frozen=True)
class TimingParams:
    """Time-allocation parameters.

    Parameters
    ----------
    speed_mps : float
        Average speed for ``average`` (paper §4: 2 m/s); cruise speed for ``trapezoid``;
        per-axis velocity limit for ``toppra``.
    accel_mps2 : float
        Acceleration for ``trapezoid`` and per-axis acceleration limit for ``toppra``,
        m/s^2. The paper gives none; 1 m/s^2 is our choice (its Fig. 12 accelerations stay
        within +-1).
    toppra_grid_step_m : float
        Largest spacing of toppra's grid along the spline, m (plus every control point).
    """

    speed_mps: float = 2.0
    accel_mps2: float = 1.0
    toppra_grid_step_m: float = 0.25

    def __post_init__(self) -> None:
        for name in ("speed_mps", "accel_mps2", "toppra_grid_step_m"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be a positive number, got {v!r}")


@dataclass
class TimingResult:
    """Segment times and what the mode learnt on the way.

    Attributes
    ----------
    segment_times_s : ndarray, shape (m,)
    mode : str
    details : dict
        Mode-specific numbers (e.g. toppra's duration and return code).
    reference : object or None
        toppra: its time-parametrised spline (callable ``ref(ts, order)`` with
        ``ref.duration``), so its limits can be checked on its own output.
    """

    segment_times_s: np.ndarray
    mode: str
    details: dict[str, Any] = field(default_factory=dict)
    reference: Any = None


def _check(times: np.ndarray, mode: str) -> np.ndarray:
    if not (np.all(np.isfinite(times)) and np.all(times > 0)):
        raise TimingError(f"timing {mode}: non-positive or non-finite segment time")
    return times


class AverageSpeedTiming:
    """``T_i = d_i / speed`` (paper §4)."""

    name = "average"

    def allocate(self, cps: ControlPoints, params: TimingParams) -> TimingResult:
        times = cps.chord_lengths() / params.speed_mps
        return TimingResult(_check(times, self.name), self.name)


def trapezoid_time_at(s: np.ndarray, length: float, v: float, a: float) -> np.ndarray:
    """Time at arc length ``s`` of a rest-to-rest trapezoidal profile over ``length``.

    Parameters
    ----------
    s : ndarray
        Arc lengths in ``[0, length]``, m.
    length : float
        Total length, m.
    v, a : float
        Cruise speed (m/s) and acceleration (m/s^2).
    """
    s = np.asarray(s, dtype=float)
    d_acc = v * v / (2 * a)
    if 2 * d_acc > length:  # triangular: peak speed sqrt(a L)
        d_acc = 0.5 * length
        v = math.sqrt(a * length)
    t_acc = v / a
    t_cruise = (length - 2 * d_acc) / v
    t_total = 2 * t_acc + t_cruise
    out = np.empty_like(s)
    acc = s <= d_acc
    dec = s >= length - d_acc
    cru = ~(acc | dec)
    out[acc] = np.sqrt(2 * s[acc] / a)
    out[cru] = t_acc + (s[cru] - d_acc) / v
    out[dec] = t_total - np.sqrt(np.maximum(2 * (length - s[dec]) / a, 0.0))
    return out


class TrapezoidTiming:
    """One rest-to-rest trapezoidal speed profile over the polyline (module docstring)."""

    name = "trapezoid"

    def allocate(self, cps: ControlPoints, params: TimingParams) -> TimingResult:
        s = np.concatenate([[0.0], np.cumsum(cps.chord_lengths())])
        t = trapezoid_time_at(s, float(s[-1]), params.speed_mps, params.accel_mps2)
        return TimingResult(
            _check(np.diff(t), self.name), self.name, details={"profile_duration_s": t[-1]}
        )


class ToppraTiming:
    """toppra time-optimal parametrisation of a spline through the control points."""

    name = "toppra"

    def allocate(self, cps: ControlPoints, params: TimingParams) -> TimingResult:
        import logging

        import toppra
        import toppra.algorithm as algo
        import toppra.constraint as constraint

        logging.getLogger("toppra").setLevel(logging.ERROR)  # we report failures ourselves
        knots = np.concatenate([[0.0], np.cumsum(cps.chord_lengths())])
        path = toppra.SplineInterpolator(knots, cps.points)
        grid = [knots[:1]]
        for s0, s1 in zip(knots[:-1], knots[1:], strict=True):
            k = max(2, math.ceil((s1 - s0) / params.toppra_grid_step_m))
            grid.append(np.linspace(s0, s1, k + 1)[1:])
        gridpoints = np.concatenate(grid)
        knot_idx = np.searchsorted(gridpoints, knots)
        dof = cps.points.shape[1]
        vlim = np.column_stack([-np.full(dof, params.speed_mps), np.full(dof, params.speed_mps)])
        alim = np.column_stack([-np.full(dof, params.accel_mps2), np.full(dof, params.accel_mps2)])
        pc_vel = constraint.JointVelocityConstraint(vlim)
        pc_acc = constraint.JointAccelerationConstraint(alim)
        instance = algo.TOPPRA(
            [pc_vel, pc_acc],
            path,
            gridpoints=gridpoints,
            solver_wrapper="seidel",
            parametrizer="ParametrizeConstAccel",
        )
        try:
            instance.compute_parameterization(0.0, 0.0)
        except Exception as exc:  # toppra raises its own exception types on bad input
            raise TimingError(f"timing toppra: {type(exc).__name__}: {exc}") from exc
        data = instance.problem_data
        code = data.return_code
        if code != algo.ParameterizationReturnCode.Ok:
            raise TimingError(
                f"timing toppra: parametrisation failed with {code.name} ({code.value})"
            )
        sd = np.asarray(data.sd_vec, dtype=float)
        if sd.shape != gridpoints.shape or not np.all(np.isfinite(sd)):
            raise TimingError("timing toppra: path velocity profile contains NaN")
        # constant path acceleration between grid points: dt = 2 ds / (sd_k + sd_{k+1})
        denom = sd[:-1] + sd[1:]
        if np.any(denom <= 0):
            raise TimingError("timing toppra: zero path velocity inside the path")
        t_grid = np.concatenate([[0.0], np.cumsum(2.0 * np.diff(gridpoints) / denom)])
        times = np.diff(t_grid[knot_idx])
        import toppra.parametrizer as tparam

        reference = tparam.ParametrizeConstAccel(path, gridpoints, sd)
        ref = _ToppraReference(reference, float(t_grid[-1]))
        return TimingResult(
            _check(times, self.name),
            self.name,
            details={
                "toppra_duration_s": float(t_grid[-1]),
                "return_code": code.name,
                "grid_points": int(gridpoints.size),
            },
            reference=ref,
        )


class _ToppraReference:
    """toppra's output trajectory with our calling convention."""

    def __init__(self, traj: Any, duration: float) -> None:
        self._traj = traj
        self.duration = duration

    def __call__(self, ts: np.ndarray, order: int = 0) -> np.ndarray:
        ts = np.clip(np.asarray(ts, dtype=float), 0.0, self._traj.path_interval[1])
        return np.asarray(self._traj(ts, order))


#: Mode name -> "module:Class" under uavbench.trajectory (imported on first use).
TIMING_MODES: dict[str, str] = {
    "average": "timing:AverageSpeedTiming",
    "trapezoid": "timing:TrapezoidTiming",
    "toppra": "timing:ToppraTiming",
}


def get_timing(name: str) -> TimingMode:
    """Instantiate a timing strategy by name."""
    mode = instantiate(TIMING_MODES, name, "timing: unknown mode")
    if not isinstance(mode, TimingMode):
        raise TypeError(f"timing: {TIMING_MODES[name]} does not implement the TimingMode protocol")
    return mode


def allocate_times(
    cps: ControlPoints, mode: str = "average", params: TimingParams | None = None
) -> TimingResult:
    """Segment times for ``cps`` under timing ``mode`` (see module docstring)."""
    return get_timing(mode).allocate(cps, params or TimingParams())
