"""Closed-loop tracking simulation: fixed-step RK4 with the command held over each step.

The controller runs at ``rate_hz`` (default 1 kHz, a digital controller) and its command is
held constant over the step (zero-order hold); the plant is integrated with classical RK4 over
the same step, the disturbance evaluated at the RK4 stage times. Commands are clipped to the
limits of :class:`~uavbench.control.params.QuadrotorParams` before they reach the plant.

Exit status (:class:`TrackingStatus`), each with its reason (:attr:`TrackingResult.reason`):

- ``completed``: ran to the end, no command clipped;
- ``saturated``: ran to the end, but some command was clipped by a limit, so the controller's
  guarantees did not apply throughout. :attr:`TrackingResult.saturation` says which limit,
  on how many steps and when: ``thrust_max``, ``thrust_min``, ``torque`` (clipped here, by
  the plant's actuators) or the limits the controller applies itself (``tilt``,
  ``vertical_accel``, see :class:`~uavbench.control.base.Command`);
- ``diverged``: stopped early; :attr:`TrackingResult.divergence` names the bound crossed and
  when: ``tilt`` (|roll| or |pitch| beyond
  :data:`~uavbench.control.params.DIVERGENCE_TILT_RAD`), ``position_error`` (beyond
  :data:`~uavbench.control.params.DIVERGENCE_POSITION_ERROR_M`), ``non_finite`` (the state),
  or ``controller_error`` (the controller raised). The result holds the samples up to that
  point.

Metric windows (:meth:`TrackingResult.metrics`), the same for every run so that rows of a
table compare: with t0 + T the end of the controller's prescribed time and [d0, d1) the
disturbance window (the configured one, also for a run flown without it):

- ``after_T``: [t0 + T, end];
- ``before_disturbance``: [t0 + T, d0);
- ``during_disturbance``: [d0, d1);
- ``recovery``: [d1, d1 + T);
- ``after_recovery``: [d1 + T, end] (empty when the disturbance is persistent).

A window the run did not reach (it diverged earlier, or the flight is shorter) gives None.

The hot loop works on Python floats (see :mod:`.dynamics`): 60 s at 1 kHz takes a few seconds
of CPU (measured in ``benchmarks/bench_control.py``).
"""

from __future__ import annotations

import enum
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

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

if TYPE_CHECKING:  # pandas is imported on first use
    import pandas as pd

#: Names of the limits the simulator clips (the actuators'), as in ``TrackingResult.saturation``.
LIMIT_THRUST_MAX = "thrust_max"
LIMIT_THRUST_MIN = "thrust_min"
LIMIT_TORQUE = "torque"
#: Recorded when a controller sets ``Command.saturated`` without naming its limit.
LIMIT_UNNAMED = "controller"
#: Names of the metric windows, in order (module docstring).
WINDOWS = ("after_T", "before_disturbance", "during_disturbance", "recovery", "after_recovery")

