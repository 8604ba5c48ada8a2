"""Closed-loop tracking simulation: fixed-step RK4 with the command held over each step.

The controller runs at ``rate_hz`` (default 1 kHz, a digital controller) and its command is
held constant over the step (zero-order hold); the plant is integrated with classical RK4 over
the same step, the disturbance evaluated at the RK4 stage times. Commands are clipped to the
limits of :class:`~uavbench.control.params.QuadrotorParams` before they reach the plant.

Exit status (:class:`TrackingStatus`):

- ``completed``: ran to the end, no command clipped;
- ``saturated``: ran to the end, but some command was clipped by a limit (or the controller
  flagged an infeasible demand), so the controller's guarantees did not apply throughout;
- ``diverged``: stopped early on a non-finite state, |roll| or |pitch| beyond
  :data:`~uavbench.control.params.DIVERGENCE_TILT_RAD`, a position error beyond
  :data:`~uavbench.control.params.DIVERGENCE_POSITION_ERROR_M`, or an exception in the
  controller; the result holds the samples up to that point.

The hot loop works on Python floats (see :mod:`.dynamics`): 60 s at 1 kHz takes a few seconds
of CPU (measured in ``benchmarks/bench_control.py``).
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .dynamics import scalar_params, scalar_rhs
from .flatness import desired_roll_pitch
from .params import (
    DIVERGENCE_POSITION_ERROR_M,
    DIVERGENCE_TILT_RAD,
    LIMIT_TOLERANCE,
    PAPER_QUADROTOR,
    QuadrotorParams,
)
from .reference import sample_reference

__all__ = [
    "DEFAULT_SETTLE_WINDOW_S",
    "TrackingResult",
    "TrackingStatus",
    "nominal_initial_state",
    "simulate",
]

#: (t0, t0 + T) used for "after T" metrics when the controller declares none (paper §4: T = 5 s).
DEFAULT_SETTLE_WINDOW_S = (0.0, 5.0)

#: track.csv columns, in order
CSV_COLUMNS = (
    "t",
    "x",
    "y",
    "z",
    "vx",
    "vy",
    "vz",
    "phi",
    "theta",
    "psi",
    "dphi",
    "dtheta",
    "dpsi",
    "x_d",
    "y_d",
    "z_d",
    "phi_d",
    "theta_d",
    "psi_d",
    "F",
    "tau_x",
    "tau_y",
    "tau_z",
    "e_pos",
    "e_att",
    "saturated",
)


class TrackingStatus(enum.StrEnum):
    """Outcome of a tracking run."""

    COMPLETED = "completed"
    SATURATED = "saturated"
    DIVERGED = "diverged"


def _wrap(a: np.ndarray) -> np.ndarray:
    return np.remainder(a + np.pi, 2.0 * np.pi) - np.pi


@dataclass
class TrackingResult:
    """Samples of one run (N samples on the controller's grid) and how it ended.

    Attributes
    ----------
    t : ndarray (N,)
        s.
    state : ndarray (N, 12)
        See :mod:`.dynamics`.
    flat : ndarray (N, 5, 4)
        Reference (x, y, z, ψ) and derivatives 0..4.
    attitude_d : ndarray (N, 3)
        Desired attitude from the controller, rad.
    command : ndarray (N, 4)
        Applied (clipped) thrust N and torque N·m.
    saturated : ndarray (N,) of bool
    status : TrackingStatus
    message : str
        Why the run stopped early, if it did.
    controller : str
    disturbance : dict or None
        The disturbance's parameters (``to_dict()``), None when off.
    settle_window_s : (float, float)
        (t0, t0 + T) for the "after T" metrics.
    rate_hz, duration_s, wall_time_s : float
    """

    t: np.ndarray
    state: np.ndarray
    flat: np.ndarray
    attitude_d: np.ndarray
    command: np.ndarray
    saturated: np.ndarray
    status: TrackingStatus
    message: str
    controller: str
    disturbance: dict | None
    settle_window_s: tuple[float, float]
    rate_hz: float
    duration_s: float
    wall_time_s: float
    params: QuadrotorParams = field(default=PAPER_QUADROTOR)

    @property
    def position_error(self) -> np.ndarray:
        """X - X_d, m, shape (N, 3)."""
        return self.state[:, 0:3] - self.flat[:, 0, 0:3]

    @property
    def attitude_error(self) -> np.ndarray:
        """Θ - Θ_d (ψ wrapped), rad, shape (N, 3)."""
        err = self.state[:, 6:9] - self.attitude_d
        err[:, 2] = _wrap(err[:, 2])
        return err

    def to_pandas(self):
        """One row per sample with the columns of ``track.csv``."""
        import pandas as pd

        ep = np.linalg.norm(self.position_error, axis=1)
        ea = np.linalg.norm(self.attitude_error, axis=1)
        data = np.column_stack(
            [
                self.t,
                self.state,
                self.flat[:, 0, 0:3],
                self.attitude_d,
                self.command,
                ep,
                ea,
                self.saturated.astype(float),
            ]
        )
        df = pd.DataFrame(data, columns=list(CSV_COLUMNS))
        df["saturated"] = self.saturated
        return df

    def metrics(self) -> dict[str, Any]:
        """Summary numbers (the keys of ``metrics.json``); errors in m and rad."""
        ep = np.linalg.norm(self.position_error, axis=1)
        ea = np.linalg.norm(self.attitude_error, axis=1)
        t0, t_end = self.settle_window_s
        d_start = self.disturbance["start_s"] if self.disturbance else math.inf
        d_end = (
            self.disturbance["start_s"] + self.disturbance["duration_s"]
            if self.disturbance
            else math.inf
        )
        after = (self.t >= t_end) & (self.t < d_start)
        during = (self.t >= d_start) & (self.t < d_end)
        at_t = np.flatnonzero(self.t >= t_end - 0.5 / self.rate_hz)

        def mx(v: np.ndarray, mask: np.ndarray | None = None) -> float | None:
            v = v if mask is None else v[mask]
            return float(v.max()) if v.size else None

        return {
            "status": self.status.value,
            "message": self.message,
            "controller": self.controller,
            "disturbance": self.disturbance is not None,
            "disturbance_params": self.disturbance,
            "duration_s": self.duration_s,
            "simulated_s": float(self.t[-1]) if self.t.size else 0.0,
            "rate_hz": self.rate_hz,
            "steps": int(self.t.size - 1),
            "t0_s": t0,
            "prescribed_time_end_s": t_end,
            "rmse_position_m": float(np.sqrt(np.mean(ep**2))),
            "max_position_error_m": mx(ep),
            "position_error_at_T_m": float(ep[at_t[0]]) if at_t.size else None,
            "max_position_error_after_T_m": mx(ep, after),
            "max_position_error_during_disturbance_m": mx(ep, during),
            "rmse_attitude_rad": float(np.sqrt(np.mean(ea**2))),
            "max_attitude_error_rad": mx(ea),
            "max_attitude_error_after_T_rad": mx(ea, after),
            "max_thrust_n": mx(self.command[:, 0]),
            "max_torque_nm": mx(np.abs(self.command[:, 1:4]).max(axis=1)),
            "saturated_steps": int(self.saturated.sum()),
            "wall_time_s": self.wall_time_s,
        }


def nominal_initial_state(flat0: Any, gravity_mps2: float = 9.81) -> list[float]:
    """The state the reference implies at its start (differential flatness), 12 floats.

    Position and velocity from the reference; roll and pitch from eqs. (19-20) with the
    feedforward acceleration Ẍ_d + g z_I, their rates from its jerk; yaw and yaw rate from ψ_d.

    Parameters
    ----------
    flat0 : array_like, shape (5, 4)
        Reference rows (derivatives 0..4 of x, y, z, ψ) at the start.
    gravity_mps2 : float
    """
    f = np.asarray(flat0, dtype=float)
    ua = [float(f[2, 0]), float(f[2, 1]), max(float(f[2, 2]) + gravity_mps2, 1e-3)]
    phi, theta, dphi, dtheta, _, _ = desired_roll_pitch(
        ua, list(f[3, :3]), list(f[4, :3]), f[0, 3], f[1, 3], f[2, 3]
    )
    return [
        *map(float, f[0, :3]),
        *map(float, f[1, :3]),
        phi,
        theta,
        float(f[0, 3]),
        dphi,
        dtheta,
        float(f[1, 3]),
    ]


def simulate(
    controller: Any,
    reference: Any,
    params: QuadrotorParams = PAPER_QUADROTOR,
    *,
    duration_s: float | None = None,
    rate_hz: float = 1000.0,
    disturbance: Any = None,
    initial_offset: Sequence[float] | None = None,
    initial_state: Sequence[float] | None = None,
) -> TrackingResult:
    """Track ``reference`` with ``controller`` on the paper's quadrotor.

    Parameters
    ----------
    controller : callable
        ``controller(t, state, reference_rows) -> Command`` (see :mod:`.base`).
    reference : object
        ``duration`` and ``evaluate(t, order)`` (see :mod:`.reference`).
    params : QuadrotorParams
        Plant parameters and limits (the controller carries its own model copy).
    duration_s : float, optional
        Simulated time, s (default: the reference's duration).
    rate_hz : float
        Control and integration rate, Hz (default 1000).
    disturbance : callable, optional
        ``disturbance(ts) -> (N, 6)`` [d_p N, d_a N·m], e.g.
        :class:`~uavbench.control.disturbance.PaperDisturbance`. None: no disturbance.
    initial_offset : sequence of 12 float, optional
        Added to the initial state (position m, velocity m/s, angles rad, rates rad/s).
    initial_state : sequence of 12 float, optional
        Initial state; default: the reference's nominal state at t = 0 (flatness).

    Returns
    -------
    TrackingResult
    """
    if duration_s is None:
        duration_s = float(reference.duration)
    if not (duration_s > 0 and math.isfinite(duration_s)):
        raise ValueError(f"duration_s must be positive, got {duration_s}")
    if not (rate_hz > 0 and math.isfinite(rate_hz)):
        raise ValueError(f"rate_hz must be positive, got {rate_hz}")
    n = max(1, int(round(duration_s * rate_hz)))
    h = 1.0 / rate_hz
    ts = np.arange(n + 1) * h
    flat_arr = sample_reference(reference, ts, order=4)
    flat = flat_arr.tolist()
    if initial_state is None:
        x0 = nominal_initial_state(flat_arr[0], params.gravity_mps2)
    else:
        x0 = [float(v) for v in initial_state]
    if initial_offset is not None:
        off = [float(v) for v in initial_offset]
        if len(off) != 12:
            raise ValueError(f"initial_offset must have 12 entries, got {len(off)}")
        x0 = [a + b for a, b in zip(x0, off, strict=True)]
    if len(x0) != 12:
        raise ValueError(f"initial_state must have 12 entries, got {len(x0)}")
    if disturbance is not None:
        half = np.arange(2 * n + 1) * (0.5 * h)
        dist = np.asarray(disturbance(half), dtype=float).reshape(2 * n + 1, 6).tolist()
        dist_info = disturbance.to_dict() if hasattr(disturbance, "to_dict") else {}
        dist_info.setdefault("start_s", float(getattr(disturbance, "start_s", 0.0)))
        dist_info.setdefault("duration_s", float(getattr(disturbance, "duration_s", math.inf)))
    else:
        dist = None
        dist_info = None
    zero6 = [0.0] * 6
    minv = 1.0 / params.mass_kg
    if dist is None:
        fext = [[0.0, 0.0, 0.0]] * (n + 1)
    else:
        fext = [[d[0] * minv, d[1] * minv, d[2] * minv] for d in dist[::2]]

    pk = scalar_params(params)
    fmin, fmax = params.min_thrust_n, params.max_thrust_n
    tmax = params.max_torque_nm
    fmin_tol = fmin - LIMIT_TOLERANCE * max(1.0, abs(fmin))
    fmax_tol = fmax * (1.0 + LIMIT_TOLERANCE)
    tmax_tol = tmax * (1.0 + LIMIT_TOLERANCE)
    tilt = DIVERGENCE_TILT_RAD
    emax2 = DIVERGENCE_POSITION_ERROR_M**2
    hh, h6 = 0.5 * h, h / 6.0

    states, cmds, atts, sats = [], [], [], []
    status, message = TrackingStatus.COMPLETED, ""
    x = x0
    wall0 = time.perf_counter()
    for k in range(n + 1):
        t = k * h
        try:
            cmd = controller(t, x + fext[k], flat[k])  # measurement: state + f_ext
        except (ArithmeticError, ValueError) as exc:
            status, message = TrackingStatus.DIVERGED, f"controller failed at t={t:.4f} s: {exc}"
            break
        f = cmd.thrust_n
        t0_, t1_, t2_ = cmd.torque_nm
        sat = cmd.saturated or f < fmin_tol or f > fmax_tol
        sat = sat or abs(t0_) > tmax_tol or abs(t1_) > tmax_tol or abs(t2_) > tmax_tol
        if sat:
            f = min(max(f, fmin), fmax)
            t0_ = min(max(t0_, -tmax), tmax)
            t1_ = min(max(t1_, -tmax), tmax)
            t2_ = min(max(t2_, -tmax), tmax)
        states.append(x)
        cmds.append((f, t0_, t1_, t2_))
        atts.append(cmd.attitude_d_rad)
        sats.append(sat)
        if k == n:
            break
        ctrl = [f, t0_, t1_, t2_]
        if dist is None:
            ua = ub = uc = ctrl + zero6
        else:
            ua = ctrl + dist[2 * k]
            ub = ctrl + dist[2 * k + 1]
            uc = ctrl + dist[2 * k + 2]
        k1 = scalar_rhs(x, ua, pk)
        k2 = scalar_rhs([a + hh * b for a, b in zip(x, k1, strict=True)], ub, pk)
        k3 = scalar_rhs([a + hh * b for a, b in zip(x, k2, strict=True)], ub, pk)
        k4 = scalar_rhs([a + h * b for a, b in zip(x, k3, strict=True)], uc, pk)
        x = [
            a + h6 * (b1 + 2.0 * (b2 + b3) + b4)
            for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4, strict=True)
        ]
        r = flat[k + 1][0]
        dx, dy, dz = x[0] - r[0], x[1] - r[1], x[2] - r[2]
        err2 = dx * dx + dy * dy + dz * dz
        if not math.isfinite(err2 + x[6] + x[7] + x[8] + x[9] + x[10] + x[11]):
            status, message = TrackingStatus.DIVERGED, f"non-finite state at t={t + h:.4f} s"
            break
        if abs(x[6]) > tilt or abs(x[7]) > tilt:
            status = TrackingStatus.DIVERGED
            message = f"tilt beyond {math.degrees(tilt):.0f} deg at t={t + h:.4f} s"
            break
        if err2 > emax2:
            status = TrackingStatus.DIVERGED
            message = f"position error beyond {DIVERGENCE_POSITION_ERROR_M} m at t={t + h:.4f} s"
            break
    wall = time.perf_counter() - wall0

    m = len(states)
    sat_arr = np.array(sats, dtype=bool)
    if status is TrackingStatus.COMPLETED and sat_arr.any():
        status = TrackingStatus.SATURATED
        first = float(ts[int(np.argmax(sat_arr))])
        message = f"{int(sat_arr.sum())} steps clipped by limits (first at t={first:.4f} s)"
    window = getattr(controller, "settle_window_s", DEFAULT_SETTLE_WINDOW_S)
    return TrackingResult(
        t=ts[:m].copy(),
        state=np.array(states, dtype=float).reshape(m, 12),
        flat=flat_arr[:m].copy(),
        attitude_d=np.array(atts, dtype=float).reshape(m, 3),
        command=np.array(cmds, dtype=float).reshape(m, 4),
        saturated=sat_arr,
        status=status,
        message=message,
        controller=str(getattr(controller, "name", type(controller).__name__)),
        disturbance=dist_info,
        settle_window_s=(float(window[0]), float(window[1])),
        rate_hz=float(rate_hz),
        duration_s=float(duration_s),
        wall_time_s=wall,
        params=params,
    )
