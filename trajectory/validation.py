"""Validation run on every trajectory: clearance, derivative maxima, thrust and tilt.

Maxima (speed, acceleration, jerk, snap, thrust, tilt) are computed **exactly** per
segment by root finding, not by sampling: on segment ``i`` in normalised time ``s``, the
squared norm of the k-th derivative is a polynomial of degree ``2(n-k)``; its maximum on
``[0, 1]`` is at an endpoint or a real root of its derivative (numpy's companion-matrix
roots). The only error is the root's floating-point error ``delta``; since the derivative
vanishes there, the value's error is ``O(|f''| delta^2)`` — far below 1e-9 of the value
for our orders (tests cross-check against dense sampling). Thrust ``m |a + g e_z|`` is
handled the same way; the tilt (angle between the thrust and the vertical,
``atan2(|a_xy|, a_z + g)``) is extremal where ``N' D - N D' = 0`` with ``N = |a_xy|^2``,
``D = (a_z + g)^2``, again a polynomial. This is the differential-flatness map of a
quadrotor (Mellinger & Kumar 2011) without drag: thrust direction and magnitude follow
from the acceleration alone.

Clearance is a **certified** minimum: :func:`lipschitz_minimum` is a branch and bound on
the distance function, which is 1-Lipschitz in position, along the trajectory, whose
speed on segment ``i`` is at most ``v_i`` (exact maximum, above). Between samples at
``t_a`` and ``t_b`` no point is closer than ``(d_a + d_b - v_i (t_b - t_a)) / 2``; intervals
whose bound is not within ``CLEARANCE_TOL_M`` of the best sample are bisected until
every one is. The result is the best sample found (an upper bound, refined by the
search) and a lower bound at most ``CLEARANCE_TOL_M`` (1 mm) below it — "exact to 1 cm"
with a margin of ten.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.polynomial import polynomial as npoly

from .constants import (
    BOUND_SAFETY,
    CLEARANCE_SAMPLE_M,
    CLEARANCE_TOL_M,
    LIMIT_RTOL,
    ROOT_IMAG_TOL,
)
from .obstacles import Environment
from .polynomial import PiecewisePolynomial, Trajectory

__all__ = [
    "ExtremumResult",
    "TrajectoryStatus",
    "ValidationReport",
    "VehicleLimits",
    "derivative_maxima",
    "lipschitz_minimum",
    "max_deviation",
    "min_clearance",
    "segment_norm_maxima",
    "thrust_tilt_extrema",
    "validate",
]


class TrajectoryStatus(StrEnum):
    """Outcome of trajectory generation (written to ``traj.json``)."""

    FEASIBLE = "feasible"
    COLLISION = "collision"
    INFEASIBLE_DYNAMICS = "infeasible-dynamics"
    SOLVER_FAILURE = "solver-failure"


@dataclass(frozen=True)
class VehicleLimits:
    """Dynamic limits checked by validation (defaults: the paper's quadrotor, §4).

    Parameters
    ----------
    mass_kg : float
        1.12 kg (paper §4).
    gravity_mps2 : float
        9.81 m/s^2 (paper §4).
    max_thrust_n : float
        Largest collective thrust, N. The paper gives none; default thrust-to-weight 2
        (``2 m g`` = 21.97 N), typical of small quadrotors (our choice).
    min_thrust_n : float
        Smallest collective thrust, N (default 0: rotors cannot pull).
    max_tilt_rad : float
        Largest angle between thrust and vertical, rad (our choice: 45 deg).
    max_speed_mps, max_accel_mps2 : float
        Our choices (the paper gives none): 10 m/s, a common top speed of small
        quadrotors, and 1 g = 9.81 m/s^2; thrust and tilt are the physical limits, these
        two keep the reference within what a tracking controller is usually tuned for.
    max_jerk_mps3, max_snap_mps4 : float
        Not limited by default (``inf``): the paper reports them (within +-1, Fig. 12)
        but sets no limit.
    """

    mass_kg: float = 1.12
    gravity_mps2: float = 9.81
    max_thrust_n: float = 2.0 * 1.12 * 9.81
    min_thrust_n: float = 0.0
    max_tilt_rad: float = math.pi / 4
    max_speed_mps: float = 10.0
    max_accel_mps2: float = 9.81
    max_jerk_mps3: float = math.inf
    max_snap_mps4: float = math.inf

    def __post_init__(self) -> None:
        for name, v in self.__dict__.items():
            if not (isinstance(v, int | float) and not math.isnan(v) and v >= 0):
                raise ValueError(f"{name}: must be a number >= 0, got {v!r}")
        if self.mass_kg <= 0:
            raise ValueError("mass_kg: must be > 0")
        if self.min_thrust_n > self.max_thrust_n:
            raise ValueError("min_thrust_n must not exceed max_thrust_n")


# --------------------------------------------------------------------------- polynomial extrema


def _critical_points(c: np.ndarray) -> np.ndarray:
    """Endpoints and real roots in [0, 1] of the derivative of polynomial ``c`` (ascending)."""
    c = np.trim_zeros(np.asarray(c, dtype=float), "b")
    cands = [0.0, 1.0]
    if c.size > 2:
        dc = npoly.polyder(c)
        dc = np.trim_zeros(dc, "b")
        if dc.size > 1 and np.any(dc != 0):
            r = npoly.polyroots(dc)
            r = r[np.abs(r.imag) <= ROOT_IMAG_TOL].real
            cands.extend(r[(r >= 0.0) & (r <= 1.0)].tolist())
    return np.array(cands)


def _poly_extrema(c: np.ndarray) -> tuple[float, float, float, float]:
    """``(max, s_max, min, s_min)`` of polynomial ``c`` on ``[0, 1]``."""
    s = _critical_points(c)
    v = npoly.polyval(s, c) if np.asarray(c).size else np.zeros_like(s)
    i, j = int(np.argmax(v)), int(np.argmin(v))
    return float(v[i]), float(s[i]), float(v[j]), float(s[j])


def _sq_norm_poly(comp: np.ndarray) -> np.ndarray:
    """Coefficients of ``sum_d comp[:, d]^2`` (ascending), comp shape ``(n+1, d)``."""
    out = np.zeros(1)
    for d in range(comp.shape[1]):
        out = npoly.polyadd(out, npoly.polymul(comp[:, d], comp[:, d]))
    return out


def _extrema_rows(C: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_poly_extrema` of every row of ``C`` (ascending coefficients) at once.

    The same candidates (endpoints, then the real roots in [0, 1] of the derivative, from
    the eigenvalues of the same rotated companion matrices numpy's ``polyroots`` builds),
    computed for all rows of one trimmed length by one batched eigenvalue call.

    Returns
    -------
    vmax, smax, vmin, smin : ndarray, shape (k,)
    """
    C = np.atleast_2d(np.asarray(C, dtype=float))
    k, L = C.shape
    nonzero = C != 0.0
    length = np.where(nonzero.any(axis=1), L - np.argmax(nonzero[:, ::-1], axis=1), 0)
    cands = np.full((k, max(L - 2, 0) + 2), np.nan)
    cands[:, 0], cands[:, 1] = 0.0, 1.0
    for ln in np.unique(length):
        if ln <= 2:
            continue
        rows = np.flatnonzero(length == ln)
        dc = C[rows, 1:ln] * np.arange(1, ln)  # derivative; its last entry is non-zero
        if ln == 3:
            r = (-dc[:, 0] / dc[:, 1])[:, None]
        else:
            n = ln - 2
            mats = np.zeros((rows.size, n, n))
            mats[:, np.arange(1, n), np.arange(n - 1)] = 1.0
            mats[:, :, -1] -= dc[:, :-1] / dc[:, -1:]
            r = np.sort(np.linalg.eigvals(mats[:, ::-1, ::-1]), axis=1)
        ok = np.abs(np.imag(r)) <= ROOT_IMAG_TOL
        re = np.real(r)
        ok &= (re >= 0.0) & (re <= 1.0)
        cands[rows, 2 : 2 + r.shape[1]] = np.where(ok, re, np.nan)
    valid = ~np.isnan(cands)
    S = np.where(valid, cands, 0.0)
    v = C[:, -1:] + S * 0.0  # Horner, as numpy's polyval
    for i in range(2, L + 1):
        v = C[:, -i : L - i + 1] + v * S
    i_max = np.argmax(np.where(valid, v, -np.inf), axis=1)
    i_min = np.argmin(np.where(valid, v, np.inf), axis=1)
    rows = np.arange(k)
    return v[rows, i_max], S[rows, i_max], v[rows, i_min], S[rows, i_min]


def _segment_derivatives(pp: PiecewisePolynomial, k: int) -> np.ndarray:
    """Normalised coefficients of the k-th time derivative of every segment, ``(m, n+1, d)``."""
    return np.stack([pp.segment_derivative(i, k) for i in range(pp.n_segments)])


def _sq_norm_rows(A: np.ndarray) -> np.ndarray:
    """Coefficients of ``sum_d A[i, :, d]^2`` for every segment ``i``, shape ``(m, 2n+1)``."""
    m, n1, _ = A.shape
    out = np.zeros((m, 2 * n1 - 1))
    for j in range(n1):
        out[:, j : j + n1] += np.einsum("id,ijd->ij", A[:, j, :], A)
    return out


def segment_norm_maxima(pp: PiecewisePolynomial, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Exact maximum of ``|p^(k)|`` on every segment and where it is, shapes ``(m,)``.

    Returns the maxima (units of the k-th derivative) and their normalised times ``s``.
    """
    vmax, smax, _, _ = _extrema_rows(_sq_norm_rows(_segment_derivatives(pp, k)))
    return np.sqrt(np.maximum(vmax, 0.0)), smax


@dataclass(frozen=True)
class ExtremumResult:
    """An extremum over the trajectory: value, the time it occurs and its segment."""

    value: float
    time_s: float
    segment: int


def derivative_maxima(pp: PiecewisePolynomial, max_order: int = 4) -> dict[str, Any]:
    """Exact maxima of the norms and per-axis magnitudes of derivatives 1..max_order.

    Returns
    -------
    dict
        ``norm[k]``: :class:`ExtremumResult` of ``|p^(k)|``; ``axis[k]``: array ``(d,)``
        of ``max |p_d^(k)|``; ``segment_norm[k]``: array ``(m,)`` of per-segment maxima.
    """
    out: dict[str, Any] = {"norm": {}, "axis": {}, "segment_norm": {}}
    m = pp.n_segments
    for k in range(1, max_order + 1):
        seg, s = segment_norm_maxima(pp, k)
        i = int(np.argmax(seg))  # the first segment of the largest maximum
        out["norm"][k] = ExtremumResult(float(seg[i]), float(pp.breaks[i] + s[i] * pp.T[i]), i)
        A = _segment_derivatives(pp, k)
        rows = np.moveaxis(A, 2, 1).reshape(m * pp.dim, -1)  # (segment, axis) rows
        hi, _, lo, _ = _extrema_rows(rows)
        mag = np.maximum(np.abs(hi), np.abs(lo)).reshape(m, pp.dim)
        out["axis"][k] = mag.max(axis=0)
        out["segment_norm"][k] = seg
    return out


def thrust_tilt_extrema(
    pp: PiecewisePolynomial, limits: VehicleLimits
) -> dict[str, ExtremumResult]:
    """Exact max/min collective thrust (N) and max tilt (rad) via differential flatness.

    Thrust vector ``f = m (a + g e_z)``; tilt = angle between ``f`` and ``e_z``.
    """
    m, g = limits.mass_kg, limits.gravity_mps2
    tmax = ExtremumResult(-math.inf, 0.0, 0)
    tmin = ExtremumResult(math.inf, 0.0, 0)
    tilt = ExtremumResult(-math.inf, 0.0, 0)
    for i in range(pp.n_segments):
        a = pp.segment_derivative(i, 2).copy()
        a[0, 2] += g
        hi, shi, lo, slo = _poly_extrema(_sq_norm_poly(a))
        t0, T = float(pp.breaks[i]), float(pp.T[i])
        if m * math.sqrt(max(hi, 0)) > tmax.value:
            tmax = ExtremumResult(m * math.sqrt(max(hi, 0)), t0 + shi * T, i)
        if m * math.sqrt(max(lo, 0)) < tmin.value:
            tmin = ExtremumResult(m * math.sqrt(max(lo, 0)), t0 + slo * T, i)
        N = _sq_norm_poly(a[:, :2])
        D = npoly.polymul(a[:, 2], a[:, 2])
        crit = npoly.polysub(npoly.polymul(npoly.polyder(N), D), npoly.polymul(N, npoly.polyder(D)))
        s = _critical_points(npoly.polyint(crit))  # roots of crit, plus endpoints
        _, _, _, s_zmin = _poly_extrema(a[:, 2])
        s = np.concatenate([s, [s_zmin]])
        ang = np.arctan2(np.sqrt(np.maximum(npoly.polyval(s, N), 0.0)), npoly.polyval(s, a[:, 2]))
        j = int(np.argmax(ang))
        if ang[j] > tilt.value:
            tilt = ExtremumResult(float(ang[j]), t0 + float(s[j]) * T, i)
    return {"max_thrust": tmax, "min_thrust": tmin, "max_tilt": tilt}


# --------------------------------------------------------------------------- certified minimum


@dataclass
class LipschitzMinimum:
    """Result of :func:`lipschitz_minimum`.

    Attributes
    ----------
    value : float
        Smallest sampled value (attained: an upper bound of the true minimum).
    lower_bound : float
        Certified lower bound of the true minimum (``value - lower_bound <= tol``).
    time_s : float
        Where ``value`` was attained.
    segment_min, segment_lower : ndarray, shape (m,)
        Per segment: best sample and certified lower bound.
    evaluations : int
    """

    value: float
    lower_bound: float
    time_s: float
    segment_min: np.ndarray
    segment_lower: np.ndarray
    evaluations: int


def lipschitz_minimum(
    pp: PiecewisePolynomial,
    f: Callable[[np.ndarray], np.ndarray],
    *,
    tol: float = CLEARANCE_TOL_M,
    sample_m: float = CLEARANCE_SAMPLE_M,
    threshold: float | None = None,
    max_rounds: int = 60,
) -> LipschitzMinimum:
    """Certified minimum over time of ``f(position(t))`` for a 1-Lipschitz ``f``.

    Parameters
    ----------
    pp : PiecewisePolynomial
        Position, 3 components.
    f : callable
        Vectorised: points ``(k, 3)`` -> values ``(k,)``, 1-Lipschitz in position.
    tol : float
        Stop when every interval's lower bound is within ``tol`` of the best value.
    sample_m : float
        Initial sampling: at most this distance travelled between samples, m.
    threshold : float, optional
        Also refine, per segment, until the segment's lower bound is at least
        ``threshold`` or a sample below it is found (decides which segments violate it).
    """
    speeds = segment_norm_maxima(pp, 1)[0] * (1.0 + BOUND_SAFETY)
    seg_ids, s0, s1 = [], [], []
    for i in range(pp.n_segments):
        n = max(2, math.ceil(speeds[i] * pp.T[i] / sample_m))
        e = np.linspace(0.0, 1.0, n + 1)
        seg_ids.append(np.full(n, i))
        s0.append(e[:-1])
        s1.append(e[1:])
    seg = np.concatenate(seg_ids)
    sa = np.concatenate(s0)
    sb = np.concatenate(s1)

    def values(segs: np.ndarray, s: np.ndarray) -> np.ndarray:
        t = pp.breaks[segs] + s * pp.T[segs]
        return np.asarray(f(pp.sample(t, 0)[:, 0, :]), dtype=float)

    fa = values(seg, sa)
    fb = values(seg, sb)
    evals = 2 * seg.size
    m = pp.n_segments
    for _ in range(max_rounds):
        reach = speeds[seg] * pp.T[seg] * (sb - sa)
        lb = 0.5 * (fa + fb - reach)
        samples_min = np.minimum(fa, fb)
        best = float(samples_min.min())
        refine = lb < best - tol
        if threshold is not None:
            seg_best = np.full(m, np.inf)
            np.minimum.at(seg_best, seg, samples_min)
            refine |= (lb < threshold) & (seg_best[seg] >= threshold) & (reach > tol)
        if not np.any(refine):
            break
        r = np.flatnonzero(refine)
        mid = 0.5 * (sa[r] + sb[r])
        fm = values(seg[r], mid)
        evals += r.size
        keep = np.flatnonzero(~refine)
        seg = np.concatenate([seg[keep], seg[r], seg[r]])
        sa, sb, fa, fb = (
            np.concatenate([sa[keep], sa[r], mid]),
            np.concatenate([sb[keep], mid, sb[r]]),
            np.concatenate([fa[keep], fa[r], fm]),
            np.concatenate([fb[keep], fm, fb[r]]),
        )
    reach = speeds[seg] * pp.T[seg] * (sb - sa)
    lb = np.minimum(0.5 * (fa + fb - reach), np.minimum(fa, fb))
    samples_min = np.minimum(fa, fb)
    seg_min = np.full(m, np.inf)
    seg_lb = np.full(m, np.inf)
    np.minimum.at(seg_min, seg, samples_min)
    np.minimum.at(seg_lb, seg, lb)
    k = int(np.argmin(samples_min))
    s_best = sa[k] if fa[k] <= fb[k] else sb[k]
    return LipschitzMinimum(
        value=float(samples_min[k]),
        lower_bound=float(lb.min()),
        time_s=float(pp.breaks[seg[k]] + s_best * pp.T[seg[k]]),
        segment_min=seg_min,
        segment_lower=seg_lb,
        evaluations=evals,
    )


def min_clearance(
    traj: Trajectory | PiecewisePolynomial, env: Environment, *, tol: float = CLEARANCE_TOL_M
) -> LipschitzMinimum:
    """Certified minimum distance (m) from the trajectory to any obstacle surface.

    Per-segment results tell which segments come closer than ``env.uav_radius_m``.
    """
    pp = traj.position if isinstance(traj, Trajectory) else traj
    return lipschitz_minimum(pp, env.distance, tol=tol, threshold=env.uav_radius_m)


def max_deviation(
    traj: Trajectory | PiecewisePolynomial,
    path_distance: Callable[[np.ndarray], np.ndarray],
    *,
    tol: float = CLEARANCE_TOL_M,
) -> float:
    """Certified maximum (within ``tol``) distance from the trajectory to the planned path, m.

    ``path_distance`` is 1-Lipschitz (distance to a polyline), so the same branch and bound
    applies to its negative.
    """
    pp = traj.position if isinstance(traj, Trajectory) else traj
    res = lipschitz_minimum(pp, lambda p: -path_distance(p), tol=tol)
    return -res.value


# --------------------------------------------------------------------------- the report


@dataclass
class ValidationReport:
    """Everything validation found (all units SI).

    Attributes
    ----------
    status : TrajectoryStatus
        ``FEASIBLE``, ``COLLISION`` (certified clearance below the UAV radius) or
        ``INFEASIBLE_DYNAMICS`` (a limit of :class:`VehicleLimits` exceeded).
    clearance : LipschitzMinimum
    required_clearance_m : float
    maxima : dict
        :func:`derivative_maxima` output.
    flatness : dict
        :func:`thrust_tilt_extrema` output.
    violations : list of str
        Human-readable reasons for a non-feasible status.
    offending_segments : list of int
        Segments whose certified clearance lower bound is below the requirement.
    """

    status: TrajectoryStatus
    clearance: LipschitzMinimum
    required_clearance_m: float
    maxima: dict[str, Any]
    flatness: dict[str, ExtremumResult]
    violations: list[str] = field(default_factory=list)
    offending_segments: list[int] = field(default_factory=list)

    def summary(self) -> dict[str, float]:
        """The scalar fields of ``traj.json``."""
        n = self.maxima["norm"]
        return {
            "min_clearance_m": self.clearance.value,
            "min_clearance_lower_bound_m": self.clearance.lower_bound,
            "required_clearance_m": self.required_clearance_m,
            "max_speed_mps": n[1].value,
            "max_acceleration_mps2": n[2].value,
            "max_jerk_mps3": n[3].value,
            "max_snap_mps4": n[4].value,
            "max_thrust_n": self.flatness["max_thrust"].value,
            "min_thrust_n": self.flatness["min_thrust"].value,
            "max_tilt_rad": self.flatness["max_tilt"].value,
        }


def _exceeds(value: float, limit: float) -> bool:
    return value > limit * (1.0 + LIMIT_RTOL) + LIMIT_RTOL


def validate(
    traj: Trajectory, env: Environment, limits: VehicleLimits | None = None
) -> ValidationReport:
    """Check clearance and dynamic limits of ``traj``; see the module docstring."""
    limits = limits or VehicleLimits()
    clear = min_clearance(traj, env)
    maxima = derivative_maxima(traj.position, 4)
    flat = thrust_tilt_extrema(traj.position, limits)
    violations: list[str] = []
    offending = [int(i) for i in np.flatnonzero(clear.segment_lower < env.uav_radius_m)]
    collision = clear.lower_bound < env.uav_radius_m
    if collision:
        violations.append(
            f"clearance {clear.value:.4f} m (certified >= {clear.lower_bound:.4f} m) below the "
            f"UAV radius {env.uav_radius_m} m at t = {clear.time_s:.2f} s"
        )
    checks = [
        ("speed", maxima["norm"][1].value, limits.max_speed_mps, "m/s"),
        ("acceleration", maxima["norm"][2].value, limits.max_accel_mps2, "m/s^2"),
        ("jerk", maxima["norm"][3].value, limits.max_jerk_mps3, "m/s^3"),
        ("snap", maxima["norm"][4].value, limits.max_snap_mps4, "m/s^4"),
        ("thrust", flat["max_thrust"].value, limits.max_thrust_n, "N"),
        ("tilt", flat["max_tilt"].value, limits.max_tilt_rad, "rad"),
    ]
    dyn = False
    for name, value, limit, unit in checks:
        if _exceeds(value, limit):
            dyn = True
            violations.append(f"max {name} {value:.4g} {unit} above the limit {limit:.4g} {unit}")
    if flat["min_thrust"].value < limits.min_thrust_n * (1 - LIMIT_RTOL) - LIMIT_RTOL:
        dyn = True
        violations.append(
            f"min thrust {flat['min_thrust'].value:.4g} N below the limit {limits.min_thrust_n} N"
        )
    if collision:
        status = TrajectoryStatus.COLLISION
    elif dyn:
        status = TrajectoryStatus.INFEASIBLE_DYNAMICS
    else:
        status = TrajectoryStatus.FEASIBLE
    return ValidationReport(status, clear, env.uav_radius_m, maxima, flat, violations, offending)