__all__ = [
    "DEFAULT_SETTLE_WINDOW_S",
    "LIMIT_THRUST_MAX",
    "LIMIT_THRUST_MIN",
    "LIMIT_TORQUE",
    "LIMIT_UNNAMED",
    "WINDOWS",
    "TrackingResult",
    "TrackingStatus",
    "nominal_initial_state",
    "saturation_text",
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
        True where a command was clipped by any limit.
    status : TrackingStatus
    message : str
        The reason for a status other than completed (same as :attr:`reason`).
    controller : str
    disturbance : dict or None
        The disturbance's parameters (``to_dict()``), None when off.
    settle_window_s : (float, float)
        (t0, t0 + T) for the "after T" metrics.
    rate_hz, duration_s, wall_time_s : float
    params : QuadrotorParams
        The plant, with the limits it applied.
    saturation : dict
        Per limit name that clipped at least one step: ``{"steps", "first_s", "last_s"}``.
    divergence : dict or None
        The bound crossed: ``{"bound", "t_s", ...}`` with the bound's value and the value
        reached; None unless diverged.
    disturbance_window_s : (float, float) or None
        [d0, d1) the metric windows are cut at (d1 = inf when persistent); None: no
        disturbance windows.
    controller_info : dict
        The controller's ``describe()``, when it has one (gains, feed-forward law).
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
    saturation: dict[str, dict[str, Any]] = field(default_factory=dict)
    divergence: dict[str, Any] | None = None
    disturbance_window_s: tuple[float, float] | None = None
    controller_info: dict[str, Any] = field(default_factory=dict)

    @property
    def reason(self) -> str:
        """Why the status is not ``completed`` (empty when it is)."""
        return self.message

    @property
    def tilt_rad(self) -> np.ndarray:
        """Angle between the body z axis and the vertical, rad, shape (N,)."""
        c = np.cos(self.state[:, 6]) * np.cos(self.state[:, 7])
        return np.arccos(np.clip(c, -1.0, 1.0))

    def windows_s(self) -> dict[str, tuple[float, float] | None]:
        """The metric windows [start, end), s (module docstring); None where undefined."""
        t0, t_end = self.settle_window_s
        T = t_end - t0
        end = self.duration_s
        out: dict[str, tuple[float, float] | None] = {"after_T": (t_end, end)}
        if self.disturbance_window_s is None:
            out.update(dict.fromkeys(WINDOWS[1:]))
            return out
        d0, d1 = self.disturbance_window_s
        out["before_disturbance"] = (t_end, d0)
        out["during_disturbance"] = (d0, d1) if math.isfinite(d1) else (d0, end)
        finite = math.isfinite(d1)
        out["recovery"] = (d1, d1 + T) if finite else None
        out["after_recovery"] = (d1 + T, end) if finite else None
        return out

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

    def to_pandas(self) -> pd.DataFrame:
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
        """Summary numbers (the keys of ``metrics.json``); errors in m and rad.

        ``max_*_<window>`` is the largest error over that window (module docstring); the
        windows themselves are recorded under ``windows_s``. None: the run has no sample in
        the window.
        """
        ep = np.linalg.norm(self.position_error, axis=1)
        ea = np.linalg.norm(self.attitude_error, axis=1)
        t0, t_end = self.settle_window_s
        windows = self.windows_s()
        # the last sample sits at the end time itself: windows ending at the end include it
        last = self.duration_s

        def mask(name: str) -> np.ndarray | None:
            w = windows[name]
            if w is None:
                return None
            lo, hi = w
            if hi >= last:
                return self.t >= lo
            return (self.t >= lo) & (self.t < hi)

        def mx(v: np.ndarray, name: str | None = None) -> float | None:
            if name is not None:
                m = mask(name)
                if m is None:
                    return None
                v = v[m]
            return float(v.max()) if v.size else None

        at_t = np.flatnonzero(self.t >= t_end - 0.5 / self.rate_hz)
        thrust = self.command[:, 0]
        hover = self.params.hover_thrust_n
        out = {
            "status": self.status.value,
            "reason": self.reason,
            "message": self.message,
            "saturation": self.saturation,
            "divergence": self.divergence,
            "controller": self.controller,
            "controller_params": self.controller_info,
            "disturbance": self.disturbance is not None,
            "disturbance_params": self.disturbance,
            "limits": self.params.limits_dict(),
            "duration_s": self.duration_s,
            "simulated_s": float(self.t[-1]) if self.t.size else 0.0,
            "rate_hz": self.rate_hz,
            "steps": int(self.t.size - 1),
            "t0_s": t0,
            "prescribed_time_end_s": t_end,
            "windows_s": {k: (list(v) if v is not None else None) for k, v in windows.items()},
            "rmse_position_m": float(np.sqrt(np.mean(ep**2))),
            "max_position_error_m": mx(ep),
            "position_error_at_T_m": float(ep[at_t[0]]) if at_t.size else None,
        }
        for name in WINDOWS:
            out[f"max_position_error_{name}_m"] = mx(ep, name)
        out.update(
            {
                "rmse_attitude_rad": float(np.sqrt(np.mean(ea**2))),
                "max_attitude_error_rad": mx(ea),
                "max_attitude_error_after_T_rad": mx(ea, "after_T"),
                "max_attitude_error_after_recovery_rad": mx(ea, "after_recovery"),
                "max_tilt_deg": mx(np.degrees(self.tilt_rad)),
                "max_thrust_n": mx(thrust),
                "min_thrust_n": float(thrust.min()) if thrust.size else None,
                "max_thrust_to_weight": mx(thrust / hover) if hover > 0 else None,
                "max_torque_nm": mx(np.abs(self.command[:, 1:4]).max(axis=1)),
                "saturated_steps": int(self.saturated.sum()),
                "wall_time_s": self.wall_time_s,
            }
        )
        return out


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
    disturbance_window_s: tuple[float, float] | None = None,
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
    disturbance_window_s : (float, float), optional
        [d0, d1) s at which the metric windows are cut (module docstring). Default: the
        disturbance's own (``start_s``, ``start_s + duration_s``). Give it for a run
        without disturbance to measure it over the same windows as a disturbed one.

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
    x0 = _initial_state(flat_arr[0], params, initial_state, initial_offset)
    dist, dist_info, disturbance_window_s = _sample_disturbance(
        disturbance, n, h, disturbance_window_s
    )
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
    clipped: dict[str, list] = {}  # limit -> [steps, first t, last t]
    status, message = TrackingStatus.COMPLETED, ""
    divergence = None
    x = x0
    wall0 = time.perf_counter()
    # The step loop stays inline, as measured (benchmarks/bench_control.py, "timing"); what
    # runs only on a clipped step or on the last one is in helpers.
    for k in range(n + 1):
        t = k * h
        try:
            cmd = controller(t, x + fext[k], flat[k])  # measurement: state + f_ext
        except (ArithmeticError, ValueError) as exc:
            status = TrackingStatus.DIVERGED
            message = f"controller failed at t={t:.4f} s: {exc}"
            divergence = {"bound": "controller_error", "t_s": round(t, 9), "error": str(exc)}
            break
        f = cmd.thrust_n
        t0_, t1_, t2_ = cmd.torque_nm
        torque_over = abs(t0_) > tmax_tol or abs(t1_) > tmax_tol or abs(t2_) > tmax_tol
        sat = cmd.saturated or f < fmin_tol or f > fmax_tol or torque_over
        if sat:
            names = _limits_hit(cmd, f > fmax_tol, f < fmin_tol, torque_over)
            _count_clipped(clipped, names, t)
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
        if (
            not math.isfinite(err2 + x[6] + x[7] + x[8] + x[9] + x[10] + x[11])
            or abs(x[6]) > tilt
            or abs(x[7]) > tilt
            or err2 > emax2
        ):
            status = TrackingStatus.DIVERGED
            message, divergence = _divergence(x, err2, t + h)
            break
    wall = time.perf_counter() - wall0

    m = len(states)
    saturation = {
        name: {"steps": c, "first_s": round(first, 9), "last_s": round(last, 9)}
        for name, (c, first, last) in clipped.items()
    }
    if saturation:
        text = saturation_text(saturation, params)
        if status is TrackingStatus.COMPLETED:
            status, message = TrackingStatus.SATURATED, text
        else:
            message += f"; before that, {text}"
    window = getattr(controller, "settle_window_s", DEFAULT_SETTLE_WINDOW_S)
    return TrackingResult(
        t=ts[:m].copy(),
        state=np.array(states, dtype=float).reshape(m, 12),
        flat=flat_arr[:m].copy(),
        attitude_d=np.array(atts, dtype=float).reshape(m, 3),
        command=np.array(cmds, dtype=float).reshape(m, 4),
        saturated=np.array(sats, dtype=bool),
        status=status,
        message=message,
        controller=str(getattr(controller, "name", type(controller).__name__)),
        disturbance=dist_info,
        settle_window_s=(float(window[0]), float(window[1])),
        rate_hz=float(rate_hz),
        duration_s=float(duration_s),
        wall_time_s=wall,
        params=params,
        saturation=saturation,
        divergence=divergence,
        disturbance_window_s=disturbance_window_s,
        controller_info=dict(controller.describe()) if hasattr(controller, "describe") else {},
    )


def _initial_state(
    flat0: np.ndarray,
    params: QuadrotorParams,
    initial_state: Sequence[float] | None,
    initial_offset: Sequence[float] | None,
) -> list[float]:
    """The 12 initial state values: given or nominal, plus the offset (validated)."""
    if initial_state is None:
        x0 = nominal_initial_state(flat0, params.gravity_mps2)
    else:
        x0 = [float(v) for v in initial_state]
    if initial_offset is not None:
        off = [float(v) for v in initial_offset]
        if len(off) != 12:
            raise ValueError(f"initial_offset must have 12 entries, got {len(off)}")
        x0 = [a + b for a, b in zip(x0, off, strict=True)]
    if len(x0) != 12:
        raise ValueError(f"initial_state must have 12 entries, got {len(x0)}")
    return x0


def _sample_disturbance(
    disturbance: Any, n: int, h: float, window_s: tuple[float, float] | None
) -> tuple[list[list[float]] | None, dict[str, Any] | None, tuple[float, float] | None]:
    """The disturbance at the RK4 stage times, its description and the metric window.

    Returns ``(rows, info, window)``: ``rows[j]`` is the 6-vector at ``j h / 2`` (None: no
    disturbance); ``window`` is ``window_s`` validated, or the disturbance's own when None.
    """
    rows: list[list[float]] | None = None
    info: dict[str, Any] | None = None
    if disturbance is not None:
        half = np.arange(2 * n + 1) * (0.5 * h)
        rows = np.asarray(disturbance(half), dtype=float).reshape(2 * n + 1, 6).tolist()
        info = disturbance.to_dict() if hasattr(disturbance, "to_dict") else {}
        d_start = float(getattr(disturbance, "start_s", 0.0))
        d_len = float(getattr(disturbance, "duration_s", math.inf))
        info.setdefault("start_s", d_start)
        info.setdefault("duration_s", d_len if math.isfinite(d_len) else None)
        if window_s is None:
            window_s = (d_start, d_start + d_len)
    if window_s is not None:
        d0, d1 = (float(v) for v in window_s)
        if not (math.isfinite(d0) and d1 > d0):
            raise ValueError(f"disturbance_window_s must be (d0, d1) with d1 > d0, got {d0}, {d1}")
        window_s = (d0, d1)
    return rows, info, window_s


def _limits_hit(cmd: Any, thrust_over: bool, thrust_under: bool, torque_over: bool) -> list[str]:
    """Names of the limits a clipped command hit: the controller's own, then the plant's."""
    names: list[str] = []
    if cmd.saturated:
        limit = getattr(cmd, "limit", "")
        names += limit.split("+") if limit else [LIMIT_UNNAMED]
    if thrust_over:
        names.append(LIMIT_THRUST_MAX)
    elif thrust_under:
        names.append(LIMIT_THRUST_MIN)
    if torque_over:
        names.append(LIMIT_TORQUE)
    return names


def _count_clipped(clipped: dict[str, list], names: list[str], t: float) -> None:
    """Count a clipped step at ``t`` for each limit: ``clipped[name] = [steps, first, last]``."""
    for name in names:
        rec = clipped.get(name)
        if rec is None:
            clipped[name] = [1, t, t]
        else:
            rec[0] += 1
            rec[2] = t


def _divergence(x: list[float], err2: float, t: float) -> tuple[str, dict[str, Any]]:
    """The reason and record of the first divergence bound the state ``x`` crossed at ``t``.

    ``err2`` is the squared position error, m². Checked in order: a non-finite state, the
    tilt bound, the position-error bound.
    """
    tilt = DIVERGENCE_TILT_RAD
    if not math.isfinite(err2 + x[6] + x[7] + x[8] + x[9] + x[10] + x[11]):
        return f"non-finite state at t={t:.4f} s", {"bound": "non_finite", "t_s": round(t, 9)}
    if abs(x[6]) > tilt or abs(x[7]) > tilt:
        axis, angle = ("roll", x[6]) if abs(x[6]) > tilt else ("pitch", x[7])
        # the state is checked once per step: an angle beyond a half turn means the
        # Euler-angle dynamics blew up within that one step (pitch near 90 deg)
        burst = " (the attitude blew up within one step)" if abs(angle) > math.pi else ""
        message = (
            f"{axis} {math.degrees(angle):.1f} deg{burst} crossed the "
            f"{math.degrees(tilt):.0f} deg bound at t={t:.4f} s"
        )
        return message, {
            "bound": "tilt",
            "t_s": round(t, 9),
            "angle": axis,
            "value_deg": math.degrees(angle),
            "limit_deg": math.degrees(tilt),
        }
    message = (
        f"position error {math.sqrt(err2):.1f} m crossed the "
        f"{DIVERGENCE_POSITION_ERROR_M:g} m bound at t={t:.4f} s"
    )
    return message, {
        "bound": "position_error",
        "t_s": round(t, 9),
        "value_m": math.sqrt(err2),
        "limit_m": DIVERGENCE_POSITION_ERROR_M,
    }


def saturation_text(saturation: dict[str, dict[str, Any]], params: QuadrotorParams) -> str:
    """One sentence naming each limit that clipped, on how many steps and when.

    Parameters
    ----------
    saturation : dict
        :attr:`TrackingResult.saturation`.
    params : QuadrotorParams
        The limits' values.

    Returns
    -------
    str
    """
    what = {
        LIMIT_THRUST_MAX: f"thrust clipped at {params.max_thrust_n:.4g} N "
        f"(thrust-to-weight {params.max_thrust_n / params.hover_thrust_n:.3g})"
        if params.hover_thrust_n > 0
        else f"thrust clipped at {params.max_thrust_n:.4g} N",
        LIMIT_THRUST_MIN: f"thrust clipped at its minimum {params.min_thrust_n:.4g} N",
        LIMIT_TORQUE: f"torque clipped at {params.max_torque_nm:.4g} N·m",
        "tilt": f"commanded tilt limited to {math.degrees(params.max_tilt_rad):.3g} deg",
        "vertical_accel": "commanded vertical acceleration raised to its floor (the law asked "
        "the rotors to push downwards)",
        LIMIT_UNNAMED: "command clamped by the controller",
    }
    parts = []
    for name, rec in saturation.items():
        span = f"t={rec['first_s']:.3f}-{rec['last_s']:.3f} s"
        parts.append(f"{what.get(name, name)} on {rec['steps']} steps ({span})")
    return "; ".join(parts)
