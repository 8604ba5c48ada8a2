"""The pipeline: planned path -> control points -> times -> QP -> validated trajectory.

:func:`generate_trajectory` runs, in order:

1. adaptive distance interpolation (:mod:`.interpolation`);
2. *control-point repair* (our decision): a control point off the planned path (a merged
   corner midpoint cuts the corner) that is closer to an obstacle than the UAV radius can
   never be fixed by re-solving, since the trajectory passes through it exactly; it is
   moved onto the planned path at its arc length first;
3. time allocation (:mod:`.timing`, by mode name);
4. the hybrid QP for x, y, z (the direct KKT solve by default; with the corridor of
   :mod:`.corridor`, lazy row generation over a backend that takes inequalities) and for
   yaw (always equality-only, same times, same backend);
5. validation (:mod:`.validation`). On a collision, for every offending segment the point
   of the *planned path* halfway (in arc length) between the segment's control points is
   inserted, and off-path endpoints of that segment are moved onto the path; then steps
   3-5 repeat, at most ``max_resolve_rounds`` times. *Our decision:* the path point, not
   the chord midpoint: both agree when the two control points lie on one path segment,
   but at a corner the chord midpoint may itself lie in the obstacle while the path point
   is collision-free by construction of the planner.
   With the corridor, a segment whose exact check fails (clearance, or speed or
   acceleration above the limit) first gets twice its corridor samples
   (:func:`.corridor.refine_samples`): its rows hold at the samples, so the failure lies
   between them. At most ``MAX_CORRIDOR_REFINEMENTS`` times; then points are inserted.

Anything but ``SOLVED`` from a QP backend, and any timing failure (toppra), ends in
``SOLVER_FAILURE`` with the message; the trajectory is then ``None``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .constants import LIMIT_RTOL, SAME_POINT_M
from .corridor import CorridorParams, interior_samples, refine_samples, solve_corridor
from .interpolation import (
    ControlPoints,
    InterpolationParams,
    Polyline,
    adaptive_control_points,
    clean_waypoints,
)
from .obstacles import Environment
from .polynomial import PiecewisePolynomial, Trajectory
from .qp import (
    QPError,
    QPParams,
    QPResult,
    QPStatus,
    boundary_order_for,
    build_qp,
    get_backend,
)
from .timing import TimingError, TimingParams, TimingResult, get_timing
from .validation import (
    TrajectoryStatus,
    ValidationReport,
    VehicleLimits,
    max_deviation,
    validate,
)

__all__ = [
    "CONSTRAINT_MODES",
    "TrajectoryConfig",
    "TrajectoryResult",
    "check_path",
    "duration_lower_bound",
    "generate_trajectory",
    "solve_trajectory",
]

#: ``--constraints`` values: none (equality QP) or corridor (half-planes and dynamic bounds).
CONSTRAINT_MODES = ("none", "corridor")


@dataclass(frozen=True)
class TrajectoryConfig:
    """All parameters of the pipeline (each part documents its defaults' sources).

    Parameters
    ----------
    interpolation, qp, timing, corridor, limits
        Parameter blocks of the parts.
    timing_mode : str
        A key of :data:`uavbench.trajectory.timing.TIMING_MODES`.
    solver : str
        A key of :data:`uavbench.trajectory.qp.BACKENDS`; ``corridor`` needs one that
        takes inequalities (``clarabel`` or ``osqp``).
    constraints : str
        ``none`` or ``corridor``.
    max_resolve_rounds : int
        Bound on the collision re-solve loop (our choice: 10).
    """

    interpolation: InterpolationParams = field(default_factory=InterpolationParams)
    qp: QPParams = field(default_factory=QPParams)
    timing: TimingParams = field(default_factory=TimingParams)
    corridor: CorridorParams = field(default_factory=CorridorParams)
    limits: VehicleLimits = field(default_factory=VehicleLimits)
    timing_mode: str = "average"
    solver: str = "kkt"
    constraints: str = "none"
    max_resolve_rounds: int = 10

    def __post_init__(self) -> None:
        from .qp import BACKENDS
        from .timing import TIMING_MODES

        if self.timing_mode not in TIMING_MODES:
            raise ValueError(
                f"timing: unknown mode {self.timing_mode!r} (known: {', '.join(TIMING_MODES)})"
            )
        if self.solver not in BACKENDS:
            raise ValueError(f"solver: unknown {self.solver!r} (known: {', '.join(BACKENDS)})")
        if self.constraints not in CONSTRAINT_MODES:
            raise ValueError(
                f"constraints: unknown {self.constraints!r} (known: {', '.join(CONSTRAINT_MODES)})"
            )
        if self.constraints == "corridor" and not get_backend(self.solver).supports_inequalities:
            capable = [n for n in BACKENDS if get_backend(n).supports_inequalities]
            raise ValueError(
                f"constraints corridor: needs a solver that takes inequalities "
                f"({', '.join(capable)}), not {self.solver!r}"
            )
        if not (isinstance(self.max_resolve_rounds, int) and self.max_resolve_rounds >= 0):
            raise ValueError("max_resolve_rounds: must be an integer >= 0")


@dataclass
class TrajectoryResult:
    """What :func:`generate_trajectory` returns.

    Attributes
    ----------
    status : TrajectoryStatus
    trajectory : Trajectory or None
        None only for ``SOLVER_FAILURE``.
    control_points : ControlPoints
        Those of the last attempt.
    report : ValidationReport or None
    qp : QPResult or None
        Position QP of the last attempt.
    timing : TimingResult or None
    rounds : int
        Re-solve rounds used (0: the first trajectory was kept).
    inserted : int
        Control points inserted or moved by repair and the re-solve loop.
    solve_time_s : float
        QP solve time of the last attempt (position and yaw), s.
    total_time_s : float
        Wall time of the whole pipeline, s.
    error : str or None
    corridor_rows : int
    """

    status: TrajectoryStatus
    trajectory: Trajectory | None
    control_points: ControlPoints
    report: ValidationReport | None
    qp: QPResult | None
    timing: TimingResult | None
    rounds: int = 0
    inserted: int = 0
    solve_time_s: float = 0.0
    total_time_s: float = 0.0
    error: str | None = None
    corridor_rows: int = 0
    extra: dict[str, Any] = field(default_factory=dict)


def _require(res: QPResult, what: str) -> np.ndarray:
    if res.status is not QPStatus.SOLVED or res.X is None:
        raise QPError(f"{what} QP ({res.backend}) returned {res.status.value}: {res.message}", res)
    return res.X


def solve_trajectory(
    cps: ControlPoints,
    times: np.ndarray,
    config: TrajectoryConfig | None = None,
    *,
    env: Environment | None = None,
    path: Polyline | None = None,
    corridor_samples: dict[int, np.ndarray] | None = None,
) -> tuple[Trajectory, QPResult, int]:
    """Solve the hybrid QP through ``cps`` with segment ``times`` (no validation).

    ``corridor_samples``: the corridor's interior sample layout (default from the control
    points; :func:`uavbench.trajectory.corridor.refine_samples` densifies it).

    Returns the trajectory, the position QP result and the number of corridor rows kept.
    Raises :class:`QPError` when a backend does not return ``SOLVED``.
    """
    config = config or TrajectoryConfig()
    backend = get_backend(config.solver)
    qp_pos = build_qp(cps.points, times, config.qp)
    rows = 0
    if config.constraints == "corridor":
        if env is None or path is None:
            raise ValueError("constraints corridor: needs the environment and the planned path")
        # the unconstrained optimum, solved in the B-spline coordinates the corridor's
        # solver uses too (one factorisation for both)
        t0 = time.perf_counter()
        space = qp_pos.spline_space()
        W0 = space.unconstrained(tuple(range(qp_pos.dim)))
        start_s = time.perf_counter() - t0
        if W0 is None:
            raise QPError("position QP (unconstrained start of the corridor) is singular")
        X0 = space.M @ W0
        sol = solve_corridor(
            qp_pos,
            cps,
            path,
            env,
            backend,
            X0,
            config.corridor,
            config.limits.max_speed_mps,
            config.limits.max_accel_mps2,
            samples=corridor_samples,
        )
        res_pos = sol.result
        res_pos.solve_time_s += start_s
        rows = int(sol.kept.sum())
    else:
        res_pos = backend.solve(qp_pos)
    if (
        res_pos.status is QPStatus.INFEASIBLE
        and config.constraints == "corridor"
        and config.corridor.bound_dynamics
    ):
        # diagnose: is it the corridor or the speed/acceleration boxes?
        no_dyn = TrajectoryConfig(
            **{**config.__dict__, "corridor": replace(config.corridor, bound_dynamics=False)}
        )
        try:
            solve_trajectory(cps, times, no_dyn, env=env, path=path)
        except QPError:
            res_pos.message += "; infeasible even without the speed/acceleration bounds"
        else:
            res_pos.message += (
                "; feasible without the speed/acceleration bounds: these segment times are "
                "too short for the limits (try --timing trapezoid or toppra)"
            )
    X = _require(res_pos, "position")
    qp_yaw = build_qp(cps.yaw[:, None], times, config.qp)
    res_yaw = get_backend(config.solver).solve(qp_yaw)
    Y = _require(res_yaw, "yaw")
    traj = Trajectory(
        PiecewisePolynomial(qp_pos.coefficients(X), times),
        PiecewisePolynomial(qp_yaw.coefficients(Y), times),
        control_points=cps.as_array(),
    )
    res_pos.solve_time_s += res_yaw.solve_time_s
    return traj, res_pos, rows


#: Bound on the corridor refinements (sample doubling) of one trajectory; then the
#: re-solve loop inserts control points like without the corridor. Three doublings put
#: samples 6 cm apart at the default 0.5 m spacing.
MAX_CORRIDOR_REFINEMENTS = 3


def _between_samples(report: ValidationReport, config: TrajectoryConfig) -> list[int]:
    """Corridor segments that fail an exact check the corridor rows model (else ``[]``).

    Clearance below the UAV radius, or speed or acceleration above its limit, somewhere
    on the segment: the rows hold at the samples, so the failure lies between them.
    Thrust and tilt are not corridor rows; refining cannot change them.
    """
    if config.constraints != "corridor" or report.status is TrajectoryStatus.FEASIBLE:
        return []
    seg = report.maxima["segment_norm"]
    bad = set(report.offending_segments)
    if config.corridor.bound_dynamics:
        lim = config.limits
        bad |= set(np.flatnonzero(seg[1] > lim.max_speed_mps * (1 + LIMIT_RTOL)).tolist())
        bad |= set(np.flatnonzero(seg[2] > lim.max_accel_mps2 * (1 + LIMIT_RTOL)).tolist())
    return sorted(int(i) for i in bad)


def _on_path(p: np.ndarray, s: float, path: Polyline) -> bool:
    return float(np.linalg.norm(p - path.point_at(s))) <= 1e3 * SAME_POINT_M


def _repair(cps: ControlPoints, path: Polyline, env: Environment) -> tuple[ControlPoints, int]:
    """Move interior off-path control points that are too close to an obstacle onto the path."""
    d = env.distance(cps.points)
    pts = cps.points.copy()
    moved = 0
    for i in range(1, len(cps) - 1):
        if d[i] < env.uav_radius_m and not _on_path(pts[i], cps.s[i], path):
            pts[i] = path.point_at(cps.s[i])
            moved += 1
    if not moved:
        return cps, 0
    return ControlPoints.build(list(pts), list(cps.s), list(cps.kinds), path), moved


def _refine(cps: ControlPoints, segments: list[int], path: Polyline) -> tuple[ControlPoints, int]:
    """Insert the planned-path midpoint of each offending segment; snap its off-path ends."""
    pts = [p.copy() for p in cps.points]
    ss = list(cps.s)
    kinds = list(cps.kinds)
    bad = set(segments)
    changes = 0
    for i in sorted(bad):
        for j in (i, i + 1):
            if 0 < j < len(pts) - 1 and not _on_path(pts[j], ss[j], path):
                pts[j] = path.point_at(ss[j])
                kinds[j] = "snapped"
                changes += 1
    out_p, out_s, out_k = [pts[0]], [ss[0]], [kinds[0]]
    for i in range(len(pts) - 1):
        if i in bad and ss[i + 1] - ss[i] > SAME_POINT_M:
            sm = 0.5 * (ss[i] + ss[i + 1])
            out_p.append(path.point_at(sm))
            out_s.append(sm)
            out_k.append("inserted")
            changes += 1
        out_p.append(pts[i + 1])
        out_s.append(ss[i + 1])
        out_k.append(kinds[i + 1])
    return ControlPoints.build(out_p, out_s, out_k, path), changes


def check_path(waypoints: np.ndarray | list, config: TrajectoryConfig | None = None) -> int:
    """Refuse, before any solving, a configuration this path cannot be solved under.

    Runs the (cheap, pure) adaptive interpolation and checks that an explicit boundary
    order can be met by the resulting number of segments; re-solve rounds only add
    segments, which never lowers the admissible boundary order.

    Returns
    -------
    int
        The number of segments of the first solve.

    Raises
    ------
    ValueError
        Naming the field (``waypoints``, ``boundary_order``).
    """
    config = config or TrajectoryConfig()
    cps = adaptive_control_points(Polyline(waypoints), config.interpolation)
    boundary_order_for(config.qp, cps.n_segments)
    return cps.n_segments


def duration_lower_bound(
    waypoints: np.ndarray | list, config: TrajectoryConfig | None = None
) -> float:
    """A lower bound of the trajectory's duration, s, known before anything is solved.

    The straight distance from start to goal over ``sqrt(3) * speed_mps``: the ``average``
    and ``trapezoid`` modes cover at least that distance at an average speed of at most
    ``speed_mps``, and ``toppra`` moves at most ``speed_mps`` per axis. Used to refuse
    hopeless output requests (``--sample-dt``) before the work.
    """
    config = config or TrajectoryConfig()
    p = clean_waypoints(waypoints)
    return float(np.linalg.norm(p[-1] - p[0])) / (math.sqrt(3.0) * config.timing.speed_mps)


def generate_trajectory(
    waypoints: np.ndarray | list,
    env: Environment,
    config: TrajectoryConfig | None = None,
) -> TrajectoryResult:
    """Turn a planned path into a validated trajectory (module docstring).

    Parameters
    ----------
    waypoints : array_like, shape (N, 3) (or (N, 2), embedded at z = 0)
        Planned path, start first, goal last, metres.
    env : Environment
        Obstacles, UAV radius, inflation and optionally the exact clearance callable.
    config : TrajectoryConfig, optional

    Returns
    -------
    TrajectoryResult
    """
    t_start = time.perf_counter()
    config = config or TrajectoryConfig()
    check_path(waypoints, config)
    path = Polyline(waypoints)
    cps = adaptive_control_points(path, config.interpolation)
    cps, changes = _repair(cps, path, env)
    timing = get_timing(config.timing_mode)
    result: TrajectoryResult  # set by the first round (max_resolve_rounds >= 0 is validated)
    samples = None  # the corridor's sample layout; None: the default for these points
    refinements = 0
    for rnd in range(config.max_resolve_rounds + 1):
        tres = None
        try:
            tres = timing.allocate(cps, config.timing)
            traj, qres, rows = solve_trajectory(
                cps, tres.segment_times_s, config, env=env, path=path, corridor_samples=samples
            )
        except (QPError, TimingError) as exc:
            failed = exc.result if isinstance(exc, QPError) else None
            return TrajectoryResult(
                TrajectoryStatus.SOLVER_FAILURE,
                None,
                cps,
                None,
                failed,
                tres,
                rnd,
                changes,
                0.0 if failed is None else failed.solve_time_s,
                time.perf_counter() - t_start,
                str(exc),
            )
        report = validate(traj, env, config.limits)
        result = TrajectoryResult(
            report.status,
            traj,
            cps,
            report,
            qres,
            tres,
            rnd,
            changes,
            qres.solve_time_s,
            0.0,
            None,
            rows,
        )
        if rnd == config.max_resolve_rounds:
            break
        bad = _between_samples(report, config) if refinements < MAX_CORRIDOR_REFINEMENTS else []
        if bad:  # the corridor held at its samples but not between them: denser samples
            samples = refine_samples(samples or interior_samples(cps, config.corridor), bad)
            refinements += 1
            continue
        if report.status is not TrajectoryStatus.COLLISION:
            break
        cps, n = _refine(cps, report.offending_segments, path)
        samples = None
        changes += n
        if n == 0:  # nothing left to insert: the loop cannot make progress
            break
    if result.status is TrajectoryStatus.COLLISION:
        result.error = (
            f"still in collision after {result.rounds} re-solve rounds "
            f"({'; '.join(report.violations)})"
        )
    if result.trajectory is not None:
        result.extra["max_deviation_m"] = max_deviation(result.trajectory, path.distance)
    result.extra["path_length_m"] = path.length_m
    if config.constraints == "corridor":
        result.extra["corridor_refinements"] = refinements
    result.total_time_s = time.perf_counter() - t_start
    return result
