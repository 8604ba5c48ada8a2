"""``traj.json`` and ``traj.csv``: the room's output formats, and loading them back.

``traj.json`` (issue 5, item 5) holds at least ``order``, ``segment_times_s``,
``coefficients`` — ``{"x": [[c0, ..., cn] per segment], "y": ..., "z": ..., "yaw": ...}``
in **ascending powers of local time** ``tau`` in ``[0, T_i]``, un-normalised —
``control_points`` (``[[x, y, z, yaw], ...]``), ``status``, ``min_clearance_m``,
``max_speed_mps``, ``max_acceleration_mps2``, ``max_jerk_mps3``, ``max_snap_mps4``,
``max_thrust_n``, ``max_tilt_rad``, ``solver``, ``solve_time_s``; further fields are
documented in ``trajectory/README.md``. For ``solver-failure`` the coefficient lists are
empty and :func:`load_trajectory` refuses it.

``traj.csv`` columns: ``t`` then, for derivative ``k = 0..4``, ``x, y, z, yaw`` with suffix
``_d{k}`` for ``k >= 1`` (``x, y, z, yaw, x_d1, y_d1, z_d1, yaw_d1, ..., yaw_d4``).
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from .polynomial import PiecewisePolynomial, Trajectory

__all__ = [
    "FORMAT",
    "csv_header",
    "load_trajectory",
    "result_to_dict",
    "trajectory_coefficients",
    "write_samples_csv",
]

#: Value of ``format`` in traj.json.
FORMAT = "uavbench-trajectory/1"
AXES = ("x", "y", "z", "yaw")


def trajectory_coefficients(traj: Trajectory) -> dict[str, list[list[float]]]:
    """Un-normalised coefficients per axis and segment (ascending powers of local time)."""
    c = traj.position.local_coefficients()
    y = traj.yaw.local_coefficients()
    out = {ax: c[:, :, d].tolist() for d, ax in enumerate(AXES[:3])}
    out["yaw"] = y[:, :, 0].tolist()
    return out


def load_trajectory(source: str | os.PathLike | dict[str, Any]) -> Trajectory:
    """Rebuild a :class:`Trajectory` from ``traj.json`` (a path or the parsed dict).

    Raises
    ------
    ValueError
        Missing or inconsistent fields, or a file without a trajectory (``solver-failure``).
    """
    if isinstance(source, dict):
        data = source
    else:
        data = json.loads(Path(source).read_text(encoding="utf-8"))
    if not isinstance(data, dict):
        raise ValueError("traj.json: expected a JSON object")
    for key in ("order", "segment_times_s", "coefficients"):
        if key not in data:
            raise ValueError(f"traj.json: missing key {key!r}")
    times = np.asarray(data["segment_times_s"], dtype=float)
    if times.size == 0:
        raise ValueError(
            f"traj.json: no trajectory in this file (status {data.get('status')!r}: "
            f"{data.get('error')})"
        )
    coeffs = data["coefficients"]
    order = int(data["order"])
    arrays = {}
    for ax in AXES:
        if ax not in coeffs:
            raise ValueError(f"traj.json: coefficients lack axis {ax!r}")
        a = np.asarray(coeffs[ax], dtype=float)
        if a.shape != (times.size, order + 1):
            raise ValueError(
                f"traj.json: coefficients[{ax!r}] has shape {a.shape}, "
                f"expected ({times.size}, {order + 1})"
            )
        arrays[ax] = a
    pos = np.stack([arrays["x"], arrays["y"], arrays["z"]], axis=2)
    cp = data.get("control_points")
    return Trajectory(
        PiecewisePolynomial.from_local(pos, times),
        PiecewisePolynomial.from_local(arrays["yaw"], times),
        control_points=None if cp is None else np.asarray(cp, dtype=float),
    )


def csv_header(order: int = 4) -> list[str]:
    cols = ["t"]
    for k in range(order + 1):
        suffix = "" if k == 0 else f"_d{k}"
        cols += [f"{ax}{suffix}" for ax in AXES]
    return cols


def write_samples_csv(
    traj: Trajectory, path: str | os.PathLike, dt_s: float = 0.01, order: int = 4
) -> int:
    """Write samples every ``dt_s`` seconds (and at the end) to ``path``; returns the row count."""
    if not dt_s > 0:
        raise ValueError(f"sample step: must be > 0, got {dt_s}")
    n = int(np.floor(traj.duration / dt_s + 1e-9))
    ts = np.arange(n + 1) * dt_s
    if ts[-1] < traj.duration:
        ts = np.append(ts, traj.duration)
    P, Y = traj.sample(ts, order)
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(f".{p.name}.tmp")
    with tmp.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(csv_header(order))
        for i, t in enumerate(ts):
            row = [repr(float(t))]
            for k in range(order + 1):
                row += [repr(float(v)) for v in P[i, k]] + [repr(float(Y[i, k]))]
            w.writerow(row)
    os.replace(tmp, p)
    return len(ts)


def result_to_dict(result: Any, config: Any, **extra: Any) -> dict[str, Any]:
    """The ``traj.json`` content for a :class:`~uavbench.trajectory.generate.TrajectoryResult`.

    ``extra`` entries (e.g. the path and world labels) are added as they are.
    """
    traj = result.trajectory
    rep = result.report
    data: dict[str, Any] = {
        "format": FORMAT,
        "status": result.status.value,
        "error": result.error,
        "order": config.qp.order,
        "segment_times_s": [] if traj is None else traj.segment_times.tolist(),
        "duration_s": None if traj is None else traj.duration,
        "coefficients": (
            {ax: [] for ax in AXES} if traj is None else trajectory_coefficients(traj)
        ),
        "control_points": result.control_points.as_array().tolist(),
        "control_point_kinds": list(result.control_points.kinds),
        "solver": config.solver,
        "solve_time_s": result.solve_time_s,
        "total_time_s": result.total_time_s,
        "timing": config.timing_mode,
        "speed_mps": config.timing.speed_mps,
        "accel_mps2": config.timing.accel_mps2,
        "lambda_snap": config.qp.lambda_snap,
        "lambda_jerk": config.qp.lambda_jerk,
        "continuity_order": config.qp.continuity_order,
        "boundary_order": config.qp.boundary_order,
        "constraints": config.constraints,
        "corridor_rows": result.corridor_rows,
        "resolve_rounds": result.rounds,
        "points_inserted_or_moved": result.inserted,
        "limits": dict(config.limits.__dict__),
        "violations": [] if rep is None else list(rep.violations),
    }
    keys = (
        "min_clearance_m",
        "min_clearance_lower_bound_m",
        "required_clearance_m",
        "max_speed_mps",
        "max_acceleration_mps2",
        "max_jerk_mps3",
        "max_snap_mps4",
        "max_thrust_n",
        "min_thrust_n",
        "max_tilt_rad",
    )
    summary = rep.summary() if rep is not None else {}
    for k in keys:
        data[k] = summary.get(k)
    if rep is not None:
        data["max_abs_per_axis"] = {
            name: rep.maxima["axis"][k].tolist()
            for k, name in (
                (1, "velocity_mps"),
                (2, "acceleration_mps2"),
                (3, "jerk_mps3"),
                (4, "snap_mps4"),
            )
        }
    if result.timing is not None and result.timing.details:
        data["timing_details"] = dict(result.timing.details)
    data.update({k: v for k, v in result.extra.items()})
    data.update(extra)
    return data
